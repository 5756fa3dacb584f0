"""The app's frame clocks: a stepped clock and the real-time clock that paces frames."""

import pytest

from app.clock import RealTimeClock, SteppedClock


def test_a_stepped_clock_advances_time_scale_over_fps_per_frame():
    clock = SteppedClock(60.0, time_scale=6.0)
    times = [clock.begin_frame() for _ in range(4)]
    assert times == pytest.approx([0.0, 0.1, 0.2, 0.3])


def test_the_real_time_clock_paces_frames_and_does_not_burst_after_a_stall():
    now = [100.0]
    sleeps = []

    def sleep(seconds):
        sleeps.append(seconds)
        now[0] += seconds

    clock = RealTimeClock(50.0, time_scale=2.0, monotonic=lambda: now[0], sleep=sleep)
    assert clock.begin_frame() == 0.0
    now[0] += 0.005
    clock.end_frame()
    assert sleeps == [pytest.approx(0.015)]
    assert clock.begin_frame() == pytest.approx(0.04)  # 20 ms of real time, scaled by 2
    now[0] += 0.5  # a stall of many frames
    clock.end_frame()
    assert len(sleeps) == 1  # no sleep, and the deadline restarts from now
    clock.begin_frame()
    clock.end_frame()
    assert sleeps[-1] == pytest.approx(0.02)
