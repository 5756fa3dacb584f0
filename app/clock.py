"""The app's clocks: real time paced at the display rate, or a stepped clock for headless runs.

The main loop asks its ``FrameClock`` for the app time at the start of every
frame (``begin_frame``) and lets it pace the frame (``end_frame``). Scenes never
read a clock: they receive ``dt`` in ``update``. App time is scaled by
``time_scale``, which is how a ten-minute session passes in ten seconds.

- ``RealTimeClock``: ``time.monotonic`` times the scale; ``end_frame`` sleeps until
  the next frame is due (it never bursts to catch up after a stall).
- ``SteppedClock``: every frame advances exactly ``time_scale / fps`` seconds and
  nothing sleeps, so a run is as fast as the machine and independent of its load.
"""

from __future__ import annotations

import time
from abc import ABC, abstractmethod
from collections.abc import Callable

from app.errors import AppError

WallTime = Callable[[], float]
"""Unix time for records (``time.time`` in the app, a fake in tests)."""


class FrameClock(ABC):
    """App time per frame and frame pacing."""

    def __init__(self, fps: float, time_scale: float = 1.0) -> None:
        if not fps > 0:
            raise AppError(f"expected a positive frame rate, got {fps}")
        if not time_scale > 0:
            raise AppError(f"expected a positive time scale, got {time_scale}")
        self.fps = float(fps)
        self.time_scale = float(time_scale)
        self.frames = 0

    @property
    def frame_budget_s(self) -> float:
        """Real seconds per frame."""
        return 1.0 / self.fps

    @abstractmethod
    def begin_frame(self) -> float:
        """Start a frame; the app time (seconds, never decreasing) at its start."""

    @abstractmethod
    def end_frame(self) -> None:
        """Finish a frame: wait until the next one is due (or not, for a stepped clock)."""


class RealTimeClock(FrameClock):
    """Real time, scaled, with frames paced at ``fps``."""

    def __init__(
        self,
        fps: float,
        time_scale: float = 1.0,
        *,
        monotonic: Callable[[], float] = time.monotonic,
        sleep: Callable[[float], None] = time.sleep,
    ) -> None:
        super().__init__(fps, time_scale)
        self._monotonic = monotonic
        self._sleep = sleep
        self._origin = monotonic()
        self._deadline: float | None = None

    def begin_frame(self) -> float:
        now = self._monotonic()
        if self._deadline is None:
            self._deadline = now
        self.frames += 1
        return (now - self._origin) * self.time_scale

    def end_frame(self) -> None:
        assert self._deadline is not None, "end_frame before begin_frame"
        self._deadline += self.frame_budget_s
        now = self._monotonic()
        if now > self._deadline + self.frame_budget_s:
            self._deadline = now  # a stall: start afresh rather than rush frames out
            return
        if self._deadline > now:
            self._sleep(self._deadline - now)


class SteppedClock(FrameClock):
    """Every frame advances ``time_scale / fps`` app seconds; no waiting."""

    def begin_frame(self) -> float:
        now = self.frames * self.time_scale / self.fps
        self.frames += 1
        return now

    def end_frame(self) -> None:
        """Nothing to wait for."""


def make_clock(kind: str, fps: float, time_scale: float) -> FrameClock:
    """The clock called ``kind`` ("wall" or "stepped")."""
    if kind == "wall":
        return RealTimeClock(fps, time_scale)
    if kind == "stepped":
        return SteppedClock(fps, time_scale)
    raise AppError(f"expected clock 'wall' or 'stepped', got {kind!r}")
