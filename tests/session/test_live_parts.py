"""The pieces of the live loop: the feedback gate and decision ticks (paced by the app's stepped clock)."""

import pytest

from app.clock import SteppedClock
from learner import HOLD_OFF, HOLD_ON, PUNISHMENT, REWARD, UNSURE, Correction
from session import DecisionTicker, FeedbackGate, SessionError, feedback_kind


def kinds(gate, decisions, start=0.0):
    out = []
    for i in range(decisions):
        given = gate.next_feedback(start + i)
        out.append(None if given is None else given.feedback)
    return out


def test_a_tap_between_decisions_counts_once():
    gate = FeedbackGate()
    gate.press_action(1, 0.05)
    gate.release_action(1)
    assert kinds(gate, 3) == [Correction(1), None, None]


def test_a_held_correction_repeats_every_decision_until_released():
    gate = FeedbackGate()
    gate.press_action(2, 0.0)
    given = [gate.next_feedback(t) for t in (0.1, 0.2, 0.3)]
    assert [g.feedback for g in given] == [Correction(2)] * 3
    assert [g.repeat for g in given] == [False, True, True]
    gate.release_action(2)
    assert gate.next_feedback(0.4) is None


def test_presses_keep_their_order_one_per_decision_and_the_latest_held_key_wins():
    gate = FeedbackGate()
    gate.press_action(1, 0.0)
    gate.reward(0.01)
    gate.press_action(2, 0.02)
    gate.punish(0.03)
    assert kinds(gate, 6) == [Correction(1), REWARD, Correction(2), PUNISHMENT, Correction(2), Correction(2)]


def test_hold_toggles_and_unsure_lasts_while_held():
    gate = FeedbackGate()
    gate.toggle_hold(0.0)
    gate.toggle_hold(0.0)
    gate.press_unsure(0.0)
    assert kinds(gate, 5) == [HOLD_ON, HOLD_OFF, UNSURE, UNSURE, UNSURE]
    gate.release_unsure()
    assert gate.next_feedback(9.0) is None
    assert not gate.on_hold


def test_discarded_presses_are_reported_by_kind():
    gate = FeedbackGate()
    gate.press_action(0, 0.0)
    gate.toggle_hold(0.0)
    gate.reward(0.0)
    assert gate.discard_pending() == ("correction", "hold", "reward")
    assert gate.pending == 0
    assert feedback_kind(HOLD_OFF) == ("hold", 0)
    assert feedback_kind(UNSURE) == ("unsure", None)


def test_decisions_come_at_the_rate_and_a_stall_runs_at_most_the_catch_up():
    ticker = DecisionTicker(10.0, max_catch_up=3)
    assert ticker.advance(0.0) == [0.0]
    assert ticker.advance(0.05) == []
    assert ticker.advance(0.05) == pytest.approx([0.1])
    due = ticker.advance(1.0)  # a one-second stall: 10 decisions due
    assert due == pytest.approx([0.9, 1.0, 1.1])
    assert ticker.dropped == 7
    ticker.idle(0.5)
    ticker.restart()
    assert ticker.advance(0.0) == pytest.approx([1.6])
    with pytest.raises(SessionError, match="expected a positive decision rate"):
        DecisionTicker(0.0, 1)
    with pytest.raises(SessionError, match="expected a finite dt >= 0 seconds, got -1"):
        ticker.advance(-1)


@pytest.mark.parametrize(("fps", "time_scale", "catch_up"), [(60.0, 1.0, 3), (60.0, 6.0, 3), (50.0, 25.0, 5)])
def test_a_session_at_its_rate_ends_with_the_decisions_before_its_end(fps, time_scale, catch_up):
    # 60 s at 10 Hz: 600 decisions at 0.0 .. 59.9 s; the one due at exactly 60.0 s is not part of it
    clock = SteppedClock(fps, time_scale=time_scale)
    ticker = DecisionTicker(10.0, max_catch_up=catch_up, end_s=60.0)
    previous = clock.begin_frame()
    due = ticker.advance(0.0)  # the first frame, as the app's loop gives it (dt 0)
    for _ in range(int(70 * fps / time_scale)):  # ten seconds past the end
        now = clock.begin_frame()
        due += ticker.advance(now - previous)
        previous = now
    assert len(due) == ticker.decisions == 600 and ticker.dropped == 0
    assert due == pytest.approx([i / 10 for i in range(600)], abs=1e-9)
    assert max(due) < 60.0 - 0.05


def test_due_times_are_counted_not_summed_and_an_end_is_exclusive():
    ticker = DecisionTicker(10.0, max_catch_up=1, end_s=0.3)
    assert [len(ticker.advance(dt)) for dt in (0.0, 0.1, 0.1, 0.1, 0.1)] == [1, 1, 1, 0, 0]
    assert ticker.next_due == 0.3  # 3 / 10 exactly (0.1 + 0.1 + 0.1 is 0.30000000000000004)
    assert ticker.decisions == 3 and ticker.dropped == 0  # 0.0, 0.1, 0.2; not 0.3
    ticker = DecisionTicker(10.0, max_catch_up=1000)
    assert len(ticker.advance(60.0)) == 601  # without an end the ticker runs on: 60.0 is due
    ticker = DecisionTicker(10.0, max_catch_up=1000, end_s=60.0)
    assert len(ticker.advance(59.999_999_9)) == 600  # within a microsecond of the end is the end
