"""What every robot task's rule-based expert shares: binding to its environment, checking observations.

An expert is the oracle a simulated teacher is built on (paper Sect. 4.1.1).
A robot expert reads the observation it is given and, from the unwrapped
environment it is bound to, the task's geometry and the servo setpoint; it
never steps or changes the environment. `RobotOracle` follows the `tasks.Oracle`
protocol: `reset` binds the expert to an environment and forgets the previous
episode, `act` checks the observation and asks the task's rule (`_decide`).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Any, ClassVar, Generic, TypeVar

import gymnasium as gym
import numpy as np

from tasks.robot.end_effector import EndEffectorEnv

EnvT = TypeVar("EnvT", bound=EndEffectorEnv)


class RobotOracle(ABC, Generic[EnvT]):
    """Base of the robot experts: `reset`, `act` and `observe`; subclasses give the rule in `_decide`."""

    env_type: ClassVar[type[EndEffectorEnv]]
    """The environment class (or base class) the expert's rule is written for."""

    def __init__(self) -> None:
        self._env: EnvT | None = None
        self._forget()

    def reset(self, env: gym.Env) -> None:
        """Bind to `env` (its unwrapped task) and forget the previous episode."""
        unwrapped = env.unwrapped
        if not isinstance(unwrapped, self.env_type):
            raise TypeError(f"expected a {self.env_type.__name__}, got {type(unwrapped).__name__}")
        self._env = unwrapped
        self._forget()

    def act(self, env: gym.Env, observation: Any) -> int:
        """The expert's move for `observation` of `env` (binding to `env` first if it is a new one)."""
        if self._env is None or env.unwrapped is not self._env:
            self.reset(env)
        task = self._env
        assert task is not None
        obs = np.asarray(observation, dtype=np.float64)
        expected = (len(task.observation_names),)
        if obs.shape != expected:
            raise ValueError(f"expected a {type(task).__name__} observation of shape {expected}, got shape {obs.shape}")
        return self._decide(task, obs)

    def observe(self, executed_action: int) -> None:
        """Nothing to remember of the executed action: the rule reads the state at every decision."""

    def _forget(self) -> None:
        """Clear what the expert keeps between decisions (nothing, unless a subclass keeps a plan)."""

    @abstractmethod
    def _decide(self, task: EnvT, obs: np.ndarray) -> int:
        """The move index for the observation `obs` (float64, checked shape) of the bound `task`."""
