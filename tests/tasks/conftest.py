"""Fixtures of the tasks tests: rolling out a task's oracle (optionally after random actions), a fake ALE env."""

from dataclasses import dataclass

import numpy as np
import pytest

from tasks import get_task


@dataclass(frozen=True)
class Rollout:
    """What one episode (or its first `max_steps` decisions) of a task produced."""

    episode_return: float
    steps: int
    terminated: bool
    truncated: bool
    actions: tuple[int, ...]
    rewards: tuple[float, ...]
    observation_digest: int
    last_info: dict


def roll_out(name, seed=0, max_steps=None, random_steps=0, random_seed=0, for_people=False, oracle=None, env=None):
    """Run the task's oracle from a fresh environment; the first `random_steps` actions are random."""
    task = get_task(name)
    env = env if env is not None else task.make_env(seed=seed, for_people=for_people)
    oracle = oracle if oracle is not None else task.make_oracle()
    rng = np.random.default_rng(random_seed)
    obs, info = env.reset()
    oracle.reset(env)
    actions, rewards, digest = [], [], 0
    terminated = truncated = False
    while not (terminated or truncated) and (max_steps is None or len(actions) < max_steps):
        action = oracle.act(env, obs)
        if len(actions) < random_steps:
            action = int(rng.integers(task.n_actions))
        obs, reward, terminated, truncated, info = env.step(action)
        oracle.observe(action)
        actions.append(int(action))
        rewards.append(float(reward))
        digest = hash((digest, np.asarray(obs).tobytes()))
    return Rollout(sum(rewards), len(actions), terminated, truncated, tuple(actions), tuple(rewards), digest, info)


@pytest.fixture
def rollout():
    """The `roll_out` helper (the suite imports test modules with importlib, so it is a fixture)."""
    return roll_out


class FakeAtari:
    """A stand-in for an ALE environment whose emulator shows a fixed RAM or screen (for the experts' rules)."""

    def __init__(self, ram=None, screen=None):
        self.unwrapped = self
        self.ale = self
        self._ram, self._screen = ram, screen

    def getRAM(self):
        return self._ram

    def getScreenRGB(self):
        return self._screen


@pytest.fixture
def fake_atari():
    """The `FakeAtari` class: `fake_atari(ram=...)` or `fake_atari(screen=...)`."""
    return FakeAtari
