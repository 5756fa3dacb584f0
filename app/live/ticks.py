"""Decision ticks: the frame loop's ``dt`` becomes decisions at a fixed rate of session time.

The display runs at 60 frames per second and the game at its decision rate for
people (e.g. 10 Hz); ``DecisionTicker.advance(dt)`` returns the session times of
the decisions due. After a stall (or in a time-scaled run) at most
``max_catch_up`` are run in one frame: the older part of the backlog is dropped
and counted, so a hiccup never makes the game jump ahead.
"""

from __future__ import annotations

import math

from app.errors import AppError


class DecisionTicker:
    """Session time and the decisions due at ``rate_hz``; the first decision is due at time 0."""

    def __init__(self, rate_hz: float, max_catch_up: int) -> None:
        if not (math.isfinite(rate_hz) and rate_hz > 0):
            raise AppError(f"expected a positive decision rate in Hz, got {rate_hz!r}")
        if max_catch_up < 1:
            raise AppError(f"expected max_catch_up >= 1, got {max_catch_up}")
        self.rate_hz = float(rate_hz)
        self.period_s = 1.0 / self.rate_hz
        self.max_catch_up = int(max_catch_up)
        self.time = 0.0
        """Session time in seconds (sum of the ``dt`` given)."""
        self.decisions = 0
        """Decisions handed out so far."""
        self.dropped = 0
        """Decisions skipped because more than ``max_catch_up`` were due in one frame."""
        self._next_due = 0.0

    def _check(self, dt: float) -> None:
        if not (math.isfinite(dt) and dt >= 0):
            raise AppError(f"expected a finite dt >= 0 seconds, got {dt!r}")

    def advance(self, dt: float) -> list[float]:
        """Let ``dt`` seconds pass; the session times of the decisions to run now, in order."""
        self._check(dt)
        self.time += dt
        due: list[float] = []
        while self._next_due <= self.time + 1e-9:
            due.append(self._next_due)
            self._next_due += self.period_s
        if len(due) > self.max_catch_up:
            self.dropped += len(due) - self.max_catch_up
            due = due[-self.max_catch_up :]
        self.decisions += len(due)
        return due

    def idle(self, dt: float) -> None:
        """Let ``dt`` pass without decisions (between episodes)."""
        self._check(dt)
        self.time += dt

    def restart(self) -> None:
        """Make the next decision due now (the first step of a new episode)."""
        self._next_due = self.time
