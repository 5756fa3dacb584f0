"""The statistics against textbook formulas computed by hand (the ``textbook`` fixture): Friedman, W, Wilcoxon, Holm."""

import itertools
import math

import numpy as np
import pytest

from data.analysis.errors import AnalysisError
from data.analysis.markdown import markdown_table
from data.analysis.stats import (
    describe,
    exact_signed_rank_p,
    friedman,
    holm,
    kendalls_w,
    pairwise_wilcoxon,
    wilcoxon_signed_rank,
)


def test_describe_uses_the_values_present_and_the_sample_sd():
    result = describe([2.0, 4.0, float("nan"), 9.0])
    assert result.n == 3
    assert result.mean == pytest.approx(5.0)
    assert result.sd == pytest.approx(math.sqrt(((2 - 5) ** 2 + (4 - 5) ** 2 + (9 - 5) ** 2) / 2))
    assert describe([3.0]).n == 1 and math.isnan(describe([3.0]).sd)
    empty = describe([])
    assert empty.n == 0 and math.isnan(empty.mean)


def test_friedman_without_ties_matches_the_textbook_formula(textbook):
    matrix = [
        [1.0, 2.0, 3.0, 4.0, 5.0],
        [2.0, 1.0, 4.0, 3.0, 5.0],
        [1.0, 3.0, 2.0, 5.0, 4.0],
        [1.0, 2.0, 3.0, 5.0, 4.0],
    ]
    result = friedman(matrix)
    expected = textbook.friedman(matrix)
    # no ties: 12 / (N k (k+1)) * sum R^2 - 3 N (k+1), with R = 5, 8, 12, 17, 18
    assert expected == pytest.approx(12 / (4 * 5 * 6) * (25 + 64 + 144 + 289 + 324) - 3 * 4 * 6)
    assert result.chi2 == pytest.approx(expected)
    assert result.df == 4 and (result.n, result.k) == (4, 5)
    assert result.p_value == pytest.approx(textbook.chi2_sf_df4(expected))
    assert result.kendalls_w == pytest.approx(expected / (4 * 4))
    assert result.mean_ranks == pytest.approx((5 / 4, 8 / 4, 12 / 4, 17 / 4, 18 / 4))


def test_friedman_with_ties_matches_the_tie_corrected_formula(textbook):
    matrix = [[10.0, 10.0, 20.0, 30.0, 30.0], [5.0, 7.0, 7.0, 7.0, 9.0], [1.0, 2.0, 3.0, 3.0, 2.0]]
    result = friedman(matrix)
    assert result.chi2 == pytest.approx(textbook.friedman(matrix))
    assert result.p_value == pytest.approx(textbook.chi2_sf_df4(textbook.friedman(matrix)))


def test_perfect_agreement_gives_w_one():
    matrix = [[1.0, 2.0, 3.0], [10.0, 20.0, 30.0], [0.1, 0.2, 0.3]]
    assert friedman(matrix).kendalls_w == pytest.approx(1.0)
    assert kendalls_w(6.0, 3, 3) == pytest.approx(1.0)


def test_friedman_without_variation_is_undefined_not_an_error():
    result = friedman([[3.0, 3.0, 3.0], [5.0, 5.0, 5.0]])
    assert math.isnan(result.chi2) and math.isnan(result.p_value) and math.isnan(result.kendalls_w)
    assert result.mean_ranks == (2.0, 2.0, 2.0)


@pytest.mark.parametrize(
    ("matrix", "message"),
    [
        ([[1.0, 2.0, 3.0]], "at least 2 complete participants"),
        ([[1.0, 2.0], [2.0, 1.0]], "at least 3 conditions"),
        ([[1.0, 2.0, float("nan")], [1.0, 2.0, 3.0]], "complete blocks"),
        ([1.0, 2.0, 3.0], "2-d array"),
    ],
)
def test_friedman_rejects_what_it_cannot_test(matrix, message):
    with pytest.raises(AnalysisError, match=message):
        friedman(matrix)


def test_wilcoxon_exact_without_ties_matches_enumeration(textbook):
    x = [10.0, 12.0, 9.0, 15.0, 11.0, 8.0, 14.0]
    y = [11.5, 15.0, 13.0, 14.5, 17.0, 15.0, 21.5]  # |d| = 1.5, 3, 4, 0.5, 6, 7, 7.5: distinct
    result = wilcoxon_signed_rank(x, y)
    p, w_plus, w_minus = textbook.wilcoxon(x, y)
    assert result.method == "exact"
    assert (result.w_plus, result.w_minus) == (w_plus, w_minus) == (27.0, 1.0)
    assert result.statistic == 1.0
    assert result.p_value == pytest.approx(p)
    assert result.rank_biserial == pytest.approx((27 - 1) / 28)
    assert result.median_difference == pytest.approx(4.0)


def test_wilcoxon_with_ties_and_zeros_is_an_exhaustive_permutation_test(textbook):
    x = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0]
    y = [2.0, 1.0, 5.0, 4.0, 9.0, 8.0, 10.0, 8.0]  # d = 1, -1, 2, 0, 4, 2, 3, 0: ties and two zeros
    result = wilcoxon_signed_rank(x, y)
    p, w_plus, w_minus = textbook.wilcoxon(x, y)
    assert result.method == "permutation"
    assert (result.n, result.n_nonzero) == (8, 6)
    assert (result.w_plus, result.w_minus) == (w_plus, w_minus)
    assert result.p_value == pytest.approx(p)


def test_wilcoxon_on_large_samples_with_ties_uses_the_tie_corrected_normal_approximation(textbook):
    x = [float(v) for v in range(20)]
    y = [v + d for v, d in zip(x, [1, 2, -1, 3, 1, 2, 2, -2, 4, 1, 3, -1, 2, 5, 1, 0, 2, 3, -3, 1], strict=True)]
    d = [b - a for a, b in zip(x, y, strict=True) if b != a]
    n = len(d)
    ranks = textbook.average_ranks([abs(v) for v in d])
    w_plus = sum(r for r, v in zip(ranks, d, strict=True) if v > 0)
    ties = sum(t**3 - t for t in (sum(abs(v) == a for v in d) for a in {abs(v) for v in d}))
    z = (w_plus - n * (n + 1) / 4) / math.sqrt(n * (n + 1) * (2 * n + 1) / 24 - ties / 48)
    result = wilcoxon_signed_rank(x, y)
    assert result.method == "normal"
    assert result.w_plus == pytest.approx(w_plus)
    assert result.p_value == pytest.approx(math.erfc(abs(z) / math.sqrt(2)))


def test_exact_signed_rank_p_known_answers():
    assert exact_signed_rank_p([1.0, 2.0, 3.0, 4.0, 5.0]) == 2 / 32  # all one sign: the two extreme patterns
    assert exact_signed_rank_p([-1.0, 2.0, 3.0, 4.0, 5.0]) == 4 / 32  # W+ = 14: W+ in {0, 1, 14, 15}
    assert exact_signed_rank_p([1.0, 1.0, 2.0]) == 2 / 8  # mid-ranks 1.5, 1.5, 3: W+ = 6 or 0 of 8 patterns
    assert exact_signed_rank_p([2.0, -2.0]) == 1.0  # W+ at its centre
    with pytest.raises(AnalysisError, match="non-zero difference"):
        exact_signed_rank_p([1.0, 0.0])


def test_wilcoxon_exact_keeps_the_exhaustive_test_past_the_permutation_limit(textbook):
    x = [0.0] * 15
    y = [1.0, 2.0, -1.0, 3.0, 1.0, 2.0, 2.0, -2.0, 4.0, 1.0, 3.0, -1.0, 2.0, 0.0, 1.0]  # ties and a zero, 15 pairs
    p, w_plus, w_minus = textbook.wilcoxon(x, y)
    default, exact = wilcoxon_signed_rank(x, y), wilcoxon_signed_rank(x, y, exact=True)
    assert default.method == "normal" and exact.method == "permutation"
    assert (exact.w_plus, exact.w_minus) == (w_plus, w_minus) == (default.w_plus, default.w_minus)
    assert exact.p_value == pytest.approx(p)
    assert exact.z == default.z and exact.effect_r == default.effect_r


def test_markdown_table_escapes_pipes_and_newlines():
    assert markdown_table(["a", "b|c"], [[1, "x\ny"], ["", 2.5]]) == [
        "| a | b\\|c |",
        "|---|---|",
        "| 1 | x y |",
        "|  | 2.5 |",
    ]


def test_wilcoxon_without_any_difference_gives_p_one():
    result = wilcoxon_signed_rank([1.0, 2.0, 3.0], [1.0, 2.0, 3.0])
    assert (result.p_value, result.method, result.n_nonzero) == (1.0, "no differences", 0)


def test_wilcoxon_rejects_unpaired_or_missing_values():
    with pytest.raises(AnalysisError, match="equal length, got 2 and 3"):
        wilcoxon_signed_rank([1.0, 2.0], [1.0, 2.0, 3.0])
    with pytest.raises(AnalysisError, match="no NaN"):
        wilcoxon_signed_rank([1.0, float("nan")], [1.0, 2.0])


def test_holm_by_hand():
    p = [0.01, 0.04, 0.03, 0.005]
    # sorted: 0.005*4 = 0.02, 0.01*3 = 0.03, 0.03*2 = 0.06, 0.04*1 = 0.04 -> running max 0.06
    assert holm(p) == pytest.approx((0.03, 0.06, 0.06, 0.02))
    assert holm([0.5, 0.6]) == pytest.approx((1.0, 1.0))
    adjusted = holm([0.02, float("nan"), 0.04])
    assert adjusted[0] == pytest.approx(0.04) and math.isnan(adjusted[1]) and adjusted[2] == pytest.approx(0.04)
    assert holm([]) == ()
    with pytest.raises(AnalysisError, match="between 0 and 1, got 1.5"):
        holm([1.5])


def test_pairwise_wilcoxon_covers_every_pair_and_adjusts_within_the_family(textbook):
    rng = np.random.default_rng(7)
    matrix = rng.normal(size=(9, 4)) + np.array([0.0, 0.5, 1.0, 2.0])
    pairs = pairwise_wilcoxon(matrix, ["A", "B", "C", "D"])
    assert [(p.first, p.second) for p in pairs] == [
        ("A", "B"),
        ("A", "C"),
        ("A", "D"),
        ("B", "C"),
        ("B", "D"),
        ("C", "D"),
    ]
    raw = [textbook.wilcoxon(matrix[:, i], matrix[:, j])[0] for i, j in itertools.combinations(range(4), 2)]
    assert [p.result.p_value for p in pairs] == pytest.approx(raw)
    order = sorted(range(6), key=lambda n: raw[n])
    expected, running = [0.0] * 6, 0.0
    for rank, index in enumerate(order):
        running = max(running, min(1.0, (6 - rank) * raw[index]))
        expected[index] = running
    assert [p.p_holm for p in pairs] == pytest.approx(expected)
    with pytest.raises(AnalysisError, match="expected 4 condition names"):
        pairwise_wilcoxon(matrix, ["A", "B"])
