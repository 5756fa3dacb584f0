"""The paired tests of the paper's claims and the evidence columns, with known answers."""

import math
from dataclasses import replace

import numpy as np
import pytest

from data.analysis.stats import holm
from experiments.claims import (
    ATARI_CLAIMS,
    TABLE1_CLAIMS,
    evaluate_claims,
    fig6_shape,
    mixed_episode_share,
    outcome,
    verdict,
)
from experiments.claims import paired_test as wilcoxon_signed_rank
from experiments.evidence import bootstrap_interval, row_evidence
from experiments.run import RunResult, RunSpec, task_teacher
from experiments.tables import TABLE1, TABLE2
from learner import get_condition


def test_wilcoxon_exact_known_answers():
    # all five differences positive: W+ = 15, two-sided exact p = 2 / 32
    t = wilcoxon_signed_rank([2, 3, 4, 5, 6], [1, 1, 1, 1, 1])
    assert (t.w_plus, t.w_minus, t.p_value, t.rank_biserial) == (15.0, 0.0, 0.0625, 1.0)
    # one negative difference of the smallest size: W+ = 14, p = 4 / 32 (as scipy's exact test)
    t = wilcoxon_signed_rank([-1, 2, 3, 4, 5], [0, 0, 0, 0, 0])
    assert (t.w_plus, t.w_minus, t.p_value) == (14.0, 1.0, 0.125)
    assert t.rank_biserial == pytest.approx(13 / 15)
    # zero differences are dropped; ties take mid-ranks
    t = wilcoxon_signed_rank([200, 200, 1, 1, 2], [200, 200, 0, 0, 0])
    assert (t.pairs, t.nonzero, t.w_plus) == (5, 3, 6.0)
    assert t.p_value == 0.25
    same = wilcoxon_signed_rank([200.0] * 4, [200.0] * 4)
    assert (same.p_value, same.rank_biserial, same.mean_difference) == (1.0, 0.0, 0.0)


def test_wilcoxon_refuses_unpaired_samples():
    with pytest.raises(ValueError, match="same non-zero length, got 2 and 3"):
        wilcoxon_signed_rank([1, 2], [1, 2, 3])


def test_holm_known_answer_and_outcomes():
    assert holm([0.01, 0.04, 0.03]) == pytest.approx([0.03, 0.06, 0.06])
    assert holm([0.5, 0.9]) == pytest.approx([1.0, 1.0])
    assert outcome(3.0, 0.01) == "holds"
    assert outcome(-3.0, 0.01) == "reversed"
    assert outcome(3.0, 0.2) == "no difference"
    assert verdict(["holds", "holds"]) == "reproduced"
    assert verdict(["holds", "no difference"]) == "partly"
    assert verdict(["reversed", "no difference"]) == "not reproduced"


def test_claims_refer_to_rows_of_their_tables():
    for comparisons, table in ((TABLE1_CLAIMS, TABLE1), (ATARI_CLAIMS, TABLE2)):
        numbers = {r.number for r in table.rows}
        assert all(a in numbers and b in numbers and a != b for _, a, b in comparisons)
    rows = {r.number: r for r in TABLE1.rows}
    for claim, a, b in TABLE1_CLAIMS:
        if claim == "d":  # the twin differs only in "no mistakes in AQ" (D-TAMER V.3 / V.4 are one algorithm)
            same = replace(get_condition(rows[a].method), name="") == replace(get_condition(rows[b].method), name="")
            assert same and rows[a].no_mistakes_in_aq and not rows[b].no_mistakes_in_aq


def test_evaluate_claims_on_known_returns():
    returns = {15: [200.0] * 10, 16: [190.0 + i for i in range(10)], 9: [200.0] * 10, 13: [200.0] * 10}
    comparisons, verdicts = evaluate_claims(TABLE1_CLAIMS, returns)
    assert [(c["claim"], c["better_row"], c["worse_row"]) for c in comparisons] == [
        ("b", 15, 9),
        ("b", 9, 13),
        ("d", 15, 16),
    ]
    by_rows = {(c["better_row"], c["worse_row"]): c for c in comparisons}
    assert by_rows[(15, 9)]["outcome"] == "no difference"
    # 15 > 16 on all 10 seeds: exact p = 2 / 1024, times 3 comparisons by Holm
    assert by_rows[(15, 16)]["p_value"] == pytest.approx(2 / 1024)
    assert by_rows[(15, 16)]["p_holm"] == pytest.approx(3 * 2 / 1024)
    assert by_rows[(15, 16)]["outcome"] == "holds"
    assert {v["claim"]: v["verdict"] for v in verdicts} == {"b": "not reproduced", "d": "reproduced"}
    # 16 (190-199) is below 15 (200) on 9 seeds and level on one: A ahead in 15 > 16; 15 = 9 and 9 = 13 are level
    assert {v["claim"]: v["ahead"] for v in verdicts} == {"b": 0, "d": 1}


def test_the_smallest_reachable_p_known_answers():
    from experiments.claims import smallest_holm_p, smallest_p

    assert smallest_p(5) == 2 / 32 == 0.0625  # 5 seeds: never below 0.05, whatever the Returns
    assert smallest_p(10) == pytest.approx(2 / 1024)
    assert smallest_p(1) == 1.0
    assert smallest_holm_p(5, 13) == 0.8125 > smallest_holm_p(10, 13) == pytest.approx(13 * 2 / 1024)
    assert smallest_holm_p(10, 22) == pytest.approx(0.04296875)  # Table 1: only a clean sweep of 10 seeds holds
    # the bound is reached: 5 pairs all one way give exactly 2 / 2^5
    assert wilcoxon_signed_rank([1.0, 2, 3, 4, 5], [0.0] * 5).p_value == pytest.approx(smallest_p(5))
    with pytest.raises(ValueError, match="at least one non-zero difference, got 0"):
        smallest_p(0)


def test_the_claims_file_says_when_the_seeds_cannot_decide():
    from experiments.claims import ATARI_CLAIMS
    from experiments.reproduce import claims_markdown

    five = {n: [float(n)] * 5 for n in range(1, 13)}  # ties: every comparison is level
    five[10] = [10.0, 11, 12, 13, 14]
    text = claims_markdown("table2", *evaluate_claims(ATARI_CLAIMS, five))
    assert "with 5 pairs the smallest two-sided exact p is 0.0625" in text
    assert "Holm over 13 comparisons makes the smallest adjusted p 0.812" in text
    assert "no comparison can hold at this number of seeds" in text
    assert "| (c) ICREATe beats HG-DAgger and D-TAMER | not reproduced | 0 of 2 | 2 of 2 |" in text
    ten = {n: [float(n) + i for i in range(10)] for n in (15, 16)}
    ten[15] = [200.0] * 10
    text = claims_markdown("table1", *evaluate_claims(TABLE1_CLAIMS, ten))
    assert "makes the smallest adjusted p 0.00195." in text and "cannot hold" not in text


def test_bootstrap_interval():
    assert bootstrap_interval([5.0]) == (5.0, 5.0)
    assert bootstrap_interval([3.0, 3.0, 3.0]) == (3.0, 3.0)
    values = np.random.default_rng(0).normal(100, 10, 30)
    low, high = bootstrap_interval(values)
    assert low < values.mean() < high
    # about 1.96 standard errors either side
    assert (high - low) / 2 == pytest.approx(1.96 * values.std(ddof=1) / math.sqrt(30), rel=0.2)
    with pytest.raises(ValueError):
        bootstrap_interval([])


def _result(lengths, corrections, queries, passive, audit):
    spec = RunSpec("cartpole", "ICREATe", 0, task_teacher("cartpole"))
    episodes = [
        {
            "teaching": True,
            "length": n,
            "corrections": c,
            "rewards": 0,
            "punishments": 0,
            "queries_total": q,
            "passive_rewards": p,
            "return": float(n),
        }
        for n, c, q, p in zip(lengths, corrections, queries, passive, strict=True)
    ]
    episodes.append({"teaching": False, "length": 200, "return": 200.0})
    return RunResult(spec, tuple(episodes), audit)


def test_row_evidence_known_answer():
    a = _result(
        [100, 100],
        [30, 30],
        [50, 100],
        [10, 0],
        {"teacher_labels": 60, "teacher_labels_right": 36, "passive_labels": 10, "passive_labels_right": 7},
    )
    b = _result(
        [200],
        [20],
        [0],
        [0],
        {"teacher_labels": 20, "teacher_labels_right": 12, "passive_labels": 0, "passive_labels_right": 0},
    )
    evidence = row_evidence([a, b], [200.0, 100.0])
    assert evidence["seeds"] == 2
    assert evidence["feedback_share"] == pytest.approx((0.3 + 0.1) / 2)
    assert evidence["query_share"] == pytest.approx((0.75 + 0.0) / 2)
    assert evidence["passive_labels"] == 5.0
    assert evidence["passive_label_accuracy"] == pytest.approx(0.7)
    assert evidence["teacher_label_accuracy"] == pytest.approx(48 / 80)
    assert 100.0 <= evidence["return_ci_low"] <= evidence["return_ci_high"] <= 200.0
    old = _result([100], [30], [0], [0], None)
    assert math.isnan(row_evidence([old], [1.0])["teacher_label_accuracy"])


def test_fig6_shape_known_curves():
    n = 40
    epistemic = np.linspace(1.0, 0.0, n)
    rise_fall = np.concatenate([np.linspace(0.0, 0.8, 15), np.linspace(0.8, 0.1, n - 15)])
    saturating = np.concatenate([np.linspace(0.0, 0.95, 10), np.full(n - 10, 0.95)])
    assert fig6_shape(epistemic, rise_fall)["aleatoric_shape"] == "rises then falls"
    assert fig6_shape(epistemic, saturating)["aleatoric_shape"] == "rises and saturates"
    assert fig6_shape(epistemic, np.zeros(n))["aleatoric_shape"] == "does not rise"
    assert fig6_shape(epistemic, rise_fall)["epistemic_falls"] is True
    assert fig6_shape(np.full(n, 0.5), rise_fall)["epistemic_falls"] is False
    with pytest.raises(ValueError, match="at least 15 episodes"):
        fig6_shape(epistemic[:10], rise_fall[:10])


def test_mixed_episode_share_counts_episodes_whose_ratio_is_strictly_inside():
    # per (run, episode): 0 and 1 are all-or-none episodes; 0.3 and 0.99 told states apart
    assert mixed_episode_share([[0.0, 1.0, 0.3, 1.0], [0.0, 0.99, 0.0, 1.0]]) == 2 / 8
    assert mixed_episode_share(np.ones(5)) == 0.0
    assert mixed_episode_share([0.5]) == 1.0
    with pytest.raises(ValueError, match="at least one episode's ratio, got none"):
        mixed_episode_share([])
    with pytest.raises(ValueError, match=r"ratios lie in \[0, 1\], got values from 0.0 to 1.5"):
        mixed_episode_share([0.0, 1.5])
