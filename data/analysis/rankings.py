"""The final ranking of the conditions: mean rank per condition and the Friedman test on the ranks.

Each participant ranks every condition once (1 = liked best, ranks 1..k each used
once); the input is long, one row per participant x condition with its rank.
A participant whose ranking is incomplete or uses a rank twice is left out of
the test and named (``RankingResult.dropped``), as for the questionnaires' complete
blocks. The Friedman test of the rank matrix is ``stats.friedman`` (Kendall's W
included): with ranks as data, rank sums are the participants' own.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd

from data.analysis.errors import AnalysisError
from data.analysis.stats import FriedmanResult, friedman

RANKING_INSTRUMENT = "ranking"
"""Instrument id of the final ranking of the conditions (stored as the conditions in rank order)."""
LONG_COLUMNS = ("participant_id", "condition", "rank")


@dataclass(frozen=True)
class RankingResult:
    """The rankings of the complete participants and their Friedman test."""

    conditions: tuple[str, ...]
    participants: tuple[str, ...]
    """Participants whose ranking is complete and valid (rows of ``ranks``)."""
    ranks: np.ndarray
    """Shape (participants, conditions)."""
    dropped: tuple[tuple[str, str], ...]
    """(participant, why) of every ranking left out."""
    friedman: FriedmanResult | None
    """None with fewer than 2 complete rankings or fewer than 3 conditions."""

    @property
    def n(self) -> int:
        """Complete rankings."""
        return len(self.participants)

    @property
    def mean_ranks(self) -> tuple[float, ...]:
        """Mean rank of each condition over the complete rankings (NaN without any)."""
        if self.n == 0:
            return tuple(math.nan for _ in self.conditions)
        return tuple(float(v) for v in self.ranks.mean(axis=0))


def _why_invalid(ranks: dict[str, float], conditions: Sequence[str]) -> str | None:
    missing = [c for c in conditions if c not in ranks]
    if missing:
        return f"no rank for {', '.join(missing)}"
    values = sorted(ranks[c] for c in conditions)
    if values != list(range(1, len(conditions) + 1)):
        shown = ", ".join(f"{v:g}" for v in values)
        return f"expected the ranks 1..{len(conditions)} once each, got {shown}"
    return None


def ranking_result(table: pd.DataFrame, conditions: Sequence[str]) -> RankingResult:
    """Mean ranks and the Friedman test of the rankings in ``table`` over ``conditions`` (k >= 2)."""
    missing = [c for c in LONG_COLUMNS if c not in table.columns]
    if missing:
        raise AnalysisError(f"ranking: expected the columns {list(LONG_COLUMNS)}, got {list(table.columns)}")
    names = tuple(str(c) for c in conditions)
    if len(names) < 2:
        raise AnalysisError(f"ranking: expected at least 2 conditions, got {len(names)}")
    rows, kept, dropped = [], [], []
    latest = table.drop_duplicates(["participant_id", "condition"], keep="last")
    for pid, group in latest.groupby("participant_id", sort=False):
        ranks = {
            str(c): float(r)
            for c, r in zip(group["condition"], pd.to_numeric(group["rank"], errors="coerce"), strict=True)
            if not math.isnan(r)
        }
        extra = sorted(set(ranks) - set(names))
        why = f"ranks an unknown condition {', '.join(extra)}" if extra else _why_invalid(ranks, names)
        if why is not None:
            dropped.append((str(pid), why))
            continue
        kept.append(str(pid))
        rows.append([ranks[c] for c in names])
    matrix = np.asarray(rows, dtype=float).reshape(len(rows), len(names))
    test = friedman(matrix) if len(rows) >= 2 and len(names) >= 3 else None
    return RankingResult(names, tuple(kept), matrix, tuple(dropped), test)


def ranking_frame(result: RankingResult) -> pd.DataFrame:
    """One row per condition: condition, n, mean_rank, times_first (rank 1), for the CSV."""
    return pd.DataFrame(
        {
            "condition": list(result.conditions),
            "n": [result.n] * len(result.conditions),
            "mean_rank": list(result.mean_ranks),
            "times_first": [int((result.ranks[:, j] == 1).sum()) for j in range(len(result.conditions))],
        }
    )
