"""Protocol v2's screening: the alternatives' run specs, the calibration rule, the targets and the decision rule."""

import math

import pytest

from experiments.screening import (
    ALTERNATIVES,
    CALIBRATION_SEEDS,
    SCREENING_SEEDS,
    ScreeningRow,
    calibrated_threshold,
    calibration_specs,
    decide,
    get_alternative,
    quantile_at,
    screening_specs,
    version_1_thresholds,
)

GRID = [i / 100 for i in range(101)]


def _grid(epistemic, aleatoric):
    return {"levels": GRID, "epistemic": epistemic, "aleatoric": aleatoric}


def test_the_calibration_rule_is_the_mean_of_each_runs_quantile_at_one_minus_the_rate():
    runs = [_grid([0.01 * i for i in range(101)], [0.0] * 101), _grid([0.02 * i for i in range(101)], [1.0] * 101)]
    assert quantile_at(runs[0], "epistemic", 0.7) == pytest.approx(0.70)
    assert calibrated_threshold(runs, "epistemic", rate=0.3) == pytest.approx((0.70 + 1.40) / 2)
    assert calibrated_threshold(runs, "aleatoric", rate=0.2) == pytest.approx(0.5)
    with pytest.raises(ValueError, match="no level 0.705"):
        quantile_at(runs[0], "epistemic", 0.705)
    with pytest.raises(ValueError, match="at least one calibration run"):
        calibrated_threshold([], "epistemic", 0.3)


def test_calibration_runs_never_ask_use_their_own_seeds_and_the_papers_teacher():
    alternative = get_alternative("masks-regularised")
    specs = calibration_specs(alternative, "cartpole", "table")
    assert [s.method for s in specs] == ["ICREATe V.1"] * 2 + ["D-TAMER V.5"] * 2
    assert {s.seed for s in specs} == set(CALIBRATION_SEEDS)
    for spec in specs:
        settings = dict(spec.learner_settings)
        assert settings["epistemic_threshold"] == math.inf and settings["aleatoric_threshold"] == math.inf
        assert settings["bootstrap_mask_probability"] == 0.5 and spec.profile == "regularised"
        assert spec.teacher.model == "paper" and spec.teacher.mistake_rate == 0.4
        assert spec.teacher.feedback_episodes == 175 and spec.teaching_seconds is None
    study = calibration_specs(alternative, "skiing", "study")
    assert [s.method for s in study] == ["ICREATe V.1"] * 2
    assert all(
        s.decision_rate_hz == 15.0 and s.update_interval_s == 10.0 and s.teaching_seconds == 600.0 for s in study
    )


def test_an_alternative_with_the_same_calibration_runs_reuses_them():
    own = calibration_specs(get_alternative("masks-regularised"), "skiing", "table")
    reused = calibration_specs(get_alternative("masks-regularised-teacher-A"), "skiing", "table")
    assert own == reused


def test_screening_runs_are_row_16_in_the_tables_setting_and_aq_under_the_regional_teacher():
    thresholds = {
        "table": {"epistemic_threshold": 0.1, "aleatoric_threshold": 0.2},
        "study": {"epistemic_threshold": 0.3, "aleatoric_threshold": 0.4},
    }
    specs = screening_specs(get_alternative("masks-expressive"), "skiing", thresholds)
    table, region = specs[:3], specs[3:]
    assert [s.seed for s in table] == list(SCREENING_SEEDS) == [s.seed for s in region]
    for spec in table:
        assert spec.method == "ICREATe" and spec.teacher.correction_share == 0.5 and not spec.teacher.no_mistakes_in_aq
        assert spec.teacher.model == "paper" and spec.teacher.inconsistency == "uniform"
        assert dict(spec.learner_settings)["aleatoric_threshold"] == 0.2 and spec.teacher.feedback_episodes == 80
    for spec in region:
        assert spec.method == "AQ" and spec.teacher.inconsistency == "regional"
        assert spec.teacher.mistake_rate == 0.0 and spec.teacher.region_mistake_rate == 0.4
        assert dict(spec.learner_settings)["aleatoric_threshold"] == 0.4 and spec.teaching_seconds == 600.0
    keys = {s.key for a in ALTERNATIVES for s in screening_specs(a, "cartpole", thresholds)}
    assert len(keys) == 7 * 3 + 6 * 3  # teacher-A's region runs are masks-regularised's


def test_version_1_keeps_its_fixed_thresholds_in_both_settings():
    assert version_1_thresholds("skiing")["study"] == {
        "epistemic_threshold": 0.05,
        "aleatoric_threshold": 0.4,
        "reward_model_epistemic_threshold": 0.15,
    }


def _row(name, task, ret, *, first=0.6, last=0.1, lift=2.0, auroc=0.7, ratio=4.0, share=0.3):
    table = {
        "return": ret,
        "epistemic_query_share_first_tenth": first,
        "epistemic_query_share_last_quarter": last,
        "lift_epistemic": lift,
        "auroc_epistemic_agent_wrong": auroc,
    }
    region = {"aleatoric_region_ratio": ratio, "aleatoric_query_share_region": share}
    nan = math.nan
    table |= {
        k: nan
        for k in ("auroc_aleatoric_agent_wrong", "auroc_aleatoric_label_wrong", "agent_wrong_share", "query_share")
    }
    region |= {k: nan for k in ("aleatoric_query_share_outside", "auroc_aleatoric_region", "region_share")}
    return ScreeningRow(name, task, table, region)


def test_targets_are_met_by_their_thresholds_and_a_nan_fails():
    row = _row("v1", "cartpole", 100.0, first=0.6, last=0.3, lift=1.5, auroc=math.nan, ratio=3.0, share=0.61)
    assert row.met() == {"fade": True, "lift_e": True, "auroc_e": False, "region_ratio": True, "region_share": False}
    assert _row("v1", "cartpole", 1.0, first=0.0, last=0.0).met()["fade"] is False


def test_the_decision_counts_targets_and_return_guards_then_breaks_ties_by_return():
    rows = [
        _row("v1", "cartpole", 150.0, lift=1.0, auroc=0.5, ratio=1.0),
        _row("v1", "skiing", -6000.0, lift=1.0),
        _row("masks-expressive", "cartpole", 140.0),
        _row("masks-expressive", "skiing", -5000.0),
        _row("masks-regularised", "cartpole", 200.0),
        _row("masks-regularised", "skiing", -5500.0),
    ]
    decision = decide(rows)
    # all 10 targets for both mask rows; guards: expressive only on skiing, regularised on both
    assert decision.scores == {"v1": 6 + 2, "masks-expressive": 10 + 1, "masks-regularised": 10 + 2}
    assert decision.chosen == "masks-regularised"
    tied = [r for r in rows if r.alternative != "masks-expressive"] + [
        _row("masks-expressive", "cartpole", 210.0),
        _row("masks-expressive", "skiing", -5000.0),
    ]
    assert decide(tied).chosen == "masks-expressive"  # 12 each: the better return rank wins
