"""The regional simulated teacher (Sect. 3.2.2 in Sect. 4.1.1's teacher): mistakes where the judged state lies.

A fake region holds every other state (the observation is the step's number, even ones inside);
the oracle always answers 1 and the agent always executes 1, so a correction other than 1 and an
evaluation of -1 are the teacher's mistakes.
"""

import dataclasses
from types import SimpleNamespace

import numpy as np
import pytest

from learner import Correction, Evaluation, SettingsError
from learner.queries import QueryDecision
from session import TeachingView
from session.simulated import TEACHER_MODELS, SimulatedTeacher, TeacherConfig, TeacherObservation, task_region
from tasks import get_task


class EveryOtherState:
    """A fake region: the states with an even observation (the step number)."""

    def contains(self, env, observation):
        return int(observation) % 2 == 0


class Agent:
    """Predicts action 1, never queries (or always, for aleatoric uncertainty)."""

    def __init__(self, aleatoric=False):
        self.aleatoric = aleatoric

    def predict(self, observation):
        return SimpleNamespace(policy_action=1, query=QueryDecision(epistemic=False, aleatoric=self.aleatoric))


EVERY_OTHER_STATE = EveryOtherState()


@pytest.fixture
def drive(always_one):
    """``drive(config, ...)``: a simulated teacher whose oracle always answers 1, fed an agent that executes 1.

    Every decision's (s_t in the region, s_{t-1} in the region, feedback) through ``feedback(view, now)``.
    """

    def run(config, *, seed=0, episodes=20, length=500, region=EVERY_OTHER_STATE, aleatoric=False):
        teacher = SimulatedTeacher(config, 3, seed, oracle=always_one(), region=region)
        agent, out = Agent(aleatoric), []
        for episode in range(1, episodes + 1):
            for t in range(length):
                view = TeachingView(None, t, episode, t, None if t == 0 else 1, False, agent=agent)
                given = teacher.feedback(view, 0.1 * t)
                inside = teacher.last_in_region
                out.append((inside, t > 0 and (t - 1) % 2 == 0, given))
            teacher.end_episode()
        return out, teacher

    return run


def mistaken(value):
    return value.action != 1 if isinstance(value, Correction) else value.h == -1


REGIONAL = TeacherConfig(
    feedback_rate=1.0, correction_share=0.5, mistake_rate=0.0, region_mistake_rate=0.4, inconsistency="regional"
)


def test_mistakes_at_the_region_rate_inside_and_none_outside(drive):
    out, teacher = drive(REGIONAL)
    corrections = [(now, f[0]) for now, _, f in out if f and isinstance(f[0], Correction)]
    evaluations = [(before, f[0]) for _, before, f in out if f and isinstance(f[0], Evaluation)]
    # a correction judges s_t, an evaluation the previous step: both by the state they judge
    for judged in (corrections, evaluations):
        inside = [mistaken(f) for in_region, f in judged if in_region]
        outside = [mistaken(f) for in_region, f in judged if not in_region]
        assert len(inside) > 1500 and len(outside) > 1500
        assert np.mean(inside) == pytest.approx(0.4, abs=0.03)
        assert sum(outside) == 0
    tally = teacher.tally
    assert tally.mistakes == tally.mistakes_in_region == sum(mistaken(f[0]) for *_, f in out if f)
    assert tally.decided_in_region == sum(1 for c in corrections if c[0]) + sum(1 for e in evaluations if e[0])


def test_an_evaluation_of_a_state_in_the_region_uses_the_region_rate():
    config = dataclasses.replace(REGIONAL, correction_share=0.0, region_mistake_rate=1.0)
    teacher = SimulatedTeacher(config, 3, 0, region=EveryOtherState())
    judged_inside = TeacherObservation(1, False, False, 1, 1, in_region=False, previous_in_region=True)
    judged_outside = TeacherObservation(1, False, False, 1, 1, in_region=True, previous_in_region=False)
    assert all(teacher.respond(judged_inside) == (Evaluation(-1),) for _ in range(200))
    assert all(teacher.respond(judged_outside) == (Evaluation(1),) for _ in range(200))
    corrections = dataclasses.replace(config, correction_share=1.0)
    teacher = SimulatedTeacher(corrections, 3, 0, region=EveryOtherState())
    assert all(teacher.respond(judged_outside)[0].action != 1 for _ in range(200))  # s_t inside: always wrong
    assert all(teacher.respond(judged_inside) == (Correction(1),) for _ in range(200))


def test_no_mistakes_in_aq_holds_inside_the_region_too(drive):
    config = dataclasses.replace(REGIONAL, no_mistakes_in_aq=True, region_mistake_rate=1.0)
    out, teacher = drive(config, episodes=2, aleatoric=True)
    assert teacher.tally.decided > 500 and teacher.tally.mistakes == 0


def test_the_uniform_teacher_gives_the_same_feedback_as_before_for_a_seed():
    """Seed 0's first 40 steps as the teacher gave them before regions existed (computed with that code)."""
    teacher = SimulatedTeacher(TeacherConfig(feedback_rate=0.5), 3, 0, region=EveryOtherState())
    got = []
    for s in range(40):
        seen = TeacherObservation(1, s % 5 == 0, False, None if s == 0 else 1, None if s == 0 else s % 3)
        given = teacher.respond(seen)
        got.append(None if not given else given[0])
    c, e = Correction, Evaluation
    expected = [None, None, e(1), None, None, e(-1), None, c(1), None, e(-1), c(1), e(-1), None, None, None, e(-1)]
    expected += [None, None, e(-1), e(1), e(1), c(1), None, None, c(1), c(1), None, c(2), None, c(0), e(1), c(1)]
    expected += [None, e(1), None, c(1), None, None, None, None]
    assert got == expected


@pytest.mark.parametrize("model", TEACHER_MODELS)
def test_the_budget_is_the_same_in_both_modes_and_equal_rates_give_the_same_feedback(model, drive):
    base = TeacherConfig(model=model, feedback_rate=0.3, mistake_rate=0.4)
    uniform, _ = drive(base)
    regional, regional_teacher = drive(dataclasses.replace(base, inconsistency="regional", region_mistake_rate=0.9))
    uniform_share, regional_share = (np.mean([bool(f) for *_, f in out]) for out in (uniform, regional))
    assert uniform_share == pytest.approx(0.3, abs=0.01) and regional_share == pytest.approx(0.3, abs=0.01)
    assert regional_share == pytest.approx(uniform_share, abs=0.01)
    assert regional_teacher.tally.mistakes_in_region / regional_teacher.tally.decided_in_region > 0.85
    # a wrong correction draws its action, so other rates shift the later draws; equal rates give the same ones
    same_rates, _ = drive(dataclasses.replace(base, inconsistency="regional", region_mistake_rate=0.4), episodes=4)
    assert same_rates == uniform[: len(same_rates)]
    without_region, _ = drive(base, episodes=4, region=None)
    assert [f for *_, f in without_region] == [f for *_, f in uniform[: len(without_region)]]


def test_last_in_region_says_where_each_state_lies_and_is_none_without_a_region(drive):
    out, _ = drive(TeacherConfig(), episodes=1, length=6)
    assert [inside for inside, *_ in out] == [True, False, True, False, True, False]
    out, teacher = drive(TeacherConfig(), episodes=1, length=3, region=None)
    assert teacher.last_in_region is None and [inside for inside, *_ in out] == [None] * 3


def test_regional_settings_are_checked():
    with pytest.raises(SettingsError, match="teacher inconsistency must be one of uniform, regional, got 'local'"):
        TeacherConfig(inconsistency="local")
    with pytest.raises(SettingsError, match=r"region_mistake_rate must lie in \[0, 1\], got 1.5"):
        TeacherConfig(region_mistake_rate=1.5)
    with pytest.raises(SettingsError, match="'regional' needs a region"):
        SimulatedTeacher(REGIONAL, 3, 0)
    nowhere = dataclasses.replace(get_task("cartpole"), name="cartpole_nowhere", inconsistency_region=None)
    with pytest.raises(SettingsError, match="task 'cartpole_nowhere' has none"):
        SimulatedTeacher.for_task(REGIONAL, nowhere, 0)
    assert task_region(nowhere, TeacherConfig()) is None  # a uniform teacher needs none


def test_a_teacher_for_a_task_gets_its_region():
    task = get_task("cartpole")
    teacher = SimulatedTeacher.for_task(REGIONAL, task, 0)
    assert teacher.region is task.inconsistency_region and teacher.n_actions == 2
    assert "40% of the time in the task's inconsistency region and 0% elsewhere" in REGIONAL.mistakes_in_words
    assert TeacherConfig().mistakes_in_words == "wrong 40% of the time"
