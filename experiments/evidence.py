"""The evidence columns of a results row: what the teacher gave, what the agent asked, how good D was.

Per run (from its episode records and its label audit, ``session.LabelAudit``), over the teaching
episodes only:

* ``feedback_share``: teacher labels delivered per teaching step;
* ``query_share``: steps with a query per teaching step;
* ``passive_labels``: (s_t, a_t, +1) aggregated by passive rewarding;
* ``passive_label_accuracy``: the share of those whose a_t is the oracle's action in s_t;
* ``teacher_label_accuracy``: the share of the teacher's labels that agree with the oracle at the
  state where they land (about 60% with 40% mistakes; more with "no mistakes in AQ").

From the run's ``session.InformativenessReport`` (``INFORMATIVENESS_COLUMNS``): the share of
decisions where the agent's action is not the oracle's, the AUROC of u_e and of u_a for that and of
u_a for the teacher's label being wrong, the lifts of EQ and AQ (P(agent wrong | queried) /
P(agent wrong | not queried)), the epistemic query share of the run's first tenth and last
quarter, and the aleatoric queries per decision in and outside the teacher's inconsistency region.

A row's value is the mean over its seeds' runs (accuracies: pooled over the runs' labels, NaN if
there were none; the informativeness measures: the mean over the runs that have one, ignoring
NaN, NaN if none has). The row's Return gets a 95% percentile bootstrap interval of the mean over seeds
(``bootstrap_interval``, 10,000 resamples, a fixed seed so a table is reproducible).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np

from experiments.run import RunResult
from session import InformativenessReport

INFORMATIVENESS_COLUMNS = (
    "agent_wrong_share",
    "auroc_epistemic_agent_wrong",
    "auroc_aleatoric_label_wrong",
    "auroc_aleatoric_agent_wrong",
    "lift_epistemic",
    "lift_aleatoric",
    "epistemic_query_share_first_tenth",
    "epistemic_query_share_last_quarter",
    "aleatoric_query_share_region",
    "aleatoric_query_share_outside",
)
"""The measures of ``session.InformativenessReport`` a results row carries (``InformativenessReport.measures``)."""
EVIDENCE_COLUMNS = (
    "seeds",
    "feedback_share",
    "query_share",
    "passive_labels",
    "passive_label_accuracy",
    "teacher_label_accuracy",
    "return_ci_low",
    "return_ci_high",
    *INFORMATIVENESS_COLUMNS,
)


def bootstrap_interval(
    values: Sequence[float], *, level: float = 0.95, resamples: int = 10_000, seed: int = 0, statistic=np.mean
) -> tuple[float, float]:
    """The percentile bootstrap interval of ``statistic`` (the mean; or e.g. ``np.median``) of ``values``
    (one value: that value twice)."""
    data = np.asarray(values, dtype=float)
    if data.size == 0:
        raise ValueError("a bootstrap interval needs at least one value")
    if data.size == 1:
        return float(data[0]), float(data[0])
    rng = np.random.default_rng(seed)
    estimates = statistic(data[rng.integers(0, data.size, (resamples, data.size))], axis=1)
    tail = (1.0 - level) / 2.0
    low, high = np.quantile(estimates, [tail, 1.0 - tail])
    return float(low), float(high)


def _ratio(numerator: float, denominator: float) -> float:
    return numerator / denominator if denominator else math.nan


def mean_ignoring_nan(values: Iterable[float]) -> float:
    """The mean of the values that are not NaN; NaN when none is (no warning, unlike ``np.nanmean``)."""
    kept = [float(v) for v in values if not math.isnan(v)]
    return float(np.mean(kept)) if kept else math.nan


def mean_informativeness(
    reports: Iterable[Mapping[str, Any] | None], names: Sequence[str] = INFORMATIVENESS_COLUMNS
) -> dict[str, float]:
    """The measures ``names`` (``session.informativeness.MEASURES``) of stored ``InformativenessReport.as_dict()``
    reports, each the mean over the reports ignoring NaN (None: a run or session stored before the report)."""
    measures = [InformativenessReport.from_dict(report).measures() for report in reports if report]
    return {name: mean_ignoring_nan(m[name] for m in measures) for name in names}


def run_evidence(result: RunResult) -> dict[str, float]:
    """The evidence of one run (module docstring); accuracies NaN without an audit."""
    teaching = [e for e in result.episodes if e["teaching"]]
    steps = sum(e["length"] for e in teaching)
    given = sum(e["corrections"] + e["rewards"] + e["punishments"] for e in teaching)
    audit = result.audit or {}
    return {
        "feedback_share": _ratio(given, steps),
        "query_share": _ratio(sum(e["queries_total"] for e in teaching), steps),
        "passive_labels": float(sum(e["passive_rewards"] for e in teaching)),
        "passive_labels_right": float(audit.get("passive_labels_right", math.nan)),
        "teacher_labels": float(audit.get("teacher_labels", math.nan)),
        "teacher_labels_right": float(audit.get("teacher_labels_right", math.nan)),
    }


def row_evidence(results: Sequence[RunResult], returns: Sequence[float]) -> dict[str, float]:
    """The evidence columns of a row from its runs and their Returns (one per run, same order)."""
    if not results or len(results) != len(returns):
        raise ValueError(f"a row needs one Return per run, got {len(results)} runs and {len(returns)} returns")
    runs = [run_evidence(r) for r in results]
    total = {key: sum(run[key] for run in runs) for key in runs[0]}
    low, high = bootstrap_interval(returns)
    return {
        "seeds": len(results),
        "feedback_share": float(np.mean([run["feedback_share"] for run in runs])),
        "query_share": float(np.mean([run["query_share"] for run in runs])),
        "passive_labels": total["passive_labels"] / len(runs),
        "passive_label_accuracy": _ratio(total["passive_labels_right"], total["passive_labels"]),
        "teacher_label_accuracy": _ratio(total["teacher_labels_right"], total["teacher_labels"]),
        "return_ci_low": low,
        "return_ci_high": high,
        **mean_informativeness(r.informativeness for r in results),
    }
