"""The one teaching loop: teachers behind one protocol, a simulated run stored step by step like a person's."""

import numpy as np
import pytest

from common.vocabulary import EpisodeCounts, SessionKind
from data import StudyStore
from experiments.records import run_into_store
from experiments.run import RunSpec, run_learning, task_teacher
from learner import REWARD, Agent, Correction
from session import (
    EpisodeEnvironment,
    EpisodeLog,
    FeedbackGate,
    ScriptedTeacher,
    SessionError,
    SimulatedClock,
    SimulatedTeacher,
    Teacher,
    TeacherConfig,
    TeachingSession,
    TeachingView,
)
from tasks import get_task


class _Scripted:
    mistake_rate = 0.0
    feedback_probability = 1.0
    query_feedback_probability = 1.0
    correction_share = 1.0
    hold_probability = 0.0
    unsure_probability = 0.0


class _ListRecorder:
    def __init__(self):
        self.steps, self.episodes = [], []

    def step(self, **record):
        self.steps.append(record)

    def end_episode(self, thresholds, *, summary=None, now=None, episode_return=0.0):
        self.episodes.append((summary, now, episode_return))

    def evaluation_episode(self, episode, *, now=None):
        self.episodes.append(("evaluation", now, episode.episode_return))

    def event(self, kind, payload=None, *, now=None):
        pass

    def finish(self, status="completed"):
        pass


class _Silent:
    def __init__(self):
        self.views = []
        self.ended = 0

    def feedback(self, view, now):
        self.views.append((view.episode, view.episode_step, view.previous_action, now))
        return (Correction(1),) if view.episode_step == 0 else ()

    def end_episode(self):
        self.ended += 1


def test_every_teacher_answers_the_one_protocol():
    task = get_task("cartpole")
    rng = np.random.default_rng(0)
    teachers = (
        FeedbackGate(),
        SimulatedTeacher(TeacherConfig(), 2, rng, oracle=task.make_oracle()),
        ScriptedTeacher(_Scripted(), task.make_oracle(), (0, 1), rng),
    )
    assert all(isinstance(t, Teacher) for t in teachers)


def test_the_gate_hands_out_one_press_per_decision_through_the_protocol():
    gate = FeedbackGate()
    gate.reward(0.05)
    view = TeachingView(env=None, observation=None, episode=1, episode_step=0, previous_action=None, query_shown=False)
    assert gate.feedback(view, 0.1) == (REWARD,)
    assert gate.last_given.pressed_at == 0.05
    assert gate.feedback(view, 0.2) == () and gate.last_given is None


def test_a_session_runs_decide_feedback_step_record_and_updates_at_the_episode_end():
    task = get_task("cartpole")
    teacher, recorder = _Silent(), _ListRecorder()
    agent = Agent(task.observation_shape, task.n_actions, "HG-DAgger", seed=0, episode_update_steps=5)
    session = TeachingSession(agent, teacher, recorder, EpisodeEnvironment(task.make_env(seed=3)))
    clock = SimulatedClock(0.1)
    summary = session.run_episode(clock)
    n = len(recorder.steps)
    assert n == summary.counts.length == session.counts.decisions > 0
    assert [v[1] for v in teacher.views] == list(range(n))  # t within the episode
    assert [v[3] for v in teacher.views][:3] == pytest.approx([0.0, 0.1, 0.2])  # now = the clock before its tick
    assert teacher.views[1][2] == recorder.steps[0]["executed_action"]  # the teacher sees a_{t-1}
    assert recorder.steps[0]["feedback"] == (Correction(1),) and recorder.steps[0]["executed_action"] == 1
    assert summary.counts.corrections == session.counts.corrections == 1
    assert teacher.ended == 1 and not session.episode_open
    assert recorder.episodes == [(summary, pytest.approx(0.1 * n), session.returns[0])]
    assert session.update() is None  # nothing open: no second update


def test_a_light_log_needs_the_agents_counts():
    log = EpisodeLog({"run": "r"}, dataset_size=lambda: 0)
    with pytest.raises(SessionError, match="agent's own counts"):
        log.end_episode(None)


def test_a_simulated_run_stored_step_by_step_has_the_records_of_its_episode_log(tmp_path):
    teacher = task_teacher("cartpole", feedback_episodes=3)
    spec = RunSpec("cartpole", "ICREATe", 0, teacher, evaluation_episodes=2)
    light = run_learning(spec)
    with StudyStore.create(tmp_path / "s.sqlite") as store:
        session_id = run_into_store(store, spec, wall_time=lambda: 1.0)
        assert run_into_store(store, spec, wall_time=lambda: 1.0) is None  # stored once
        (session,) = store.sessions()
        assert session.kind == SessionKind.SIMULATED and session.status == "completed"
        steps = store.steps(session_id)
        episodes = store.episodes(session_id)
    rows = light.episodes
    assert len(steps) == sum(r["length"] for r in rows if r["teaching"])
    assert [e.evaluation for e in episodes] == [not r["teaching"] for r in rows]
    for episode, row in zip(episodes, rows, strict=True):
        assert episode.episode_return == pytest.approx(row["return"])  # CartPole: no truncation penalty
        assert episode.counts == EpisodeCounts(**{k: row[k] for k in EpisodeCounts.__dataclass_fields__})


class _ConstantOracle:
    def __init__(self, action):
        self.action, self.resets, self.observed = action, 0, []

    def reset(self, env):
        self.resets += 1

    def act(self, env, observation):
        return self.action

    def observe(self, executed_action):
        self.observed.append(executed_action)


def _view(episode=1, step=0, previous=None, shown=False):
    return TeachingView(
        env="env", observation=None, episode=episode, episode_step=step, previous_action=previous, query_shown=shown
    )


def test_the_scripted_rules_hold_for_a_while_then_release():
    class Holding(_Scripted):
        hold_probability = 1.0

    teacher = ScriptedTeacher(Holding(), _ConstantOracle(1), (0, 1), np.random.default_rng(0))
    (on,) = teacher.feedback(_view(), 10.0)
    assert on.active
    assert teacher.feedback(_view(), 11.9) == ()  # on hold for at least 2 s
    (off,) = teacher.feedback(_view(), 15.1)  # and at most 5 s
    assert not off.active


def test_the_scripted_rules_correct_with_the_expert_and_judge_the_last_action():
    oracle = _ConstantOracle(1)
    teacher = ScriptedTeacher(_Scripted(), oracle, (0, 1), np.random.default_rng(0))
    assert teacher.feedback(_view(step=0), 0.0) == (Correction(1),)  # the first step is always a correction

    class Judging(_Scripted):
        correction_share = 0.0

    judge = ScriptedTeacher(Judging(), oracle, (0, 1), np.random.default_rng(0))
    assert judge.feedback(_view(step=3, previous=1), 0.3) == (REWARD,)
    assert judge.feedback(_view(step=4, previous=0), 0.4)[0].h == -1
    assert oracle.resets == 2 and oracle.observed == [1, 0]  # reset once per teacher's episode; a_{t-1} observed


def test_the_scripted_rules_make_mistakes_at_their_rate():
    class Wrong(_Scripted):
        mistake_rate = 1.0

    teacher = ScriptedTeacher(Wrong(), _ConstantOracle(1), (0, 1, 2), np.random.default_rng(0))
    given = [teacher.feedback(_view(step=0), float(t))[0].action for t in range(200)]
    assert set(given) == {0, 2}  # never the expert's action, only actions with keys
