"""The paper's claims about its simulated-teacher tables, as paired tests over seeds.

Each claim is a set of row comparisons "row A returns more than row B" (Sect. 4.2; the rows as in
``experiments.tables``), fixed in ``docs/results/protocol.md`` before any run:

* (a) passive learners fail: the learners without active queries stay below full ICREATe with the
  same feedback and mistakes;
* (b) ICREATe >= ICREATe V.1 >= ICREATe V.2 (passive rewarding helps; per-step updates do not);
* (c) ICREATe beats HG-DAgger and the Deep TAMER variants with queries;
* (d) "no mistakes in AQ" helps: each method with it beats its twin without it.

Two rows are compared on the Returns of runs with the same seed (the same environment, agent and
teacher seeds), by the Wilcoxon signed-rank test, two-sided, with its exact null distribution (every
sign assignment of the non-zero differences, ties by mid-ranks; zero differences dropped;
``data.analysis.stats.wilcoxon_signed_rank`` with ``exact=True``). The effect size is the matched-pairs
rank-biserial correlation r = (W+ - W-) / (W+ + W-), in [-1, 1], positive when A is better. p-values
are Holm-adjusted over every comparison of one table file (``data.analysis.stats.holm``).
A comparison "holds" when A is better with adjusted p < 0.05, is "reversed" when B is better with
adjusted p < 0.05, and shows "no difference" otherwise. A claim is "reproduced" when all its
comparisons hold, "not reproduced" when none does, "partly" otherwise.

Beside the verdicts, and without changing them, the claims files say how many comparisons point the
paper's way (A's mean ahead; descriptive, no test) and the smallest Holm-adjusted p the table's seeds
allow (``smallest_holm_p``): where it is 0.05 or more no comparison can hold, and "not reproduced"
means that the test could not decide at that number of seeds.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from data.analysis.stats import holm, wilcoxon_signed_rank

ALPHA = 0.05

CLAIM_TEXTS = {
    "a": "passive learners fail",
    "b": "ICREATe >= ICREATe V.1 >= ICREATe V.2",
    "c": "ICREATe beats HG-DAgger and D-TAMER",
    "d": "no mistakes in AQ helps",
}

TABLE1_CLAIMS: tuple[tuple[str, int, int], ...] = (
    ("a", 16, 1),
    ("a", 16, 2),
    ("a", 16, 19),
    ("a", 16, 20),
    ("b", 15, 9),
    ("b", 16, 10),
    ("b", 17, 11),
    ("b", 18, 12),
    ("b", 9, 13),
    ("b", 10, 14),
    ("c", 18, 7),
    ("c", 18, 8),
    ("c", 16, 3),
    ("c", 15, 4),
    ("c", 16, 5),
    ("c", 15, 6),
    ("d", 4, 5),
    ("d", 9, 10),
    ("d", 11, 12),
    ("d", 13, 14),
    ("d", 15, 16),
    ("d", 17, 18),
)
"""(claim, better row, worse row) of Table 1 (CartPole)."""

ATARI_CLAIMS: tuple[tuple[str, int, int], ...] = (
    ("a", 8, 1),
    ("a", 8, 11),
    ("a", 8, 12),
    ("b", 7, 3),
    ("b", 8, 4),
    ("b", 9, 5),
    ("b", 10, 6),
    ("c", 10, 2),
    ("c", 8, 1),
    ("d", 3, 4),
    ("d", 5, 6),
    ("d", 7, 8),
    ("d", 9, 10),
)
"""(claim, better row, worse row) of Tables 2-4 (their rows: 1 D-TAMER, 2 HG-DAgger, 3-6 ICREATe V.1,
7-10 ICREATe, 11-12 CEILing; the ICREATe rows C+E with and without "no mistakes in AQ", then C)."""

CLAIMS: Mapping[str, tuple[tuple[str, int, int], ...]] = {
    "table1": TABLE1_CLAIMS,
    "table2": ATARI_CLAIMS,
    "table3": ATARI_CLAIMS,
    "table4": ATARI_CLAIMS,
}


@dataclass(frozen=True)
class PairedTest:
    """Row A against row B on the same seeds: the two-sided exact Wilcoxon signed-rank test of A - B."""

    pairs: int
    nonzero: int
    """Pairs with A != B (zero differences are dropped)."""
    mean_difference: float
    w_plus: float
    """Sum of the ranks of |A - B| where A is better."""
    w_minus: float
    p_value: float
    rank_biserial: float
    """(W+ - W-) / (W+ + W-); 0 without differences."""


def paired_test(a: Sequence[float], b: Sequence[float]) -> PairedTest:
    """The exact two-sided test of A - B (module docstring); all-zero differences give p = 1."""
    a_values, b_values = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if a_values.shape != b_values.shape or a_values.ndim != 1 or not len(a_values):
        raise ValueError(f"paired samples need the same non-zero length, got {len(a_values)} and {len(b_values)}")
    test = wilcoxon_signed_rank(b_values, a_values, exact=True)
    mean_difference = float((a_values - b_values).mean())
    return PairedTest(
        test.n, test.n_nonzero, mean_difference, test.w_plus, test.w_minus, test.p_value, test.rank_biserial
    )


def smallest_p(pairs: int) -> float:
    """The smallest two-sided exact p of ``pairs`` non-zero paired differences: all of one sign, 2 / 2^n.

    With 5 pairs it is 0.0625: no comparison of 5 seeds can reach p < 0.05, whatever the Returns.
    """
    if pairs < 1:
        raise ValueError(f"a test needs at least one non-zero difference, got {pairs}")
    return min(1.0, 2.0 / 2.0**pairs)


def smallest_holm_p(pairs: int, comparisons: int) -> float:
    """The smallest Holm-adjusted p of a table of ``comparisons`` tests of ``pairs`` pairs each (its first
    step multiplies the smallest p by the number of comparisons)."""
    return min(1.0, comparisons * smallest_p(pairs))


def outcome(mean_difference: float, adjusted_p: float) -> str:
    """'holds', 'reversed' or 'no difference' (module docstring)."""
    if adjusted_p < ALPHA:
        return "holds" if mean_difference > 0 else "reversed"
    return "no difference"


def verdict(outcomes: Sequence[str]) -> str:
    """'reproduced', 'partly' or 'not reproduced' (module docstring)."""
    held = sum(o == "holds" for o in outcomes)
    if held == len(outcomes):
        return "reproduced"
    return "partly" if held else "not reproduced"


def evaluate_claims(
    comparisons: Sequence[tuple[str, int, int]], returns: Mapping[int, Sequence[float]]
) -> tuple[list[dict], list[dict]]:
    """Every comparison whose two rows were run (rows -> Returns by seed), and each claim's verdict.

    Returns (comparison rows, claim rows) for the claims CSV and its Markdown.
    """
    chosen = [(c, a, b) for c, a, b in comparisons if a in returns and b in returns]
    tests = []
    for _, a, b in chosen:
        n = min(len(returns[a]), len(returns[b]))
        tests.append(paired_test(returns[a][:n], returns[b][:n]))
    adjusted = holm([t.p_value for t in tests])
    rows = []
    for (claim, a, b), t, p_holm in zip(chosen, tests, adjusted, strict=True):
        rows.append(
            {
                "claim": claim,
                "better_row": a,
                "worse_row": b,
                "pairs": t.pairs,
                "mean_better": float(np.mean(returns[a][: t.pairs])),
                "mean_worse": float(np.mean(returns[b][: t.pairs])),
                "mean_difference": t.mean_difference,
                "rank_biserial": t.rank_biserial,
                "p_value": t.p_value,
                "p_holm": p_holm,
                "outcome": outcome(t.mean_difference, p_holm),
            }
        )
    verdicts = []
    for claim, text in CLAIM_TEXTS.items():
        outcomes = [r["outcome"] for r in rows if r["claim"] == claim]
        if outcomes:
            verdicts.append(
                {
                    "claim": claim,
                    "text": text,
                    "comparisons": len(outcomes),
                    "hold": sum(o == "holds" for o in outcomes),
                    "reversed": sum(o == "reversed" for o in outcomes),
                    "ahead": sum(r["mean_difference"] > 0 for r in rows if r["claim"] == claim),
                    "verdict": verdict(outcomes),
                }
            )
    return rows, verdicts


def mixed_episode_share(ratios: np.ndarray) -> float:
    """Share of episodes whose uncertain-state ratio is strictly between 0 and 1.

    ``ratios`` holds one uncertain-state ratio per (run, teaching episode). A ratio of exactly 0 or 1
    means the uncertainty was above its threshold on none or on all of the episode's states: it did
    not tell that episode's states apart. Sect. 3.2 asks A(s) to be high where the feedback contradicts
    itself and low elsewhere, i.e. mixed episodes.
    """
    ratios = np.asarray(ratios, dtype=float).ravel()
    if ratios.size == 0:
        raise ValueError("mixed_episode_share needs at least one episode's ratio, got none")
    if np.any((ratios < 0) | (ratios > 1)) or np.any(np.isnan(ratios)):
        raise ValueError(f"uncertain-state ratios lie in [0, 1], got values from {np.nanmin(ratios)} to {np.nanmax(ratios)}")
    return float(np.mean((ratios > 0) & (ratios < 1)))


def fig6_shape(epistemic: np.ndarray, aleatoric: np.ndarray) -> dict[str, object]:
    """Fig. 6's shape (claim e) from the mean uncertain-state ratios per teaching episode.

    The epistemic ratio *falls* when the mean of its last 10 episodes is at most half the mean of its
    first 5. The aleatoric ratio *rises and then falls* when its 5-episode trailing mean peaks
    before the last fifth of the episodes, at least 0.1 above its first episode, and the mean of
    the last 10 episodes is at most 0.8 times that peak; it *saturates* when it rises but does not
    fall so.
    """
    epistemic, aleatoric = np.asarray(epistemic, dtype=float), np.asarray(aleatoric, dtype=float)
    n = len(aleatoric)
    if n < 15 or len(epistemic) != n:
        raise ValueError(f"Fig. 6's shape needs at least 15 episodes of both ratios, got {len(epistemic)} and {n}")
    smooth = np.convolve(aleatoric, np.ones(5) / 5.0, mode="valid")
    peak_at = int(np.argmax(smooth)) + 4
    peak = float(smooth.max())
    rises = peak >= aleatoric[0] + 0.1
    falls = peak_at < 0.8 * n and float(aleatoric[-10:].mean()) <= 0.8 * peak
    if rises and falls:
        aleatoric_shape = "rises then falls"
    elif rises:
        aleatoric_shape = "rises and saturates"
    else:
        aleatoric_shape = "does not rise"
    return {
        "epistemic_first5": float(epistemic[:5].mean()),
        "epistemic_last10": float(epistemic[-10:].mean()),
        "epistemic_falls": bool(epistemic[-10:].mean() <= 0.5 * epistemic[:5].mean()),
        "aleatoric_first": float(aleatoric[0]),
        "aleatoric_peak": peak,
        "aleatoric_peak_episode": peak_at + 1,
        "aleatoric_last10": float(aleatoric[-10:].mean()),
        "aleatoric_shape": aleatoric_shape,
    }
