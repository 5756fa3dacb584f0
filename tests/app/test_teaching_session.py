"""A teaching session on the tiny line task: decisions, feedback, episodes, the final evaluation, records."""

import time
from collections import Counter

import pytest

from session.live.teaching import SessionState

RIGHT, LEFT = 1, 2
LEAVING_AT_ONCE_S = 10.0
"""A signal's interrupt must not wait for the work it abandons (hours of training, minutes of evaluation).

Well under that work, but not 1 s: one loaded CI machine took 2.7 s (the worker's last gradient step or
decision, the store's commit), where this machine takes 0.01 s.
"""


def stored(store, session):
    return store.steps(session.recorder.session_id)


def test_each_press_is_one_stored_feedback_and_a_correction_is_executed(make_session, line_store):
    session = make_session("EAQPR")
    session.advance(0.0)  # decision 0, no feedback
    session.press_action(RIGHT)
    session.release_action(RIGHT)
    session.reward()
    session.advance(0.1)  # decision 1 takes the correction
    session.advance(0.1)  # decision 2 takes the reward
    session.punish()
    session.toggle_hold()
    session.press_unsure()
    session.release_unsure()
    for _ in range(4):
        session.advance(0.1)
    steps = stored(line_store, session)
    assert [s.feedback_kind for s in steps] == [None, "correction", "reward", "punishment", "hold", "unsure", None]
    assert steps[1].executed_action == RIGHT and steps[1].feedback_label == RIGHT
    assert steps[4].feedback_label == 1 and session.gate.on_hold
    assert session.counts.corrections == 1 and session.counts.rewards == 1 and session.counts.punishments == 1
    assert [s.monotonic_time for s in steps] == pytest.approx([0.1 * i for i in range(7)])


def test_a_held_key_corrects_at_every_decision(make_session, line_store):
    session = make_session("PL")
    session.press_action(LEFT)
    session.advance(0.0)  # the first decision is due at once
    for _ in range(4):
        session.advance(0.1)
    session.release_action(LEFT)
    session.advance(0.1)
    kinds = [s.feedback_kind for s in stored(line_store, session)]
    assert kinds == ["correction"] * 5 + [None]
    assert session.counts.repeats == 4


def test_episodes_end_train_in_the_background_and_continue(make_session, line_store, run_until):
    session = make_session("EAQ", episode_steps=8)
    run_until(session, lambda s: len(s.returns) >= 3)
    episodes = line_store.episodes(session.recorder.session_id)
    assert [e.length for e in episodes] == [8, 8, 8]
    assert [e.episode_index for e in episodes] == [0, 1, 2]
    assert len(session.summaries) >= 2  # the agent's own summaries agree with the stored episodes
    for summary, episode in zip(session.summaries, episodes, strict=False):
        assert summary.counts == episode.counts  # one EpisodeCounts, from the agent and from the stored steps


def test_presses_between_episodes_are_discarded_and_recorded(make_session, line_store, run_until):
    session = make_session("EAQ", episode_steps=4)
    run_until(session, lambda s: s.state is SessionState.BETWEEN_EPISODES)
    assert not session.accepting_feedback
    session.reward()
    run_until(session, lambda s: s.state is SessionState.RUNNING)
    events = [e for e in line_store.events(kind="feedback_discarded")]
    assert [e.payload["kinds"] for e in events] == [["reward"]]
    assert events[0].payload["reason"] == "between episodes" and session.counts.discarded == 1


def test_time_up_evaluates_the_final_policy_off_screen_and_completes(make_session, line_store, run_until):
    session = make_session("EAQPR", minutes=0.05, evaluation_episodes=2)  # 3 s of session time
    session.press_action(RIGHT)
    run_until(session, lambda s: s.over, dt=0.5)
    assert session.state is SessionState.FINISHED
    sid = session.recorder.session_id
    episodes = line_store.episodes(sid)
    assert [e.evaluation for e in episodes][-2:] == [True, True]
    assert all(e.length == 20 for e in episodes if e.evaluation)  # capped by evaluation_max_steps
    assert line_store.session(sid).status == "completed"
    end = line_store.events(kind="session_end")[-1]
    assert end.payload["corrections"] == session.counts.corrections > 0
    assert end.payload["evaluation_returns"] == [round(e.episode_return, 3) for e in episodes if e.evaluation]


def test_the_last_presses_before_the_end_still_reach_a_decision(make_session, line_store, run_until):
    session = make_session("PL", minutes=0.01)  # 0.6 s: decisions at 0.0 .. 0.5
    session.advance(0.55)
    session.reward()
    session.punish()
    session.advance(0.1)  # time is up: both presses are taken by decisions before the session closes
    run_until(session, lambda s: s.over)
    kinds = Counter(s.feedback_kind for s in stored(line_store, session))
    assert kinds["reward"] == 1 and kinds["punishment"] == 1
    assert not line_store.events(kind="feedback_discarded")


def test_passive_learning_never_queries_and_interrupting_closes_the_session(make_session, line_store):
    session = make_session("PL")
    for _ in range(30):
        session.advance(0.1)
    assert session.counts.queries == 0 and not any(s.query for s in stored(line_store, session))
    session.interrupt("test")
    sid = session.recorder.session_id
    assert line_store.session(sid).status == "interrupted"
    assert line_store.events(kind="session_interrupted")[-1].payload["reason"] == "test"
    assert len(stored(line_store, session)) == session.counts.decisions > 20  # every decision stays stored


def test_passive_rewards_come_only_with_the_passive_condition(make_session, line_store):
    with_passive = make_session("EAQPR")
    without = make_session("EAQ")
    for session in (with_passive, without):
        for _ in range(40):  # 4 s of silent queries: longer than the 1.3 s grace period
            session.advance(0.1)
    assert with_passive.counts.queries > 0 and with_passive.counts.passive_rewards > 0
    assert without.counts.queries > 0 and without.counts.passive_rewards == 0
    assert sum(s.passive for s in stored(line_store, with_passive)) == with_passive.counts.passive_rewards


@pytest.mark.parametrize("time_scale", [1.0, 6.0])
def test_a_one_minute_session_at_10_hz_stores_600_decisions(make_session, line_store, time_scale):
    from app.clock import SteppedClock

    # one episode the whole minute: no pauses between episodes shift the decision grid
    session = make_session("PL", minutes=1.0, episode_steps=1000, blocking_waits=True)
    clock = SteppedClock(60.0, time_scale=time_scale)
    previous = clock.begin_frame()
    session.advance(0.0)
    while not session.over:
        now = clock.begin_frame()
        session.advance(now - previous)
        previous = now
    steps = stored(line_store, session)
    assert len(steps) == session.counts.decisions == 600 and session.ticker.dropped == 0
    assert [s.monotonic_time for s in steps] == pytest.approx([i / 10 for i in range(600)], abs=1e-9)
    end = line_store.events(kind="session_end")[-1].payload
    assert end["decisions"] == 600 and end["session_seconds"] == pytest.approx(60.0, abs=0.1)


def test_practice_ends_with_the_decisions_before_its_end(line_store, line_task, wall_clock):
    from dataclasses import replace

    from data import SessionRecord, StudyLedger
    from session import StoreRecorder
    from session.live.practice import PracticePlan, PracticeSession

    StudyLedger(line_store).add_participant("P1")
    task = replace(line_task, max_episode_steps=1000, env_kwargs={"episode_steps": 1000})
    session_id = line_store.start_session(SessionRecord("P1", "practice", "line", wall_clock()))
    practice = PracticeSession(
        PracticePlan(task, 1, 10.0, 0.1), StoreRecorder(line_store, session_id, "P1", wall_clock)
    )
    practice.start()
    for _ in range(70):  # 7 s in steps of 0.1 s: 6 s of practice
        practice.advance(0.1)
    assert practice.over and practice.summary()["decisions"] == 60
    assert [s.monotonic_time for s in line_store.steps(session_id)] == pytest.approx([i / 10 for i in range(60)])


def test_a_stop_request_ends_the_blocking_wait_for_an_update_and_the_session_at_once(make_session, line_store):
    """A signal during a stepped clock's wait for a long background update: the wait gives up, nothing waits more."""
    polls = []

    def stop_requested():
        polls.append(time.monotonic())
        return len(polls) > 5  # the wait has looked five times (about 0.1 s) before the signal comes

    session = make_session(
        "EAQ",
        episode_steps=8,
        blocking_waits=True,
        learner={"episode_update_steps": 1_000_000},  # hours of training: only a cancellation ends it soon
        stop_requested=stop_requested,
    )
    try:
        session.press_action(RIGHT)  # a correction at every decision: data for the update
        deadline = time.monotonic() + 30
        while not polls or session.state is not SessionState.BETWEEN_EPISODES:
            assert time.monotonic() < deadline, f"no wait for the update (state {session.state})"
            session.advance(0.1)  # episode 1, its update starts in the background, episode 2, then the wait
        assert len(polls) == 6 and session.agent.update_pending  # it gave up waiting; the update still trains
        start = time.monotonic()
        session.interrupt("signal SIGTERM")
        assert time.monotonic() - start < LEAVING_AT_ONCE_S
    finally:
        session.agent.cancel_update()
        session.agent.close()
    sid = session.recorder.session_id
    assert line_store.session(sid).status == "interrupted" and not session.agent.update_pending
    assert line_store.events(kind="session_interrupted")[-1].payload["reason"] == "signal SIGTERM"
    assert [e.length for e in line_store.episodes(sid)] == [8, 8]


def test_a_stop_request_abandons_the_final_evaluation_and_interrupts_the_session(make_session, line_store):
    """Closing the window lets an evaluation finish; a signal cannot wait for a hundred thousand episodes."""
    holder, polls = {}, []

    def stop_requested():
        if holder["session"].state is SessionState.EVALUATING:
            polls.append(time.monotonic())
        return len(polls) > 5  # the wait for the evaluation has looked five times before the signal comes

    session = make_session(
        "EAQPR", minutes=0.02, evaluation_episodes=100_000, blocking_waits=True, stop_requested=stop_requested
    )
    holder["session"] = session
    session.press_action(RIGHT)
    deadline = time.monotonic() + 30
    while not polls:
        assert time.monotonic() < deadline, f"no wait for the evaluation (state {session.state})"
        session.advance(0.1)  # 1.2 s of teaching, the last update, then the stepped clock waits for the evaluation
    assert len(polls) == 6 and session.state is SessionState.EVALUATING
    start = time.monotonic()
    session.interrupt("signal SIGINT")
    assert time.monotonic() - start < LEAVING_AT_ONCE_S
    sid = session.recorder.session_id
    assert line_store.session(sid).status == "interrupted"
    assert not [e for e in line_store.episodes(sid) if e.evaluation]
    assert line_store.events(kind="session_interrupted")[-1].payload["reason"] == "signal SIGINT"
    assert not line_store.events(kind="session_end")


def test_the_session_clock_holds_while_the_next_episode_waits_for_the_update(make_session, line_store):
    session = make_session("EAQ", episode_steps=3, learner={"episode_update_steps": 3000})
    for _ in range(3):
        session.press_action(RIGHT)
        session.advance(0.1)
    deadline = time.monotonic() + 60.0
    while not session.waiting_for_update:  # episode 1 ends; its update starts after the pause
        assert time.monotonic() < deadline
        session.press_action(RIGHT)
        session.advance(0.1)
        time.sleep(0.001)
    held_at = session.time
    for _ in range(5):
        session.advance(0.5)  # an update of 3000 steps outlasts these frames
    assert session.waiting_for_update and session.time == held_at  # no teaching time passes while it waits
    while session.waiting_for_update:
        assert time.monotonic() < deadline
        time.sleep(0.01)
        session.advance(0.1)
    assert session.state is SessionState.RUNNING and session.update_waits and session.update_waits[0] > 0
    session.interrupt("test")
    end = line_store.events(kind="session_interrupted")[-1].payload
    assert end["update_waits"] == len(session.update_waits)
    assert end["longest_update_wait_s"] == pytest.approx(max(session.update_waits), abs=1e-3)


def _run_stepped(session, frames=None, dt=0.1):
    """Advance a stepped-clock session by ``dt`` per frame until it is over (or for ``frames`` frames)."""
    session.advance(0.0)
    count = 0
    while not session.over and (frames is None or count < frames):
        session.advance(dt)
        count += 1


@pytest.mark.parametrize(("interval", "expected"), [(5.0, 11), (None, 0)])
def test_updates_start_within_an_episode_every_interval_of_session_time(make_session, line_store, interval, expected):
    # one episode the whole minute: only the interval starts updates (at 5, 10, ... 55 s of the 0.0 .. 59.9 s)
    session = make_session(
        "PL", minutes=1.0, episode_steps=1000, blocking_waits=True, update_interval_s=interval, evaluation_episodes=0
    )
    session.press_action(RIGHT)  # held: a correction at every decision, data for every update
    _run_stepped(session)
    assert session.state is SessionState.FINISHED and session.counts.decisions == 600
    assert session.in_episode_updates == expected
    assert session.agent.updates == expected + 1  # and the last update at the session's end
    assert [s.episode_index for s in stored(line_store, session)] == [0] * 600  # no episode was ended for them
    start = line_store.events(kind="session_start")[-1].payload
    end = line_store.events(kind="session_end")[-1].payload
    assert start["update_interval_s"] == interval and end["in_episode_updates"] == expected


def test_the_interval_counts_from_the_last_update_at_an_episode_end(make_session, line_store):
    # 15 s: episodes of 4 s (40 decisions) at 0, 4.2, 8.4 and 12.6 s (pauses of 0.2 s), the last cut at 15 s;
    # an interval of 3 s: one update 3 s into each whole episode, none in the last 2.4 s
    session = make_session("EAQ", minutes=0.25, episode_steps=40, blocking_waits=True, update_interval_s=3.0)
    session.press_action(LEFT)
    _run_stepped(session)
    assert [e.length for e in line_store.episodes(session.recorder.session_id) if not e.evaluation] == [40] * 3 + [24]
    assert session.in_episode_updates == 3
    assert session.agent.updates == 3 + 3 + 1  # within the episodes, at their three ends, at the session's end


def _scripted_presses(session, frames):
    """The same presses at the same frames, whatever the session does (discarded between episodes)."""
    session.advance(0.0)
    for frame in range(frames):
        if session.over:
            break
        if frame % 4 == 0:
            action = RIGHT if frame % 8 == 0 else LEFT
            session.press_action(action)
            session.release_action(action)
        elif frame % 7 == 3:
            session.reward()
        elif frame % 11 == 5:
            session.punish()
        session.advance(0.1)
    while not session.over:
        session.advance(0.1)


def test_a_stepped_run_with_updates_within_episodes_is_deterministic(make_session, line_store):
    runs = []
    for _ in range(2):
        session = make_session(
            "EAQPR",
            minutes=0.2,
            episode_steps=30,
            blocking_waits=True,
            update_interval_s=1.0,
            learner={"episode_update_steps": 60},
        )
        _scripted_presses(session, 130)
        assert session.state is SessionState.FINISHED and session.in_episode_updates > 5
        runs.append(
            [
                (s.episode_index, s.episode_step, s.monotonic_time, s.policy_action, s.executed_action)
                + (s.feedback_kind, s.query, s.passive, s.epistemic_uncertainty, s.aleatoric_uncertainty)
                for s in stored(line_store, session)
            ]
        )
        runs[-1].append(session.in_episode_updates)
    assert runs[0] == runs[1]
    assert len({step[3] for step in runs[0][:-1]}) > 1  # the policy changed its mind: the updates mattered


@pytest.mark.parametrize("bad", [0, -1.0, float("nan"), float("inf"), "5", True])
def test_a_plan_refuses_an_update_interval_that_is_not_a_positive_number(line_task, bad):
    from session import TeachingPlan

    with pytest.raises(ValueError, match="update_interval_s: expected None or a finite number of seconds > 0, got"):
        TeachingPlan(line_task, "PL", 0, 10.0, 1.0, update_interval_s=bad)
    assert TeachingPlan(line_task, "PL", 0, 10.0, 1.0, update_interval_s=5).update_interval_s == 5.0


def test_a_session_on_the_wall_clock_trains_in_a_process_and_stores_its_frame_timing(
    make_session, line_store, run_until
):
    session = make_session("EAQ", minutes=0.05, episode_steps=8)
    assert session.plan.trainer == "process"
    shown = 0

    def shown_frames(s):
        nonlocal shown
        if s.state is SessionState.RUNNING:
            s.count_frame()
            shown += 1
            if shown % 3 == 0:
                s.press_action(RIGHT)
                s.release_action(RIGHT)
        return s.over

    run_until(session, shown_frames)
    timing = line_store.events(kind="frame_timing")[-1].payload
    assert timing["frames"] == shown - 1 and timing["trainer"] == "process" and sum(timing["histogram"]) == shown - 1
    assert timing["decisions"] == len(session.decision_seconds) > 0
    assert timing["decision_rate_hz"] == pytest.approx(timing["decisions"] / session.time, abs=1e-3)
    assert set(timing) >= {"missed_deadlines", "longest_frame_s", "learner_wait_s", "within_budget", "budget"}
    end = line_store.events(kind="session_end")[-1].payload
    assert end["trainer"] == "process" and end["trainer_faults"] == 0 and session.agent.updates > 0


def test_a_trainer_that_dies_is_stored_as_a_fault_and_the_session_goes_on(make_session, line_store, run_until):
    session = make_session("EAQ", minutes=30.0, episode_steps=8)

    def corrected(s, until):
        if s.state is SessionState.RUNNING:
            s.press_action(RIGHT)
            s.release_action(RIGHT)
        return until(s)

    run_until(session, lambda s: corrected(s, lambda s: s.agent.last_update is not None))
    trainer = session.agent._background
    trainer._process.kill()  # as the OOM killer would (between two updates or during one)
    trainer._process.join(10)
    before = session.agent.last_update
    run_until(session, lambda s: corrected(s, lambda s: s.trainer_faults == 1 and s.agent.last_update is not before))
    faults = line_store.events(kind="trainer_fault")
    assert len(faults) == 1 and faults[0].payload["what"].startswith("the trainer process ended")
    assert faults[0].payload["what"].endswith("(exit code -9)")
    assert session.state in (SessionState.RUNNING, SessionState.BETWEEN_EPISODES)  # the session went on,
    assert trainer.pid is not None  # with a new trainer whose update came back
    session.interrupt("the test is over")
    assert line_store.session(session.recorder.session_id).status == "interrupted"


def test_a_stepped_session_stores_no_frame_timing(make_session, line_store, run_until):
    session = make_session("PL", minutes=0.02, blocking_waits=True, evaluation_episodes=0)
    run_until(session, lambda s: s.count_frame() or s.over)
    assert session.plan.trainer == "thread" and line_store.session(session.recorder.session_id).status == "completed"
    assert line_store.events(kind="frame_timing") == ()
