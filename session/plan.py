"""What a teaching session is: task, condition, seed, rates and lengths (``TeachingPlan``).

The plan is the same for a person in the app and for a scripted or simulated
participant run through the app's loop; ``record()`` is what is stored with the
session, enough to rerun it. The environment seeds are children of the session
seed (``SeedSequence``), so the agent, the game and the final evaluation are
reproducible from the one recorded seed.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from learner import get_condition
from tasks import Task


@dataclass(frozen=True)
class TeachingPlan:
    """What a teaching session is: task, condition, seed, rates and lengths."""

    task: Task
    condition: str
    """A learner condition preset (PL, EQ, AQ, EAQ, EAQPR, or any of ``learner.CONDITIONS``)."""
    seed: int
    """The session seed (from the protocol); the agent is seeded with it, the environments with children of it."""
    decision_rate_hz: float
    minutes: float | None
    """Length of the session; None runs until ``stop``."""
    evaluation_episodes: int = 3
    evaluation_max_steps: int | None = None
    """The cap of an evaluation episode; None: the task's rule (``Task.evaluation_cap``)."""
    evaluation_noop_max: int | None = None
    """No-op starts of the evaluation episodes (0..this many); None: the task's rule (``Task.evaluation_noop_max``)."""
    episode_pause_s: float = 0.6
    max_catch_up: int = 3
    learner_settings: Mapping[str, Any] = field(default_factory=dict)
    blocking_waits: bool = False
    """Wait for background training and the evaluation in place instead of letting session time pass.

    For stepped-clock runs (no person watching): there a frame's app time has no relation
    to real time, so a wait of one real second would otherwise eat a minute of session time.
    """

    background_evaluation: bool = False
    """Close the session as completed when its teaching is over and let the final evaluation run on in the
    background (``session.background``), stored when done, instead of waiting for it before the session ends."""
    update_interval_s: float | None = None
    """Seconds of session time between the starts of the agent's updates within an episode (``Agent.update``,
    the episodic update's content); None updates at episode ends only."""

    def __post_init__(self) -> None:
        get_condition(self.condition)  # a clear error for an unknown condition, before anything starts
        interval = self.update_interval_s
        if interval is not None and (
            isinstance(interval, bool) or not isinstance(interval, int | float) or not math.isfinite(interval)
        ):
            raise ValueError(
                f"update_interval_s: expected None or a finite number of seconds > 0, got {type(interval).__name__} "
                f"{interval!r}"
            )
        if interval is not None:
            if interval <= 0:
                raise ValueError(
                    f"update_interval_s: expected None or a finite number of seconds > 0, got {interval!r}"
                )
            object.__setattr__(self, "update_interval_s", float(interval))
        object.__setattr__(self, "learner_settings", dict(self.learner_settings))

    @property
    def env_seed(self) -> int:
        """Seed of the environment the participant sees."""
        return int(np.random.SeedSequence(self.seed).generate_state(2)[0])

    @property
    def evaluation_seed(self) -> int:
        """Seed of the off-screen environment of the final evaluation."""
        return int(np.random.SeedSequence(self.seed).generate_state(2)[1])

    @property
    def evaluation_cap(self) -> int:
        """The cap of an evaluation episode in decisions."""
        return self.evaluation_max_steps or self.task.evaluation_cap

    @property
    def evaluation_noops(self) -> int:
        """The most no-op decisions an evaluation episode starts with."""
        return self.task.evaluation_noop_max if self.evaluation_noop_max is None else self.evaluation_noop_max

    @property
    def duration_s(self) -> float | None:
        """Length in seconds, or None."""
        return None if self.minutes is None else 60.0 * self.minutes

    @property
    def trainer(self) -> str:
        """Where the agent's background updates train: ``"process"`` (``learner.trainer``) for a session on
        the wall clock, so the frame loop never shares its interpreter with training; ``"thread"`` for a
        stepped clock, which waits for every update in place anyway."""
        return "thread" if self.blocking_waits else "process"

    def record(self) -> dict[str, Any]:
        """The settings stored with the session, enough to rerun it."""
        return {
            "condition": self.condition,
            "agent_seed": self.seed,
            "env_seed": self.env_seed,
            "evaluation_seed": self.evaluation_seed,
            "decision_rate_hz": self.decision_rate_hz,
            "minutes": self.minutes,
            "evaluation_episodes": self.evaluation_episodes,
            "evaluation_max_steps": self.evaluation_cap,
            "evaluation_noop_max": self.evaluation_noops,
            "episode_pause_s": self.episode_pause_s,
            "learner_settings": dict(self.learner_settings),
            "env_id": self.task.env_id,
            "people_env_kwargs": dict(self.task.people_env_kwargs),
            "blocking_waits": self.blocking_waits,
            "trainer": self.trainer,
            "background_evaluation": self.background_evaluation,
            "update_interval_s": self.update_interval_s,
        }
