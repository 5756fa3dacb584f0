"""The paper's Table 5 for a study: mean and standard deviation of every measure per condition, best marked.

Each cell uses the values present for that condition (n is shown; the
within-subject tests use complete blocks only, see ``data.analysis.within``).
The best condition of a row has the highest mean (SUS, acceptance, performance)
or the lowest (TLX scales, the teacher's feedback), as in the paper; ties are all
marked, and nothing is marked with fewer than two conditions holding data or for
the measures without a better direction (passive rewards, queries).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import pandas as pd

from data.analysis.measures import Direction, Measure, available_measures
from data.analysis.stats import Descriptive, describe


def best_conditions(means: Mapping[str, float], direction: Direction) -> tuple[str, ...]:
    """The conditions whose mean is best in ``direction`` (ties included), in the mapping's order."""
    finite = {c: m for c, m in means.items() if not math.isnan(m)}
    if direction is Direction.NONE or len(finite) < 2:
        return ()
    target = max(finite.values()) if direction is Direction.HIGHER else min(finite.values())
    return tuple(c for c, m in finite.items() if math.isclose(m, target, rel_tol=1e-9, abs_tol=1e-12))


@dataclass(frozen=True)
class Table5Row:
    """One measure: a ``Descriptive`` per condition and the best condition(s)."""

    measure: Measure
    cells: tuple[Descriptive, ...]
    best: tuple[str, ...]


@dataclass(frozen=True)
class Table5:
    """Table 5 of the study, rows in ``measures.MEASURES`` order, cells in condition order."""

    conditions: tuple[str, ...]
    rows: tuple[Table5Row, ...]

    def frame(self) -> pd.DataFrame:
        """Long form for the CSV: measure, label, group, direction, condition, n, mean, sd, median, q1, q3, best."""
        records = [
            {
                "measure": row.measure.column,
                "label": row.measure.label,
                "group": row.measure.group,
                "direction": str(row.measure.direction),
                "condition": condition,
                "n": cell.n,
                "mean": cell.mean,
                "sd": cell.sd,
                "median": cell.median,
                "q1": cell.q1,
                "q3": cell.q3,
                "best": condition in row.best,
            }
            for row in self.rows
            for condition, cell in zip(self.conditions, row.cells, strict=True)
        ]
        columns = ["measure", "label", "group", "direction", "condition", "n", "mean", "sd", "median", "q1", "q3", "best"]
        return pd.DataFrame(records, columns=columns)


def table5(measures: pd.DataFrame, conditions: Sequence[str], rows: Sequence[Measure] | None = None) -> Table5:
    """Table 5 of the long measures table (one row per participant x condition)."""
    chosen = available_measures(measures.columns) if rows is None else tuple(rows)
    built = []
    for measure in chosen:
        cells = tuple(
            describe(pd.to_numeric(measures.loc[measures["condition"] == c, measure.column], errors="coerce"))
            for c in conditions
        )
        means = {c: cell.mean for c, cell in zip(conditions, cells, strict=True)}
        built.append(Table5Row(measure, cells, best_conditions(means, measure.direction)))
    return Table5(tuple(conditions), tuple(built))
