"""Within-subject tests of every measure: Friedman with Kendall's W, pairwise Wilcoxon with Holm; order effects.

docs/instruments.md, "Analysis conventions": the Friedman test across the conditions
over complete blocks, then Wilcoxon signed-rank tests of every pair with Holm's
correction (the family is the k (k - 1) / 2 pairs of one measure, on the same
complete participants). Participants missing a value drop out of that measure's
tests and are listed (``dropouts_frame``); a measure with fewer than
``MIN_COMPLETE`` complete participants gets no test and says why.

Order effects: the same Friedman test with the positions 1..k of each
participant's order in place of the conditions (a learning or fatigue effect
shows as a difference between positions), and the means by position.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import pandas as pd

from data.analysis.measures import Blocks, Measure, complete_blocks
from data.analysis.stats import FriedmanResult, PairwiseComparison, describe, friedman, pairwise_wilcoxon

MIN_COMPLETE = 2
"""Complete participants a test needs."""


@dataclass(frozen=True)
class MeasureTests:
    """The tests of one measure across conditions (or positions)."""

    measure: Measure
    blocks: Blocks
    friedman: FriedmanResult | None
    pairwise: tuple[PairwiseComparison, ...]
    note: str
    """Why a test is missing or undefined; empty when both ran."""


def _note_for(blocks: Blocks) -> str | None:
    if blocks.n < MIN_COMPLETE:
        return f"needs at least {MIN_COMPLETE} complete participants, got {blocks.n}"
    if len(blocks.levels) < 2:
        return f"needs at least 2 levels to compare, got {len(blocks.levels)}"
    return None


def measure_tests(blocks: Blocks, measure: Measure, *, pairwise: bool = True) -> MeasureTests:
    """Friedman (k >= 3) and, if ``pairwise``, every pairwise Wilcoxon test of one measure's complete blocks."""
    note = _note_for(blocks)
    if note is not None:
        return MeasureTests(measure, blocks, None, (), note)
    result = friedman(blocks.values) if len(blocks.levels) >= 3 else None
    notes = []
    if result is None:
        notes.append("the Friedman test needs at least 3 levels; pairwise tests only")
    elif result.chi2 != result.chi2:  # NaN
        notes.append("no variation within any participant: the Friedman statistic is undefined")
    pairs = pairwise_wilcoxon(blocks.values, blocks.levels) if pairwise else ()
    return MeasureTests(measure, blocks, result, pairs, "; ".join(notes))


def condition_tests(
    measures: pd.DataFrame, conditions: Sequence[str], rows: Sequence[Measure], participants: Sequence[str]
) -> tuple[MeasureTests, ...]:
    """Friedman and pairwise Wilcoxon tests across ``conditions`` for every measure of ``rows``."""
    return tuple(
        measure_tests(complete_blocks(measures, m.column, conditions, participants=participants), m) for m in rows
    )


def position_tests(
    measures: pd.DataFrame, n_positions: int, rows: Sequence[Measure], participants: Sequence[str]
) -> tuple[MeasureTests, ...]:
    """The Friedman test across positions 1..n_positions for every measure (order effects; no pairwise tests)."""
    table = measures.dropna(subset=["position"]).copy()
    table["position"] = table["position"].astype(int)
    levels = list(range(1, n_positions + 1))
    return tuple(
        measure_tests(
            complete_blocks(table, m.column, levels, by="position", participants=participants), m, pairwise=False
        )
        for m in rows
    )


def friedman_frame(tests: Sequence[MeasureTests]) -> pd.DataFrame:
    """One row per measure: n, k, chi2, df, p_value, kendalls_w, mean_rank_<level>..., dropped, note."""
    records = []
    for t in tests:
        record = {"measure": t.measure.column, "label": t.measure.label, "n": t.blocks.n, "k": len(t.blocks.levels)}
        f = t.friedman
        record.update(
            chi2=f.chi2 if f else float("nan"),
            df=f.df if f else pd.NA,
            p_value=f.p_value if f else float("nan"),
            kendalls_w=f.kendalls_w if f else float("nan"),
        )
        for level, rank in zip(
            t.blocks.levels, f.mean_ranks if f else [float("nan")] * len(t.blocks.levels), strict=True
        ):
            record[f"mean_rank_{level}"] = rank
        record["dropped"] = len(t.blocks.dropouts)
        record["note"] = t.note
        records.append(record)
    frame = pd.DataFrame(records)
    if "df" in frame:
        frame["df"] = frame["df"].astype("Int64")
    return frame


def wilcoxon_frame(tests: Sequence[MeasureTests]) -> pd.DataFrame:
    """One row per measure x pair: n, n_nonzero, w_plus, w_minus, statistic, p_value, p_holm, method, z, effect_r
    (r = Z / sqrt(N)), rank_biserial, median_difference."""
    columns = [
        "measure",
        "label",
        "first",
        "second",
        "n",
        "n_nonzero",
        "w_plus",
        "w_minus",
        "statistic",
        "p_value",
        "p_holm",
        "method",
        "z",
        "effect_r",
        "rank_biserial",
        "median_difference",
    ]
    records = [
        {
            "measure": t.measure.column,
            "label": t.measure.label,
            "first": pair.first,
            "second": pair.second,
            "n": pair.result.n,
            "n_nonzero": pair.result.n_nonzero,
            "w_plus": pair.result.w_plus,
            "w_minus": pair.result.w_minus,
            "statistic": pair.result.statistic,
            "p_value": pair.result.p_value,
            "p_holm": pair.p_holm,
            "method": pair.result.method,
            "z": pair.result.z,
            "effect_r": pair.result.effect_r,
            "rank_biserial": pair.result.rank_biserial,
            "median_difference": pair.result.median_difference,
        }
        for t in tests
        for pair in t.pairwise
    ]
    return pd.DataFrame(records, columns=columns)


def dropouts_frame(tests: Sequence[MeasureTests]) -> pd.DataFrame:
    """Every participant left out of a measure's tests: measure, label, participant_id, missing (", "-joined)."""
    records = [
        {
            "measure": t.measure.column,
            "label": t.measure.label,
            "participant_id": d.participant_id,
            "missing": ", ".join(d.missing),
        }
        for t in tests
        for d in t.blocks.dropouts
    ]
    return pd.DataFrame(records, columns=["measure", "label", "participant_id", "missing"])


def position_means(measures: pd.DataFrame, n_positions: int, rows: Sequence[Measure]) -> pd.DataFrame:
    """Mean and SD of every measure by position in the order (values present): measure, label, position, n, mean, sd."""
    records = []
    for m in rows:
        for position in range(1, n_positions + 1):
            cell = describe(pd.to_numeric(measures.loc[measures["position"] == position, m.column], errors="coerce"))
            records.append(
                {
                    "measure": m.column,
                    "label": m.label,
                    "position": position,
                    "n": cell.n,
                    "mean": cell.mean,
                    "sd": cell.sd,
                }
            )
    return pd.DataFrame(records, columns=["measure", "label", "position", "n", "mean", "sd"])
