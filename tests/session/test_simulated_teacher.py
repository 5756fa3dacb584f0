"""The simulated teacher of Sect. 4.1.1: Eq. (9), mistakes, rates and compensation."""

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


def test_active_learner_gets_the_same_amount_of_feedback():
    # queries in stretches of 20 steps out of every 40
    out = _run(TeacherConfig(feedback_rate=0.3), 20_000, lambda t: (t // 20) % 2 == 0)
    rate = np.mean([bool(f) for _, f in out])
    assert rate == pytest.approx(0.3, abs=0.015)
    at_queries = sum(bool(f) for q, f in out if q)
    assert at_queries > 0.5 * sum(bool(f) for _, f in out)  # most feedback answers queries


def test_some_query_stretches_stay_silent():
    out = _run(TeacherConfig(feedback_rate=0.3, query_response_probability=0.5), 4_000, lambda t: (t // 20) % 2 == 0)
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
    config = TeacherConfig(
        feedback_rate=1.0,
        correction_share=1.0,
        no_mistakes_in_aq=True,
        query_feedback_rate=1.0,
        query_response_probability=1.0,
    )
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


def test_attention_span_limits_silent_spells_inside_a_long_stretch():
    base = {"feedback_rate": 0.5, "query_response_probability": 0.5, "query_feedback_rate": 0.5}

    def silent_windows(config):
        out = _run(config, 1000, lambda t: True)  # one stretch of 1000 queried steps
        windows = [out[i : i + 20] for i in range(1, 1000, 20)]
        return [all(not f for _, f in w) for w in windows]

    spans = silent_windows(TeacherConfig(attention_span_steps=20, **base))
    assert 0.3 < np.mean(spans) < 0.7  # engagement redrawn every 20 steps: about half the windows silent
    whole = silent_windows(TeacherConfig(**base))
    assert all(whole) or not any(whole)  # drawn once: the whole stretch is silent or engaged
    with pytest.raises(SettingsError, match="attention_span_steps"):
        TeacherConfig(attention_span_steps=0)
