"""A session's frame timing: intervals, missed deadlines, the histogram and the budget, with known answers."""

import numpy as np
import pytest

from session.live.frame_timing import (
    HISTOGRAM_EDGES_MS,
    FrameBudget,
    FrameTiming,
    interval_histogram,
    missed_deadlines,
    within_budget,
)


def test_a_deadline_is_missed_past_one_and_a_half_frame_budgets():
    at_60 = np.array([1 / 60, 0.025, 0.0251, 0.2])
    assert missed_deadlines(at_60, 60.0) == 2  # 25 ms is exactly 1.5 budgets: not missed


def test_the_histogram_counts_each_interval_once_and_keeps_long_ones_in_the_last_bin():
    counts = interval_histogram(np.array([0.005, 0.0166, 0.0166, 0.04, 0.3, 5.0]))
    assert len(counts) == len(HISTOGRAM_EDGES_MS) and sum(counts) == 6
    assert counts[0] == 1 and counts[2] == 2 and counts[6] == 1 and counts[-1] == 2


def test_the_budget_allows_a_share_of_misses_and_no_freeze():
    budget = FrameBudget(max_missed_share=0.02, max_longest_s=0.1)
    assert within_budget(100, 2, 0.05, budget) and not within_budget(100, 3, 0.05, budget)
    assert not within_budget(100, 0, 0.101, budget) and within_budget(0, 0, 0.0, budget)


def test_frame_timing_measures_the_intervals_between_shown_frames_and_a_pause_breaks_the_run():
    times = iter([0.0, 1 / 60, 2 / 60, 2 / 60 + 0.3, 10.0, 10.0 + 1 / 60])
    timing = FrameTiming(60.0, lambda: next(times))
    for _ in range(4):
        timing.frame()
    timing.pause()
    timing.frame()
    timing.frame()
    summary = timing.summary(FrameBudget(max_missed_share=0.5, max_longest_s=0.25))
    assert summary["frames"] == 4 and summary["missed_deadlines"] == 1 and summary["missed_share"] == 0.25
    assert summary["longest_frame_s"] == 0.3 and summary["within_budget"] is False
    assert summary["median_frame_s"] == pytest.approx(1 / 60, abs=1e-5)


def test_a_frame_rate_must_be_positive():
    with pytest.raises(ValueError, match="expected a positive frame rate, got 0"):
        FrameTiming(0, lambda: 0.0)
