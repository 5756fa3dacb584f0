"""The study-learning benchmark's table from stored session outcomes (known answers)."""

import math

import pytest

from experiments.study_learning import (
    TABLE5_ORDER,
    Verdicts,
    condition_rows,
    evaluation_return,
    feedback_instances,
    markdown,
    paired_difference,
    verdicts,
)


def outcome(
    participant, condition, returns, *, corrections=10, rewards=2, punishments=1, queries=5, teaching=(-7000.0, -3000.0)
):
    return {
        "key": f"P{participant:03d}-{condition}",
        "participant": participant,
        "condition": condition,
        "evaluation_returns": list(returns),
        "teaching_returns": list(teaching),
        "counts": {
            "decisions": 9000,
            "corrections": corrections,
            "rewards": rewards,
            "punishments": punishments,
            "holds": 3,
            "unsure": 4,
            "queries": queries,
            "passive_rewards": 7,
        },
        "updates": 60,
    }


def test_feedback_instances_count_corrections_rewards_and_punishments_only():
    assert feedback_instances({"corrections": 10, "rewards": 2, "punishments": 1, "holds": 3, "unsure": 4}) == 13


def test_the_objective_measure_is_the_mean_evaluation_return_and_needs_episodes():
    assert evaluation_return(outcome(1, "PL", [-10000, -8000, -9000])) == -9000
    with pytest.raises(ValueError, match="no evaluation episodes"):
        evaluation_return(outcome(1, "PL", []))


def test_rows_average_over_participants_in_the_given_order():
    outcomes = [outcome(1, "AQ", [-8000]), outcome(2, "AQ", [-6000]), outcome(1, "PL", [-15000], corrections=20)]
    rows = condition_rows(outcomes, ("PL", "EQ", "AQ"))
    assert [r.condition for r in rows] == ["PL", "AQ"]  # EQ has no session and is left out
    pl, aq = rows
    assert aq.participants == 2 and aq.return_mean == -7000
    assert -8000 <= aq.return_ci_low <= aq.return_ci_high <= -6000
    assert pl.return_ci_low == pl.return_ci_high == -15000  # one value: that value twice
    assert pl.feedback_instances == 23 and pl.paper_return == -15387.21 and pl.paper_feedback == 14472.71


def test_paired_differences_use_only_participants_with_both_conditions():
    outcomes = [
        outcome(1, "PL", [-15000]),
        outcome(1, "AQ", [-9000]),
        outcome(2, "PL", [-10000]),
        outcome(2, "AQ", [-11000]),
        outcome(3, "AQ", [0]),
    ]
    d = paired_difference(outcomes, "AQ", "PL")
    assert d.pairs == 2 and d.mean == pytest.approx(2500.0) and d.positive == 1
    assert paired_difference(outcomes, "EQ", "PL") is None


def _all(means, feedback=None):
    feedback = feedback or {c: 100 for c in TABLE5_ORDER}
    return [outcome(1, c, [means[c]], corrections=feedback[c], rewards=0, punishments=0) for c in TABLE5_ORDER]


def test_verdicts_target_and_orderings():
    means = {"PL": -15000, "EQ": -12000, "AQ": -8500, "EAQ": -9500, "EAQPR": -7000}
    feedback = {"PL": 500, "EQ": 400, "AQ": 300, "EAQ": 200, "EAQPR": 100}
    found = verdicts(condition_rows(_all(means, feedback), TABLE5_ORDER))
    assert found.target == {"AQ": True, "EAQ": False, "EAQPR": True}
    assert found.performance_order == (True, True, False, True)
    assert Verdicts.word(found.performance_order) == "partly (3 of 4)"
    assert Verdicts.word(found.feedback_order) == "reproduced"
    assert Verdicts.word((False, False)) == "not reproduced"


def test_a_target_below_pl_is_not_met_even_above_the_bar():
    means = {"PL": -5000, "EQ": -6000, "AQ": -8000, "EAQ": -8000, "EAQPR": -8000}
    found = verdicts(condition_rows(_all(means), TABLE5_ORDER))
    assert found.target == {"AQ": False, "EAQ": False, "EAQPR": False}


def test_an_incomplete_run_has_no_verdicts_and_says_so():
    outcomes = [outcome(1, "PL", [-15000]), outcome(1, "AQ", [-8000])]
    assert verdicts(condition_rows(outcomes, TABLE5_ORDER)) is None
    text = markdown(outcomes, TABLE5_ORDER, title="t")
    assert "incomplete" in text and "| PL | 1 | -15,000 |" in text
    assert "AQ - PL: 7,000" in text


def test_the_report_of_a_complete_run_states_every_verdict():
    means = {"PL": -15000, "EQ": -12000, "AQ": -8500, "EAQ": -8000, "EAQPR": -7000}
    text = markdown(_all(means), TABLE5_ORDER, title="t")
    assert "target AQ >= -9,000 and > PL: met" in text
    assert "performance ordering: reproduced" in text
    assert "feedback ordering: not reproduced" in text  # equal counts: no inequality holds
    assert not math.isnan(condition_rows(_all(means), TABLE5_ORDER)[0].teaching_return_mean)


def test_the_teaching_return_leaves_out_the_episode_cut_short_by_the_sessions_end():
    rows = condition_rows([outcome(1, "PL", [-9000], teaching=(-12000, -10000, -2500))], ("PL",))
    assert rows[0].teaching_return_mean == -11000
    assert rows[0].episodes == 3  # every teaching episode is counted, the cut one too


def test_label_accuracy_is_pooled_over_the_audited_sessions_only():
    audited = outcome(1, "EAQPR", [-9000])
    audited["label_audit"] = {"teacher_labels": 30, "teacher_labels_right": 15, "passive_labels": 10, "passive_labels_right": 1}
    other = outcome(2, "EAQPR", [-9000])
    other["label_audit"] = {"teacher_labels": 10, "teacher_labels_right": 9, "passive_labels": 0, "passive_labels_right": 0}
    unaudited = outcome(3, "EAQPR", [-9000])
    row = condition_rows([audited, other, unaudited], ("EAQPR",))[0]
    assert row.teacher_label_accuracy == pytest.approx(24 / 40) and row.passive_label_accuracy == pytest.approx(0.1)
    assert math.isnan(condition_rows([unaudited], ("EAQPR",))[0].teacher_label_accuracy)
    assert "| 60% | 10% |" in markdown([audited, other, unaudited], ("EAQPR",), title="t")
