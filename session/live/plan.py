"""The plan of a live teaching session from plain settings: the app's, ``icreate play``'s, a benchmark's.

``LiveTeachingSettings`` is what a live session takes from its surroundings: the
display's frame rate and the time scale (they bound the decisions one frame may run
after a stall), whether the clock is stepped (then background work is waited for in
place), the final evaluation, the pause between episodes and the ``--learner``
overrides. ``live_teaching_plan`` turns them, a task, a condition, a seed and the
rates into a ``session.TeachingPlan``; the study app, ``icreate play`` and the
study-learning benchmark build their plans with it, so they build them alike.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from learner import profile_settings
from session.plan import TeachingPlan
from tasks import Task


def catch_up_decisions(decision_rate_hz: float, fps: float, time_scale: float, max_catch_up: int | None = None) -> int:
    """Decisions allowed in one frame: ``max_catch_up`` if set, else what the rates need plus two after a stall."""
    if max_catch_up is not None:
        return max_catch_up
    return math.ceil(decision_rate_hz * time_scale / fps) + 2


@dataclass(frozen=True)
class LiveTeachingSettings:
    """What a live teaching session needs besides its task, condition, seed, length and rates."""

    fps: float = 60.0
    """Display frames per second: the frame loop that paces the decisions."""
    time_scale: float = 1.0
    """Session seconds per real second (wall clock) or per frame's ``1/fps`` (stepped clock)."""
    stepped_clock: bool = False
    """A stepped clock: background work is waited for in place (``TeachingPlan.blocking_waits``)."""
    evaluation_episodes: int = 3
    """Episodes of the final policy without feedback after the session, off screen."""
    evaluation_max_steps: int | None = None
    """Cap of an evaluation episode in decisions; None keeps the task's episode cap."""
    episode_pause_s: float = 0.6
    """Pause between episodes (session time), so that a new run does not surprise the teacher."""
    max_catch_up: int | None = None
    """Most decisions run in one frame after a stall; None derives it from the rates (``catch_up``)."""
    learner_overrides: tuple[tuple[str, Any], ...] = ()
    """``learner.LearnerSettings`` overrides on top of the learner profile's; recorded with every session."""

    def catch_up(self, decision_rate_hz: float) -> int:
        """Decisions one frame may run at ``decision_rate_hz`` (``catch_up_decisions``)."""
        return catch_up_decisions(decision_rate_hz, self.fps, self.time_scale, self.max_catch_up)


def live_teaching_plan(
    task: Task,
    settings: LiveTeachingSettings,
    condition: str,
    seed: int,
    minutes: float | None,
    decision_rate_hz: float,
    *,
    update_interval_s: float | None = None,
    learner_profile: str,
    background_evaluation: bool = False,
) -> TeachingPlan:
    """The plan of a live teaching session under ``settings``.

    Its learner settings are ``learner_profile``'s (``learner.LEARNER_PROFILES``) with the
    ``learner_overrides`` on top; ``update_interval_s`` is ``TeachingPlan.update_interval_s``; a
    stepped clock waits for background work in place (``TeachingPlan.blocking_waits``).
    """
    return TeachingPlan(
        task=task,
        condition=condition,
        seed=seed,
        decision_rate_hz=decision_rate_hz,
        minutes=minutes,
        evaluation_episodes=settings.evaluation_episodes,
        evaluation_max_steps=settings.evaluation_max_steps,
        episode_pause_s=settings.episode_pause_s,
        max_catch_up=settings.catch_up(decision_rate_hz),
        learner_settings=profile_settings(learner_profile, **dict(settings.learner_overrides)),
        blocking_waits=settings.stepped_clock,
        background_evaluation=background_evaluation,
        update_interval_s=update_interval_s,
    )
