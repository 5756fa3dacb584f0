"""The simulated teachers of Sect. 4.1.1: Eq. (9), mistakes, one feedback budget for every learner, the variants."""

import numpy as np
import pytest

from learner import Correction, Evaluation, SettingsError
from session.simulated import (
    SimulatedTeacher,
    TeacherConfig,
    TeacherObservation,
    evaluation_label,
    wrong_correction,
)


def test_eq9_evaluation_label():
    assert evaluation_label(2, 2) == 1
    assert evaluation_label(2, 0) == -1


def test_wrong_correction_is_uniform_over_the_other_actions():
    rng = np.random.default_rng(0)
    draws = np.array([wrong_correction(1, 4, rng) for _ in range(8000)])
    assert 1 not in draws
    counts = np.bincount(draws, minlength=4)[[0, 2, 3]] / len(draws)
    np.testing.assert_allclose(counts, 1 / 3, atol=0.02)


def _run(config, steps, query_pattern, seed=0, n_actions=3, oracle=1, executed=1):
    teacher = SimulatedTeacher(config, n_actions, seed)
    out = []
    for t in range(steps):
        query = query_pattern(t)
        seen = TeacherObservation(oracle, query, query, None if t == 0 else oracle, None if t == 0 else executed)
        out.append((query, teacher.respond(seen)))
    return out


def test_passive_learner_gets_the_feedback_rate():
    out = _run(TeacherConfig(feedback_rate=0.3), 20_000, lambda t: False)
    assert np.mean([bool(f) for _, f in out]) == pytest.approx(0.3, abs=0.01)


def _episodes(config, pattern, *, episodes=20, length=1000, seed=0, agent_action=None):
    """Shares of steps with feedback per episode of ``length`` steps; ``pattern(episode, t)`` says who queries."""
    teacher = SimulatedTeacher(config, 3, seed)
    shares = []
    for episode in range(episodes):
        given = 0
        for t in range(length):
            query = pattern(episode, t)
            action = None if agent_action is None else agent_action(episode, t)
            seen = TeacherObservation(1, query, query, None if t == 0 else 1, None if t == 0 else 1, action)
            given += bool(teacher.respond(seen, now=0.1 * t))
        teacher.end_episode()
        shares.append(given / length)
    return np.array(shares), teacher


QUERY_PATTERNS = {
    "no queries": lambda e, t: False,
    "half, in blocks of 20": lambda e, t: (t // 20) % 2 == 0,
    "half, at random": lambda e, t: bool(np.random.default_rng(1000 * e + t).random() < 0.5),
    "every step": lambda e, t: True,
    "most early, few late": lambda e, t: (t % 10) < (9 if e < 10 else 1),
}


@pytest.mark.parametrize("pattern", QUERY_PATTERNS, ids=list(QUERY_PATTERNS))
def test_the_paper_teacher_spends_one_budget_whatever_the_learner_queries(pattern):
    """Sect. 4.1.1: r of the steps get feedback for passive and active learners alike, episode by episode."""
    shares, _ = _episodes(TeacherConfig(feedback_rate=0.3, correction_share=1.0), QUERY_PATTERNS[pattern])
    assert shares.mean() == pytest.approx(0.3, abs=0.01)
    assert np.all(np.abs(shares - 0.3) <= 0.05)  # every 1,000-step episode (Skiing's cap) gets r +- 0.05


def test_queries_take_the_budget_first_and_are_answered_at_random():
    out = _run(TeacherConfig(feedback_rate=0.3, correction_share=1.0), 20_000, lambda t: (t // 20) % 2 == 0)
    at_queries = [bool(f) for q, f in out if q]
    elsewhere = [bool(f) for q, f in out if not q]
    assert np.mean(at_queries) == pytest.approx(0.6, abs=0.03)  # r / (share queried) = 0.3 / 0.5
    assert np.mean(elsewhere) < 0.02  # nothing is left for the unqueried steps
    runs = np.diff(np.flatnonzero(np.diff(np.r_[0, at_queries, 0])))[::2]  # lengths of runs of answered queries
    assert runs.mean() < 3  # answered at random (runs of about 1 / (1 - 0.6)), not in stretches


def test_a_learner_that_queries_less_than_r_gets_the_rest_at_random():
    out = _run(TeacherConfig(feedback_rate=0.3, correction_share=1.0), 20_000, lambda t: t % 10 == 0)
    answered = [bool(f) for q, f in out if q]
    assert all(answered[1:]) and len(answered) == 2000  # every query answered (the first before q is known)
    assert np.mean([bool(f) for q, f in out if not q]) == pytest.approx(0.2 / 0.9, abs=0.02)


def test_the_error_driven_teacher_keeps_the_budget_and_prefers_the_agents_errors():
    """Error steps (agent's action != oracle's) get feedback w times as often; the total stays r."""
    config = TeacherConfig(feedback_rate=0.3, correction_share=1.0, model="error_driven", error_weight=4.0)
    wrong = lambda e, t: 0 if (t % 5) == 0 else 1  # noqa: E731 - the agent errs on one step in five
    shares, teacher = _episodes(config, QUERY_PATTERNS["no queries"], agent_action=wrong, episodes=10)
    assert shares.mean() == pytest.approx(0.3, abs=0.02)
    # p(error) = 0.3 * 4 / (1 + 3 * 0.2) = 0.75 and p(agrees) = 0.3 / 1.6 = 0.1875
    steps = SimulatedTeacher(config, 3, 1)
    given = {True: [], False: []}
    for t in range(20_000):
        action = wrong(0, t)
        seen = TeacherObservation(1, False, False, None if t == 0 else 1, None if t == 0 else 1, action)
        given[action != 1].append(steps.state.feedback_given)
        steps.respond(seen, now=0.1 * t)
        given[action != 1][-1] = steps.state.feedback_given - given[action != 1][-1]
    assert np.mean(given[True]) == pytest.approx(0.75, abs=0.03)
    assert np.mean(given[False]) == pytest.approx(0.1875, abs=0.01)


def test_the_error_driven_teacher_answers_after_a_response_time():
    """Feedback decided at t arrives Gamma(2, 0.28 s) later: at 10 decisions per second, about 5.6 steps on."""
    config = TeacherConfig(feedback_rate=0.05, correction_share=1.0, model="error_driven", mistake_rate=0.0)
    teacher = SimulatedTeacher(config, 3, 0)
    decided_at, arrived_at = [], []
    for t in range(40_000):
        before = teacher.tally.decided
        out = teacher.respond(TeacherObservation(1, False, False, None, None, 1), now=0.1 * t)
        if teacher.tally.decided > before:
            decided_at.append(t)
        if out:
            arrived_at.append(t)
    delays = np.array(arrived_at[:1000]) - np.array(decided_at[:1000])  # rarely two on their way: in order
    assert delays.min() >= 0 and delays.mean() == pytest.approx(5.6 + 0.5, abs=0.4)  # + rounding up to a decision
    assert teacher.tally.delivered == len(arrived_at)


def test_feedback_on_its_way_at_the_end_of_an_episode_is_dropped():
    config = TeacherConfig(feedback_rate=1.0, correction_share=1.0, model="error_driven")
    teacher = SimulatedTeacher(config, 3, 0)
    assert teacher.respond(TeacherObservation(1, False, False, None, None, 1), now=0.0) == ()  # not arrived yet
    teacher.end_episode()
    assert teacher.tally.dropped == 1 and teacher.tally.delivered == 0


def test_some_query_stretches_stay_silent():
    config = TeacherConfig(feedback_rate=0.3, query_response_probability=0.5, model="stretches")
    out = _run(config, 4_000, lambda t: (t // 20) % 2 == 0)
    stretches = [out[i : i + 20] for i in range(0, 4_000, 40)]
    silent = sum(all(not f for _, f in stretch) for stretch in stretches)
    assert 0.3 < silent / len(stretches) < 0.7


def test_mistake_rate_and_split():
    config = TeacherConfig(feedback_rate=1.0, mistake_rate=0.4, correction_share=0.5)
    out = [f[0] for _, f in _run(config, 20_000, lambda t: False, executed=1) if f]
    corrections = [f for f in out if isinstance(f, Correction)]
    evaluations = [f for f in out if isinstance(f, Evaluation)]
    assert len(corrections) / len(out) == pytest.approx(0.5, abs=0.02)
    assert np.mean([c.action != 1 for c in corrections]) == pytest.approx(0.4, abs=0.02)
    # executed == oracle, so a right evaluation is +1 and a mistaken one -1
    assert np.mean([e.h == -1 for e in evaluations]) == pytest.approx(0.4, abs=0.02)


def test_corrections_only_and_no_mistakes_in_aq():
    config = TeacherConfig(feedback_rate=1.0, correction_share=1.0, no_mistakes_in_aq=True)
    out = [f[0] for q, f in _run(config, 2_000, lambda t: True) if f]
    assert out and all(isinstance(f, Correction) and f.action == 1 for f in out)


def test_silent_after_the_feedback_episodes():
    teacher = SimulatedTeacher(TeacherConfig(feedback_rate=1.0, feedback_episodes=2), 2, 0)
    given = []
    for _ in range(3):
        given.append(sum(bool(teacher.respond(TeacherObservation(0, False, False, 0, 0))) for _ in range(50)))
        teacher.end_episode()
    assert given[0] > 40 and given[1] > 40 and given[2] == 0


def test_seeded_teacher_is_reproducible():
    config = TeacherConfig()
    assert _run(config, 500, lambda t: t % 7 < 3, seed=4) == _run(config, 500, lambda t: t % 7 < 3, seed=4)
    assert _run(config, 500, lambda t: t % 7 < 3, seed=4) != _run(config, 500, lambda t: t % 7 < 3, seed=5)


def test_bad_teacher_settings():
    with pytest.raises(SettingsError, match=r"mistake_rate must lie in \[0, 1\], got 1.5"):
        TeacherConfig(mistake_rate=1.5)
    with pytest.raises(SettingsError, match="feedback_episodes"):
        TeacherConfig(feedback_episodes=-1)
    with pytest.raises(SettingsError, match="teacher model must be one of paper, error_driven, stretches, got 'x'"):
        TeacherConfig(model="x")


def test_attention_span_limits_silent_spells_inside_a_long_stretch():
    base = {"feedback_rate": 0.5, "query_response_probability": 0.5, "query_feedback_rate": 0.5}

    def silent_windows(config):
        out = _run(config, 1000, lambda t: True)  # one stretch of 1000 queried steps
        windows = [out[i : i + 20] for i in range(1, 1000, 20)]
        return [all(not f for _, f in w) for w in windows]

    base["model"] = "stretches"
    spans = silent_windows(TeacherConfig(attention_span_steps=20, **base))
    assert 0.3 < np.mean(spans) < 0.7  # engagement redrawn every 20 steps: about half the windows silent
    whole = silent_windows(TeacherConfig(**base))
    assert all(whole) or not any(whole)  # drawn once: the whole stretch is silent or engaged
    with pytest.raises(SettingsError, match="attention_span_steps"):
        TeacherConfig(attention_span_steps=0)


def test_budget_probability_known_answers():
    from session.simulated import budget_probability

    assert budget_probability(0.3, 0.5, True) == pytest.approx(0.6)
    assert budget_probability(0.3, 0.5, False) == 0.0
    assert budget_probability(0.3, 0.1, True) == 1.0
    assert budget_probability(0.3, 0.1, False) == pytest.approx(0.2 / 0.9)
    for q in (0.01, 0.2, 0.3, 0.7, 0.99):
        expected = q * budget_probability(0.3, q, True) + (1 - q) * budget_probability(0.3, q, False)
        assert expected == pytest.approx(0.3)
