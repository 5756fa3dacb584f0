"""The measures of the paper's Table 5 and the complete blocks that the within-subject tests use.

Sect. 4.1.2 / 4.2.2: SUS, the acceptance scale's Usefulness and Satisfying, the six
raw TLX scales (and their mean), the final performance of the learned policy and the
feedback the teacher gave (corrections, rewards, punishments; their total is the
paper's "feedback instances"), plus passive rewards and the agent's queries.
Higher is better for SUS, acceptance and performance; lower for the TLX scales and
the teacher's feedback; passive rewards and queries have no better direction.

Columns are those of ``data.exports.scores_table``. A block is one participant's
values in every condition (or position); a participant missing any of them drops
out of that measure's tests and is reported as a ``Dropout``.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from enum import StrEnum

import numpy as np
import pandas as pd

from data.analysis.errors import AnalysisError


class Direction(StrEnum):
    """Which values are better for a measure (how Table 5 marks the best condition)."""

    HIGHER = "higher"
    LOWER = "lower"
    NONE = "none"


@dataclass(frozen=True)
class Measure:
    """One row of Table 5."""

    column: str
    """Column of the scores table."""
    label: str
    group: str
    """'subjective' (questionnaires) or 'objective' (the learning process)."""
    direction: Direction


MEASURES: tuple[Measure, ...] = (
    Measure("sus_score", "SUS", "subjective", Direction.HIGHER),
    Measure("acceptance_usefulness", "Usefulness", "subjective", Direction.HIGHER),
    Measure("acceptance_satisfying", "Satisfying", "subjective", Direction.HIGHER),
    Measure("tlx_mental_demand", "TLX Mental demand", "subjective", Direction.LOWER),
    Measure("tlx_physical_demand", "TLX Physical demand", "subjective", Direction.LOWER),
    Measure("tlx_temporal_demand", "TLX Temporal demand", "subjective", Direction.LOWER),
    Measure("tlx_performance", "TLX Performance", "subjective", Direction.LOWER),
    Measure("tlx_effort", "TLX Effort", "subjective", Direction.LOWER),
    Measure("tlx_frustration", "TLX Frustration", "subjective", Direction.LOWER),
    Measure("tlx_mean", "Raw TLX (mean)", "subjective", Direction.LOWER),
    Measure("performance", "Performance", "objective", Direction.HIGHER),
    Measure("feedback_instances", "Feedback instances", "objective", Direction.LOWER),
    Measure("corrections", "Corrections", "objective", Direction.LOWER),
    Measure("rewards", "Rewards", "objective", Direction.LOWER),
    Measure("punishments", "Punishments", "objective", Direction.LOWER),
    Measure("passive_rewards", "Passive rewards", "objective", Direction.NONE),
    Measure("queries", "Queries", "objective", Direction.NONE),
)
"""Table 5's rows in the paper's order, then the feedback by kind, passive rewards and queries."""

QUESTIONNAIRE_COLUMNS = tuple(m.column for m in MEASURES if m.group == "subjective")
OBJECTIVE_COLUMNS = tuple(m.column for m in MEASURES if m.group == "objective")


def available_measures(columns: Iterable[str]) -> tuple[Measure, ...]:
    """The measures whose column the table has (a study without an instrument has no rows for it)."""
    present = set(columns)
    return tuple(m for m in MEASURES if m.column in present)


@dataclass(frozen=True)
class Dropout:
    """A participant left out of one measure's tests, and the conditions (or positions) they miss."""

    participant_id: str
    missing: tuple[str, ...]


@dataclass(frozen=True)
class Blocks:
    """Complete blocks of one measure: rows participants, columns the levels (conditions or positions)."""

    column: str
    levels: tuple[str, ...]
    participants: tuple[str, ...]
    values: np.ndarray
    """Shape (len(participants), len(levels)), no NaN."""
    dropouts: tuple[Dropout, ...]

    def __post_init__(self) -> None:
        expected = (len(self.participants), len(self.levels))
        if self.values.shape != expected:
            raise AnalysisError(f"Blocks: expected values of shape {expected}, got {self.values.shape}")

    @property
    def n(self) -> int:
        """Complete participants."""
        return len(self.participants)


def complete_blocks(
    table: pd.DataFrame,
    column: str,
    levels: Sequence[str | int],
    *,
    by: str = "condition",
    participants: Sequence[str] | None = None,
) -> Blocks:
    """The participants with a value of ``column`` at every level of ``by`` ('condition' or 'position').

    ``table`` is long (one row per participant x condition); ``participants``
    (default: every participant of the table) are the ones expected, so that a
    participant without any value is reported as a dropout too.
    """
    for needed in ("participant_id", by, column):
        if needed not in table.columns:
            raise AnalysisError(f"complete blocks: expected a column {needed!r}, got {list(table.columns)}")
    expected = list(dict.fromkeys(table["participant_id"])) if participants is None else list(participants)
    names = tuple(str(level) for level in levels)
    frame = table[["participant_id", by, column]].copy()
    frame[by] = frame[by].astype(str)
    frame[column] = pd.to_numeric(frame[column], errors="coerce").astype(float)
    wide = frame.pivot_table(index="participant_id", columns=by, values=column, aggfunc="first", dropna=False)
    wide = wide.reindex(index=expected, columns=list(names))
    complete = wide.notna().all(axis=1)
    dropouts = tuple(
        Dropout(str(pid), tuple(level for level in names if pd.isna(wide.loc[pid, level])))
        for pid in wide.index[~complete]
    )
    kept = wide[complete]
    return Blocks(column, names, tuple(str(p) for p in kept.index), kept.to_numpy(dtype=float), dropouts)
