"""The study-learning benchmark's version-2 report: medians [IQR] per condition and paired differences to PL."""

import math

import pytest

from experiments.study_medians import (
    MEASURES,
    Summary,
    condition_summaries,
    csv_rows,
    markdown,
    median_interval,
    paired_difference,
    participant_correction_accuracy,
    protocol_targets,
)


def _outcome(participant, condition, returns, *, gates=(0, 2), finished=(True, False), corrections=(8, 10)):
    return {
        "participant": participant,
        "condition": condition,
        "evaluation_returns": list(returns),
        "evaluation_episodes": [
            {"return": r, "decisions": 600, "finished": f, "gates_remaining": g, "noops": 0}
            for r, f, g in zip(returns, finished, gates, strict=True)
        ],
        "counts": {"corrections": 100, "rewards": 10, "punishments": 5, "queries_epistemic": 3,
                   "queries_aleatoric": 60, "passive_rewards": 2},
        "label_audit": {"correction_labels_right": corrections[0], "correction_labels": corrections[1],
                        "teacher_labels_right": 9, "teacher_labels": 12},
        "participant_style": {"name": "holder" if participant % 2 else "tapper"},
    }


def test_a_sessions_measures_are_its_evaluations_means_and_its_counts():
    o = _outcome(1, "PL", (-5000.0, -7000.0))
    values = {name: f(o) for name, (_, f) in MEASURES.items()}
    assert values["return"] == -6000.0 and values["gates_missed"] == 1.0 and values["finished"] == 0.5
    assert values["seconds"] == pytest.approx(40.0)  # 600 decisions of 4 frames at 60 per second
    assert values["feedback"] == 115 and values["queries_aleatoric"] == 60 and values["passive_labels"] == 2
    assert values["correction_accuracy"] == 0.8 and values["label_accuracy"] == 0.75


def test_summaries_are_medians_and_quartiles_over_participants():
    assert Summary.of([1.0, 2.0, 3.0, 4.0, math.nan]) == Summary(4, 2.5, 1.75, 3.25)
    assert Summary.of([]).n == 0 and math.isnan(Summary.of([math.nan]).median)
    outcomes = [_outcome(p, "PL", (-1000.0 * p, -1000.0 * p)) for p in (1, 2, 3)]
    table = condition_summaries(outcomes, ("PL", "EQ"))
    assert list(table) == ["PL"] and table["PL"]["return"] == Summary(3, -2000.0, -2500.0, -1500.0)


def test_paired_differences_are_medians_with_an_interval_and_the_exact_wilcoxon_test():
    outcomes = []
    for p in range(1, 6):
        outcomes += [_outcome(p, "PL", (-6000.0, -6000.0)), _outcome(p, "AQ", (-6000.0 + 100 * p, -6000.0 + 100 * p))]
    d = paired_difference(outcomes, "AQ", "return")
    assert (d.pairs, d.median, d.positive) == (5, 300.0, 5)
    assert d.p_value == pytest.approx(0.0625)  # 5 positive pairs: 2 / 2^5
    assert d.ci_low <= 300.0 <= d.ci_high
    assert paired_difference(outcomes[:2], "AQ", "return") is None  # one participant is no pair
    assert median_interval([4.0]) == (4.0, 4.0)


def test_the_report_lists_styles_measures_and_paired_differences():
    outcomes = [_outcome(p, c, (-5000.0 - p, -5000.0 - p)) for p in (1, 2) for c in ("PL", "EQ")]
    text = markdown(outcomes, ("PL", "EQ"), title="T")
    assert "4 sessions of 2 simulated participants (P1 holder, P2 tapper)" in text
    assert "| PL | 2 | -5,002 [-5,002, -5,001] | 1.0 [1.0, 1.0] | 50% [50, 50] |" in text
    assert "- return, EQ - PL: 0.0 [0.0, 0.0], p 1, positive for 0 of 2" in text
    rows = csv_rows(outcomes, ("PL", "EQ"))
    assert rows[0]["condition"] == "PL" and rows[0]["return_median"] == -5001.5 and rows[0]["return_n"] == 2


def test_the_protocols_targets_are_judged_on_the_stored_sessions():
    # P1 holder 8/10 and 6/10 right (70%), P2 tapper 5/10 twice (50%): median 60%, lowest 50%.
    outcomes = [_outcome(1, "PL", (-5000.0, -7000.0)), _outcome(1, "EQ", (-5000.0, -7000.0), corrections=(6, 10)),
                _outcome(2, "PL", (-6000.0, -6000.0), corrections=(5, 10), finished=(True, True)),
                _outcome(2, "EQ", (-6000.0, -6000.0), corrections=(5, 10))]
    assert participant_correction_accuracy(outcomes) == {1: 0.7, 2: 0.5}
    lines = protocol_targets(outcomes, evaluation_cap=600)
    assert lines[0].startswith("- target 1, corrections right (per participant, sessions pooled): median 60% "
                               "(>= 70%: not met), lowest 50% (P2, tapper; one below 60%: met)")
    # P2's episodes are equal (same return, same length): 2 of 4 sessions differ; 5 of 8 episodes finished.
    assert lines[1] == ("- target 3, evaluation: episodes differ in 2 of 4 sessions (every one: not met); 62% of 8 "
                        "episodes ended with the course (>= 90%: not met)")
    assert "8 of 8 ran to the cap of 600 decisions" in lines[2] and lines[2].endswith("course: -6,000)")
    assert not any("target 2" in line for line in lines)  # not the capacity check


def test_the_capacity_target_is_the_median_return_of_the_expert_participants():
    outcomes = [_outcome(p, "PL", (r, r)) for p, r in ((1, -5000.0), (2, -7000.0), (3, -5500.0))]
    for o in outcomes:
        o["participant_style"] = {"name": "expert"}
    lines = protocol_targets(outcomes)
    assert lines[0] == "- target 2, capacity: median greedy return -5,500 over 3 participants (>= -6,000: met)"
    assert not any("target 1" in line for line in lines)
