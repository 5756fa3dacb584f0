"""What every session driven by the frame loop has: its game, decision ticks, a length, a start.

``PacedSession`` is the common part of the participant's practice
(``session.live.practice``) and of a teaching session (``session.live.teaching``): the game
environment seeded from the plan, the ``DecisionTicker`` that turns the frame
loop's ``dt`` into decisions up to (not at) the session's end, the ``SessionLength``
that says how much is left, and ``start``, which begins the first episode and stores the plan.
"""

from __future__ import annotations

from typing import Any, Protocol

from session import DecisionTicker, SessionLength, StoreRecorder
from session.live.game import GameEnvironment
from tasks import Task


class PacedPlan(Protocol):
    """What a paced session needs of its plan."""

    task: Task
    decision_rate_hz: float
    max_catch_up: int

    @property
    def env_seed(self) -> int: ...

    def record(self) -> dict[str, Any]: ...


class PacedSession:
    """A game paced at a plan's decision rate for ``duration_s`` seconds (None: open-ended)."""

    def __init__(self, plan: PacedPlan, recorder: StoreRecorder, duration_s: float | None) -> None:
        self.plan = plan
        self.recorder = recorder
        self.game = GameEnvironment(plan.task, plan.env_seed)
        self.ticker = DecisionTicker(plan.decision_rate_hz, plan.max_catch_up, end_s=duration_s)
        """Hands out no decision due at or after the end: a 60 s session at 10 Hz has 600 decisions."""
        self.length = SessionLength(duration_s)
        self.started = False
        self._between_since = 0.0

    def _begin_episode(self) -> None:
        self.game.reset()

    def start(self) -> None:
        """Reset the environment for the first episode and store the plan."""
        self._begin_episode()
        self.started = True
        self.recorder.event("session_start", self.plan.record(), now=0.0)

    @property
    def time(self) -> float:
        """Session time in seconds (pauses excluded)."""
        return self.ticker.time

    @property
    def remaining_s(self) -> float | None:
        """Seconds left, or None for an open-ended session."""
        return self.length.remaining_s(self.time)
