"""Within-subject statistics of the user study and of the paper's claims over seeds, through scipy.stats.

- ``describe``: n, mean and sample standard deviation (ddof 1) of the values present, and
  their median and quartiles (linear interpolation between order statistics, Hyndman & Fan
  type 7, numpy's default), for the ordinal questionnaire scales.
- ``friedman``: the Friedman test over complete blocks (participants x conditions,
  ``scipy.stats.friedmanchisquare``, tie-corrected) with Kendall's W = chi2 / (N (k - 1)).
- ``wilcoxon_signed_rank``: the two-sided Wilcoxon signed-rank test of paired values
  (zeros dropped, Wilcoxon's rule); the method is chosen explicitly and recorded:
  the exact null distribution without ties or zeros (n <= 50), an exhaustive
  permutation test with ties or zeros (n <= 13), else the tie-corrected normal
  approximation without continuity correction; with ``exact=True`` (the paper's claims
  over seeds) never the approximation. Its effect size r = Z / sqrt(N) (Rosenthal
  1991) takes Z from the tie-corrected normal approximation of W+ over the non-zero
  differences, whatever method gave p, and N = the number of pairs.
- ``exact_signed_rank_p``: the exact and the permutation p: every one of the 2^m equally likely
  sign assignments of the m non-zero differences' ranks (ties by mid-ranks), counted exactly.
- ``holm``: Holm's step-down adjustment of a family of p-values.
- ``pairwise_wilcoxon``: every pair of conditions, Holm-adjusted within the family.

All functions are pure; they take numbers and return frozen dataclasses.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy import stats

from data.analysis.errors import AnalysisError

EXACT_LIMIT = 50
"""Largest sample for the exact null distribution of W (no ties, no zeros)."""
PERMUTATION_LIMIT = 13
"""Largest sample for an exhaustive permutation test (2**13 sign patterns) when there are ties or zeros."""


@dataclass(frozen=True)
class Descriptive:
    """The values present of one measure in one condition."""

    n: int
    mean: float
    """NaN without values."""
    sd: float
    """Sample standard deviation (ddof 1); NaN with fewer than two values."""
    median: float = math.nan
    """NaN without values."""
    q1: float = math.nan
    """First quartile (type 7); NaN without values."""
    q3: float = math.nan
    """Third quartile (type 7); NaN without values."""

    @property
    def iqr(self) -> float:
        """Interquartile range Q3 - Q1."""
        return self.q3 - self.q1


def describe(values: Sequence[float] | np.ndarray) -> Descriptive:
    """n, mean, sample SD, median and quartiles of the finite values (NaN marks a missing value and is left out)."""
    array = np.asarray(values, dtype=float).ravel()
    present = array[np.isfinite(array)]
    n = int(present.size)
    if n == 0:
        return Descriptive(0, math.nan, math.nan)
    sd = float(present.std(ddof=1)) if n >= 2 else math.nan
    q1, median, q3 = (float(q) for q in np.percentile(present, [25.0, 50.0, 75.0]))
    return Descriptive(n, float(present.mean()), sd, median, q1, q3)


def _blocks(matrix: np.ndarray | Sequence[Sequence[float]], what: str, min_columns: int) -> np.ndarray:
    array = np.asarray(matrix, dtype=float)
    if array.ndim != 2:
        raise AnalysisError(f"{what}: expected a 2-d array (participants x conditions), got shape {array.shape}")
    n, k = array.shape
    if k < min_columns:
        raise AnalysisError(f"{what}: expected at least {min_columns} conditions (columns), got {k}")
    if n < 2:
        raise AnalysisError(f"{what}: expected at least 2 complete participants (rows), got {n}")
    if not np.isfinite(array).all():
        raise AnalysisError(f"{what}: expected complete blocks (no NaN); drop incomplete participants first")
    return array


@dataclass(frozen=True)
class FriedmanResult:
    """The Friedman test of one measure over N complete participants and k conditions."""

    n: int
    k: int
    chi2: float
    """Tie-corrected statistic; NaN when every participant gave all conditions the same value."""
    df: int
    p_value: float
    kendalls_w: float
    """Effect size W = chi2 / (N (k - 1)), 0 (no agreement) .. 1 (all rank the conditions alike)."""
    mean_ranks: tuple[float, ...]
    """Mean within-participant rank of each condition (1 = lowest value)."""


def kendalls_w(chi2: float, n: int, k: int) -> float:
    """Kendall's coefficient of concordance from the Friedman statistic: chi2 / (N (k - 1))."""
    if n < 1 or k < 2:
        raise AnalysisError(f"Kendall's W: expected N >= 1 and k >= 2, got N={n}, k={k}")
    return float(chi2) / (n * (k - 1))


def friedman(matrix: np.ndarray | Sequence[Sequence[float]]) -> FriedmanResult:
    """The Friedman test of complete blocks: rows are participants, columns conditions (k >= 3, N >= 2)."""
    array = _blocks(matrix, "Friedman test", 3)
    n, k = array.shape
    ranks = stats.rankdata(array, axis=1)
    mean_ranks = tuple(float(r) for r in ranks.mean(axis=0))
    if all(np.ptp(row) == 0 for row in array):  # no variation within any participant: the statistic is 0/0
        return FriedmanResult(n, k, math.nan, k - 1, math.nan, math.nan, mean_ranks)
    result = stats.friedmanchisquare(*array.T)
    chi2 = float(result.statistic)
    return FriedmanResult(n, k, chi2, k - 1, float(result.pvalue), kendalls_w(chi2, n, k), mean_ranks)


@dataclass(frozen=True)
class WilcoxonResult:
    """The two-sided Wilcoxon signed-rank test of paired values x, y (differences d = y - x)."""

    n: int
    """Pairs."""
    n_nonzero: int
    """Pairs with d != 0 (zeros are dropped, Wilcoxon's rule)."""
    w_plus: float
    """Sum of the ranks of |d| where y > x."""
    w_minus: float
    """Sum of the ranks of |d| where y < x."""
    p_value: float
    method: str
    """'exact', 'permutation' (exhaustive), 'normal' (tie-corrected approximation) or 'no differences'."""
    rank_biserial: float
    """Matched-pairs rank-biserial correlation (W+ - W-) / (W+ + W-); positive when y tends to be larger."""
    median_difference: float
    z: float = 0.0
    """Z of W+ under the tie-corrected normal approximation (no continuity correction); positive when y tends
    to be larger; 0 without differences."""

    @property
    def statistic(self) -> float:
        """W = min(W+, W-), the statistic scipy reports for the two-sided test."""
        return min(self.w_plus, self.w_minus)

    @property
    def effect_r(self) -> float:
        """Effect size r = Z / sqrt(N), N the number of pairs (Rosenthal 1991); signed as ``z``."""
        return self.z / math.sqrt(self.n)


def wilcoxon_z(nonzero_differences: Sequence[float] | np.ndarray) -> float:
    """Z of W+ for non-zero differences d: (W+ - m (m + 1) / 4) / sqrt(m (m + 1) (2m + 1) / 24 - sum(t^3 - t) / 48).

    t runs over the sizes of the groups of tied |d|; m is the number of differences.
    Without any difference, or when every |d| is tied and the variance vanishes, Z = 0.
    """
    d = np.asarray(nonzero_differences, dtype=float).ravel()
    if (d == 0).any() or not np.isfinite(d).all():
        raise AnalysisError("Wilcoxon Z: expected finite non-zero differences (zeros are dropped first)")
    m = d.size
    if m == 0:
        return 0.0
    ranks = stats.rankdata(np.abs(d))
    w_plus = float(ranks[d > 0].sum())
    _, ties = np.unique(np.abs(d), return_counts=True)
    variance = m * (m + 1) * (2 * m + 1) / 24 - float(((ties**3) - ties).sum()) / 48
    return (w_plus - m * (m + 1) / 4) / math.sqrt(variance) if variance > 0 else 0.0


def _paired(x: Sequence[float] | np.ndarray, y: Sequence[float] | np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    a, b = np.asarray(x, dtype=float).ravel(), np.asarray(y, dtype=float).ravel()
    if a.shape != b.shape:
        raise AnalysisError(f"Wilcoxon test: expected paired values of equal length, got {a.size} and {b.size}")
    if a.size < 1:
        raise AnalysisError("Wilcoxon test: expected at least one pair, got none")
    if not (np.isfinite(a).all() and np.isfinite(b).all()):
        raise AnalysisError("Wilcoxon test: expected complete pairs (no NaN)")
    return a, b


def exact_signed_rank_p(nonzero_differences: Sequence[float] | np.ndarray) -> float:
    """Two-sided p of W+ over every sign assignment of the ranks of the non-zero differences d.

    The ranks of |d| (ties by mid-ranks) are given signs in all 2^m equally likely ways; p is the share of
    assignments whose W+ lies at least as far from its centre sum(ranks) / 2 as the observed W+. The null
    distribution is counted exactly (doubled mid-ranks are integers), so p is a multiple of 1 / 2^m: the
    exact test without ties, the exhaustive permutation test with them.
    """
    d = np.asarray(nonzero_differences, dtype=float).ravel()
    if d.size == 0 or (d == 0).any() or not np.isfinite(d).all():
        raise AnalysisError(
            "exact Wilcoxon p: expected at least one finite non-zero difference (zeros are dropped first)"
        )
    doubled = [int(r) for r in np.rint(2 * stats.rankdata(np.abs(d)))]
    total = sum(doubled)
    counts = [1] + [0] * total  # counts[w]: sign assignments whose doubled W+ is w
    for rank in doubled:
        counts = [c + (counts[w - rank] if w >= rank else 0) for w, c in enumerate(counts)]
    observed = abs(2 * sum(r for r, v in zip(doubled, d, strict=True) if v > 0) - total)
    return sum(c for w, c in enumerate(counts) if abs(2 * w - total) >= observed) / 2**d.size


def wilcoxon_signed_rank(
    x: Sequence[float] | np.ndarray, y: Sequence[float] | np.ndarray, *, exact: bool = False
) -> WilcoxonResult:
    """Two-sided Wilcoxon signed-rank test of y against x (see the module docstring for the method).

    ``exact``: the exact (or with ties or zeros the exhaustive permutation) p at any number of pairs, never
    the normal approximation.
    """
    a, b = _paired(x, y)
    d = b - a
    nonzero = d[d != 0]
    m = int(nonzero.size)
    median = float(np.median(d))
    if m == 0:
        return WilcoxonResult(int(d.size), 0, 0.0, 0.0, 1.0, "no differences", 0.0, median)
    ranks = stats.rankdata(np.abs(nonzero))
    w_plus, w_minus = float(ranks[nonzero > 0].sum()), float(ranks[nonzero < 0].sum())
    ties = len(np.unique(np.abs(nonzero))) < m
    zeros = m < d.size
    if not ties and not zeros and (exact or d.size <= EXACT_LIMIT):
        method, p = "exact", exact_signed_rank_p(nonzero)
    elif exact or d.size <= PERMUTATION_LIMIT:
        method, p = "permutation", exact_signed_rank_p(nonzero)
    else:
        result = stats.wilcoxon(
            b, a, zero_method="wilcox", correction=False, alternative="two-sided", method="asymptotic"
        )
        method, p = "normal", min(1.0, float(result.pvalue))
    effect = (w_plus - w_minus) / (w_plus + w_minus)
    return WilcoxonResult(int(d.size), m, w_plus, w_minus, p, method, effect, median, wilcoxon_z(nonzero))


def holm(p_values: Sequence[float]) -> tuple[float, ...]:
    """Holm's step-down adjusted p-values, in the input order.

    Sorted ascending, p_(i) becomes max over j <= i of min(1, (m - j + 1) p_(j));
    m counts the finite p-values (a NaN stays NaN and is not part of the family).
    """
    values = [float(p) for p in p_values]
    for p in values:
        if not math.isnan(p) and not 0.0 <= p <= 1.0:
            raise AnalysisError(f"Holm correction: expected p-values between 0 and 1, got {p}")
    finite = sorted((p, i) for i, p in enumerate(values) if not math.isnan(p))
    m = len(finite)
    adjusted = [math.nan] * len(values)
    running = 0.0
    for rank, (p, index) in enumerate(finite):
        running = max(running, min(1.0, (m - rank) * p))
        adjusted[index] = running
    return tuple(adjusted)


@dataclass(frozen=True)
class PairwiseComparison:
    """One pair of conditions: the Wilcoxon test of ``second`` against ``first`` and its Holm-adjusted p."""

    first: str
    second: str
    result: WilcoxonResult
    p_holm: float


def pairwise_wilcoxon(
    matrix: np.ndarray | Sequence[Sequence[float]], conditions: Sequence[str]
) -> tuple[PairwiseComparison, ...]:
    """Every pair of columns of complete blocks (in column order), Holm-adjusted over the k (k - 1) / 2 pairs."""
    array = _blocks(matrix, "pairwise Wilcoxon tests", 2)
    if len(conditions) != array.shape[1]:
        raise AnalysisError(
            f"pairwise Wilcoxon tests: expected {array.shape[1]} condition names (one per column), got {len(conditions)}"
        )
    pairs = list(itertools.combinations(range(array.shape[1]), 2))
    results = [wilcoxon_signed_rank(array[:, i], array[:, j]) for i, j in pairs]
    adjusted = holm([r.p_value for r in results])
    return tuple(
        PairwiseComparison(conditions[i], conditions[j], r, p)
        for (i, j), r, p in zip(pairs, results, adjusted, strict=True)
    )
