"""Are two reproductions of a table the same within seed noise? Row by row, from their CSV files.

For each row: both means and standard deviations over seeds, the difference, and
Welch's t-test of the difference (two-sided p). A row differs when p < 0.05 after
Holm's correction over the rows (``data.analysis.stats.holm``); rows whose runs all
reached the same value in both (std 0 and equal means) are equal. Used to check that a
change meant to make the learner faster (not different) left the results of
``icreate reproduce table1`` as they were.

Run: ``python bench/table_equivalence.py docs/results/table1.csv runs/reproduce/table1.csv``
"""

from __future__ import annotations

import argparse
import math

import pandas as pd
from scipy import stats

from data.analysis.stats import holm


def welch_p(mean_a: float, std_a: float, n_a: int, mean_b: float, std_b: float, n_b: int) -> float:
    """Two-sided p of Welch's t-test from summary statistics (1.0 when both samples are constant and equal)."""
    se2 = std_a**2 / n_a + std_b**2 / n_b
    if se2 == 0:
        return 1.0 if mean_a == mean_b else 0.0
    t = (mean_a - mean_b) / math.sqrt(se2)
    dof = se2**2 / ((std_a**2 / n_a) ** 2 / max(n_a - 1, 1) + (std_b**2 / n_b) ** 2 / max(n_b - 1, 1))
    return float(2 * stats.t.sf(abs(t), dof))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("before", help="CSV of the first reproduction (icreate reproduce writes one per table)")
    parser.add_argument("after", help="CSV of the second reproduction")
    args = parser.parse_args()
    before, after = pd.read_csv(args.before), pd.read_csv(args.after)
    rows = before.merge(after, on=["number", "method", "feedback", "no_mistakes_in_aq"], suffixes=("_a", "_b"))
    p = [
        welch_p(r.return_mean_a, r.return_std_a, r.seeds_a, r.return_mean_b, r.return_std_b, r.seeds_b)
        for r in rows.itertuples()
    ]
    adjusted = holm(p)
    print(f"{'#':>3} {'method':14} {'fb':4} {'before':>16} {'after':>16} {'diff':>7} {'p':>6} {'p Holm':>6}")
    for r, p_row, p_holm in zip(rows.itertuples(), p, adjusted, strict=True):
        flag = "  differs" if p_holm < 0.05 else ""
        print(
            f"{r.number:>3} {r.method:14} {r.feedback:4} {r.return_mean_a:7.1f} ± {r.return_std_a:6.1f} "
            f"{r.return_mean_b:7.1f} ± {r.return_std_b:6.1f} {r.return_mean_b - r.return_mean_a:7.1f} "
            f"{p_row:6.3f} {p_holm:6.3f}{flag}"
        )
    differing = sum(q < 0.05 for q in adjusted)
    raw = sum(q < 0.05 for q in p)
    print(f"{len(rows)} rows: {differing} differ after Holm's correction ({raw} at p < 0.05 uncorrected)")


if __name__ == "__main__":
    main()
