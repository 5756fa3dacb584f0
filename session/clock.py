"""Session time: a simulated clock for sweeps, decision ticks for the frame loop, a session's length.

- ``SimulatedClock``: advances by the task's ``step_seconds`` per decision, so passive
  rewarding (Eq. 8) sees the same time as with a person at the task's decision rate.
- ``DecisionTicker``: the frame loop's ``dt`` becomes decisions at a fixed rate of
  session time. The display runs at 60 frames per second and the game at its decision
  rate for people (e.g. 10 Hz); ``advance(dt)`` returns the session times of the
  decisions due. After a stall (or in a time-scaled run) at most ``max_catch_up`` are
  run in one frame: the older part of the backlog is dropped and counted, so a hiccup
  never makes the game jump ahead. A ticker with an end hands out no decision due at
  or after it: a 60 s session at 10 Hz has the 600 decisions at 0.0 .. 59.9 s, not 601.
- ``SessionLength``: the time left of a session of a given length (practice and teaching).

None of them reads a wall clock: time is what the caller says has passed. Sums of
``dt`` and multiples of 1 / rate are not exact in floating point (0.1 added 600 times
is 60.00000000000058), so times are compared with ``TIME_TOLERANCE_S``, and due times
are computed as a count of decisions over the rate, never by adding periods up.
"""

from __future__ import annotations

import math

from session.errors import SessionError

TIME_TOLERANCE_S = 1e-6
"""Times closer than this are the same moment (far below a frame or a decision period)."""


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
        """The session's time is over at ``time`` (a decision due then is not part of the session)."""
        return self.duration_s is not None and time >= self.duration_s - TIME_TOLERANCE_S


class DecisionTicker:
    """Session time and the decisions due at ``rate_hz``; the first decision is due at time 0.

    With ``end_s`` (the session's length) no decision due at or after ``end_s`` is handed
    out: the session has exactly the decisions of the rate before its end.
    """

    def __init__(self, rate_hz: float, max_catch_up: int, end_s: float | None = None) -> None:
        if not (math.isfinite(rate_hz) and rate_hz > 0):
            raise SessionError(f"expected a positive decision rate in Hz, got {rate_hz!r}")
        if max_catch_up < 1:
            raise SessionError(f"expected max_catch_up >= 1, got {max_catch_up}")
        self.rate_hz = float(rate_hz)
        self.period_s = 1.0 / self.rate_hz
        self.max_catch_up = int(max_catch_up)
        self.length = SessionLength(end_s)
        self.time = 0.0
        """Session time in seconds (sum of the ``dt`` given)."""
        self.decisions = 0
        """Decisions handed out so far."""
        self.dropped = 0
        """Decisions skipped because more than ``max_catch_up`` were due in one frame."""
        self._origin = 0.0
        """Session time of the latest (re)start of the decision grid."""
        self._index = 0
        """Decisions due since ``_origin`` that have been handed out or dropped."""

    @property
    def next_due(self) -> float:
        """Session time of the next decision (``_index`` decisions after the grid's origin)."""
        return self._origin + self._index / self.rate_hz

    def _check(self, dt: float) -> None:
        if not (math.isfinite(dt) and dt >= 0):
            raise SessionError(f"expected a finite dt >= 0 seconds, got {dt!r}")

    def advance(self, dt: float) -> list[float]:
        """Let ``dt`` seconds pass; the session times of the decisions to run now, in order."""
        self._check(dt)
        self.time += dt
        due: list[float] = []
        while self.next_due <= self.time + TIME_TOLERANCE_S and not self.length.is_up(self.next_due):
            due.append(self.next_due)
            self._index += 1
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
        self._origin = self.time
        self._index = 0
