"""A session's frame timing, as PsychoPy records frame intervals: what a participant saw of the display's pace.

The teaching screen reports every frame it shows (``LiveSession.count_frame``); a
``FrameTiming`` keeps the real interval since the previous one (``time.perf_counter``,
injected) and gives, at the session's end, the figures an experimenter needs to
judge the session: frames shown, deadlines missed (an interval longer than
``MISS_FACTOR`` frame budgets, the rule of ``bench/frame_pacing.py``), the longest
interval, a histogram of the intervals, and whether it stayed within the budget
(``FrameBudget``). The session adds the seconds it waited for the learner and the
decision rate it achieved, and stores all of it as one ``frame_timing`` event.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

MISS_FACTOR = 1.5
"""A frame misses its deadline when its interval is longer than this many frame budgets (1 / fps)."""

HISTOGRAM_EDGES_MS: tuple[float, ...] = (0.0, 10.0, 15.0, 18.0, 20.0, 25.0, 33.4, 50.0, 100.0, 250.0)
"""Left edges of the interval histogram's bins in milliseconds; the last bin holds everything from 250 ms on."""


@dataclass(frozen=True)
class FrameBudget:
    """What a session's frame timing must hold for the experimenter to take it as paced (else it is flagged)."""

    max_missed_share: float = 0.02
    """Share of frames that may miss their deadline."""
    max_longest_s: float = 0.1
    """Longest frame interval in seconds: longer is a freeze a participant sees."""


STUDY_BUDGET = FrameBudget()
"""The budget ``icreate participants``, the report and ``icreate check`` judge by."""


def interval_histogram(intervals_s: np.ndarray) -> list[int]:
    """Counts of frame intervals per bin of ``HISTOGRAM_EDGES_MS`` (the last bin open to the right)."""
    ms = np.clip(np.asarray(intervals_s, dtype=float) * 1000.0, 0.0, None)
    counts, _ = np.histogram(ms, bins=(*HISTOGRAM_EDGES_MS, math.inf))
    return [int(c) for c in counts]


def missed_deadlines(intervals_s: np.ndarray, fps: float) -> int:
    """How many intervals are longer than ``MISS_FACTOR`` frame budgets at ``fps``."""
    return int(np.count_nonzero(np.asarray(intervals_s, dtype=float) > MISS_FACTOR / fps))


def within_budget(frames: int, missed: int, longest_s: float, budget: FrameBudget = STUDY_BUDGET) -> bool:
    """The session held the frame budget: few enough deadlines missed and no freeze longer than allowed."""
    share = missed / frames if frames else 0.0
    return share <= budget.max_missed_share and longest_s <= budget.max_longest_s


class FrameTiming:
    """The intervals between the frames a session showed."""

    def __init__(self, fps: float, perf_counter: Callable[[], float]) -> None:
        if not (math.isfinite(fps) and fps > 0):
            raise ValueError(f"expected a positive frame rate, got {fps!r}")
        self.fps = fps
        self._perf = perf_counter
        self._last: float | None = None
        self._intervals: list[float] = []

    def frame(self) -> None:
        """A frame was shown now."""
        now = self._perf()
        if self._last is not None:
            self._intervals.append(now - self._last)
        self._last = now

    def pause(self) -> None:
        """The screen stopped (a pause, the session's end): the next frame starts a new run of intervals."""
        self._last = None

    @property
    def intervals(self) -> np.ndarray:
        """The intervals so far, in seconds."""
        return np.asarray(self._intervals, dtype=float)

    def summary(self, budget: FrameBudget = STUDY_BUDGET) -> dict[str, Any]:
        """The figures stored with the session (``frame_timing`` event)."""
        intervals = np.asarray(self._intervals, dtype=float)
        missed = missed_deadlines(intervals, self.fps)
        longest = float(intervals.max()) if intervals.size else 0.0
        return {
            "fps": self.fps,
            "frames": int(intervals.size),
            "missed_deadlines": missed,
            "missed_share": round(missed / intervals.size, 5) if intervals.size else 0.0,
            "longest_frame_s": round(longest, 4),
            "median_frame_s": round(float(np.median(intervals)), 5) if intervals.size else None,
            "histogram_edges_ms": list(HISTOGRAM_EDGES_MS),
            "histogram": interval_histogram(intervals),
            "budget": {"max_missed_share": budget.max_missed_share, "max_longest_s": budget.max_longest_s},
            "within_budget": within_budget(int(intervals.size), missed, longest, budget),
        }
