"""The final evaluation after the session closed: stored when done, progress shown, abandonment recorded."""

import re
import time

import pytest

from data import EpisodeRecord, EventRecord, RecordError, StoreStateError
from session.background import (
    ABANDONED,
    ENDED,
    STARTED,
    record_abandoned_evaluations,
    unfinished_evaluations,
)
from session.live.teaching import SessionState

RIGHT = 1


def finished_in_background(make_session, run_until, **plan):
    session = make_session("EAQPR", minutes=0.05, background_evaluation=True, **plan)  # 3 s of session time
    session.press_action(RIGHT)
    run_until(session, lambda s: s.over, dt=0.5)
    return session


def settle(evaluation, timeout_s=60.0):
    deadline = time.monotonic() + timeout_s
    while not evaluation.poll():
        assert time.monotonic() < deadline, "the evaluation did not finish"
        time.sleep(0.01)


def test_the_session_completes_before_its_evaluation_which_is_stored_when_done(
    make_session, line_store, run_until
):
    session = finished_in_background(make_session, run_until, evaluation_episodes=2)
    sid = session.recorder.session_id
    assert session.state is SessionState.FINISHED and line_store.session(sid).status == "completed"
    evaluation = session.background
    assert evaluation is not None and evaluation.session_id == sid
    assert [e.payload for e in line_store.events(kind=STARTED)] == [
        {"episodes": 2, "max_steps": 20, "noop_max": 0, "evaluation_seed": session.plan.evaluation_seed}
    ]
    settle(evaluation)
    episodes = line_store.episodes(sid)
    assert [e.evaluation for e in episodes][-2:] == [True, True] and not any(e.evaluation for e in episodes[:-2])
    assert [e.episode_index for e in episodes] == list(range(len(episodes)))
    assert all(e.length == 20 for e in episodes if e.evaluation)
    (end,) = line_store.events(kind=ENDED)
    assert end.session_id == sid
    assert end.payload["evaluation_returns"] == [round(e.episode_return, 3) for e in episodes if e.evaluation]
    assert end.payload["decisions"] == 40 and evaluation.progress.text == "all 2 episodes played"
    assert [e["decisions"] for e in end.payload["evaluation_episodes"]] == [20, 20]  # each episode's outcome
    assert evaluation.poll() and len(line_store.events(kind=ENDED)) == 1  # stored once


def test_progress_counts_episodes_and_decisions(make_session, run_until):
    session = finished_in_background(make_session, run_until, evaluation_episodes=3)
    evaluation = session.background
    seen = set()
    while not evaluation.poll():
        progress = evaluation.progress
        assert 0 <= progress.episodes_done <= 3 and progress.decisions <= 60
        assert progress.share == pytest.approx((min(progress.episodes_done, 3) + progress.episode_decisions / 20) / 3)
        assert 0.0 <= progress.share <= 1.0
        seen.add(progress.text)
        time.sleep(0.001)
    assert seen <= {"episode 1 of 3", "episode 2 of 3", "episode 3 of 3", "all 3 episodes played"}
    assert evaluation.progress.decisions == 60 and evaluation.progress.seconds > 0
    assert evaluation.progress.share == 1.0


def test_progress_share_known_answers():
    from session import EvaluationProgress

    assert EvaluationProgress(1, 4, 150, 2.0, 50, 100).share == pytest.approx((1 + 0.5) / 4)
    assert EvaluationProgress(0, 2, 30, 1.0, 30, 0).share == 0.0  # an unknown cap: episodes only
    assert EvaluationProgress(2, 2, 10, 1.0, 0, 5).share == 1.0
    assert EvaluationProgress(0, 0, 0, 0.0).share == 1.0


def test_leaving_at_once_abandons_the_evaluation_and_says_so(make_session, line_store, run_until):
    session = finished_in_background(make_session, run_until, evaluation_episodes=100_000)
    evaluation = session.background
    start = time.monotonic()
    evaluation.settle(leave_now=True, reason="signal SIGTERM")
    assert time.monotonic() - start < 10.0
    (abandoned,) = line_store.events(kind=ABANDONED)
    assert abandoned.payload["reason"] == "signal SIGTERM" and abandoned.payload["episodes"] == 100_000
    assert not any(e.evaluation for e in line_store.episodes(session.recorder.session_id))
    assert unfinished_evaluations(line_store) == ()


def test_a_stop_during_the_wait_abandons_it(make_session, line_store, run_until):
    session = finished_in_background(make_session, run_until, evaluation_episodes=100_000)
    calls = []
    session.background.settle(leave_now=False, reason="closed", stop_requested=lambda: calls.append(1) or len(calls) > 3)
    assert [e.payload["reason"] for e in line_store.events(kind=ABANDONED)] == ["closed"]


def test_an_evaluation_a_crash_left_unfinished_is_recorded_as_abandoned(make_session, line_store, wall_clock):
    session = make_session("PL")
    sid = session.recorder.session_id
    line_store.log_event(EventRecord(STARTED, wall_clock(), participant_id="T1", session_id=sid, payload={}))
    assert [e.session_id for e in unfinished_evaluations(line_store)] == [sid]
    assert record_abandoned_evaluations(line_store, wall_clock()) == (sid,)
    (abandoned,) = line_store.events(kind=ABANDONED)
    assert "program ended before the evaluation was stored" in abandoned.payload["reason"]
    assert record_abandoned_evaluations(line_store, wall_clock()) == ()  # recorded once
    session.interrupt("test")


def test_evaluation_episodes_go_to_running_or_completed_sessions_only(make_session, line_store):
    session = make_session("PL")
    sid = session.recorder.session_id
    session.interrupt("test")
    record = EpisodeRecord(sid, 0, -1.0, 5, evaluation=True)
    with pytest.raises(StoreStateError, match="is interrupted; evaluation episodes go to running or completed"):
        line_store.append_evaluation_episodes([record])
    with pytest.raises(RecordError, match="1 not evaluation"):
        line_store.append_evaluation_episodes([EpisodeRecord(sid, 0, -1.0, 5)])


def test_closing_the_app_says_on_the_terminal_what_it_waits_for(
    make_session, line_store, run_until, wall_clock, fonts, capsys
):
    from app.flow import SessionFlow
    from app.settings import AppSettings, KeyBindings

    calls = []

    def stop_requested():  # a Ctrl+C comes while the app waits for the evaluation
        calls.append(1)
        return len(calls) > 3

    flow = SessionFlow(
        line_store,
        None,
        AppSettings(),
        {"size": (1280, 720), "fonts": fonts, "keys": KeyBindings()},
        None,
        wall_time=wall_clock,
        stop_requested=stop_requested,
    )
    session = finished_in_background(make_session, run_until, evaluation_episodes=100_000)
    flow.evaluations.append(session.background)
    session.background.label = "Teaching session 3 of 5"
    flow.settle_evaluations("closed")
    err = capsys.readouterr().err
    assert re.search(r"storing the final evaluation of Teaching session 3 of 5 before closing \(episode \d+ of 100000", err)
    assert "Ctrl+C abandons it" in err
    assert [e.payload["reason"] for e in line_store.events(kind=ABANDONED)] == ["closed"]
    assert flow.evaluations == []
