"""Session time: a simulated clock for sweeps, decision ticks for the frame loop, a session's length.

- ``SimulatedClock``: advances by the task's ``step_seconds`` per decision, so passive
  rewarding (Eq. 8) sees the same time as with a person at the task's decision rate.
- ``DecisionTicker``: the frame loop's ``dt`` becomes decisions at a fixed rate of
  session time. The display runs at 60 frames per second and the game at its decision
  rate for people (e.g. 10 Hz); ``advance(dt)`` returns the session times of the
  decisions due. After a stall (or in a time-scaled run) at most ``max_catch_up`` are
  run in one frame: the older part of the backlog is dropped and counted, so a hiccup
  never makes the game jump ahead.
- ``SessionLength``: the time left of a session of a given length (practice and teaching).

None of them reads a wall clock: time is what the caller says has passed.
"""

from __future__ import annotations

import math

from session.errors import SessionError


class SimulatedClock:
    """Time that advances by ``step_seconds`` per decision (``tick``), from 0."""

    def __init__(self, step_seconds: float) -> None:
        if not (math.isfinite(step_seconds) and step_seconds > 0):
            raise SessionError(f"expected a positive step length in seconds, got {step_seconds!r}")
        self.step_seconds = float(step_seconds)
        self.time = 0.0

    def tick(self) -> None:
        """One decision has passed."""
        self.time += self.step_seconds


class SessionLength:
    """A session of ``duration_s`` seconds (None: open-ended) and the time it has run."""

    def __init__(self, duration_s: float | None) -> None:
        if duration_s is not None and not (math.isfinite(duration_s) and duration_s >= 0):
            raise SessionError(f"expected a session length in seconds >= 0 or None, got {duration_s!r}")
        self.duration_s = duration_s

    def remaining_s(self, time: float) -> float | None:
        """Seconds left at session time ``time``, or None for an open-ended session."""
        return None if self.duration_s is None else max(0.0, self.duration_s - time)

    def is_up(self, time: float) -> bool:
        """The session's time is over at ``time``."""
        return self.duration_s is not None and time >= self.duration_s - 1e-9


class DecisionTicker:
    """Session time and the decisions due at ``rate_hz``; the first decision is due at time 0."""

    def __init__(self, rate_hz: float, max_catch_up: int) -> None:
        if not (math.isfinite(rate_hz) and rate_hz > 0):
            raise SessionError(f"expected a positive decision rate in Hz, got {rate_hz!r}")
        if max_catch_up < 1:
            raise SessionError(f"expected max_catch_up >= 1, got {max_catch_up}")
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
            raise SessionError(f"expected a finite dt >= 0 seconds, got {dt!r}")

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
