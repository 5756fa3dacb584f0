"""Do the agent's queries carry information? Where its uncertainties point against the oracle, per run.

Algorithm 3 asks for feedback when the epistemic uncertainty u_e = G(s) exceeds th_e (EQ) or
the aleatoric uncertainty u_a = A(s), a predicted probability of a policy mistake (Eq. 6),
exceeds th_a (AQ). Only a simulated run knows the oracle's action at every state, so only a
simulated run (or a scripted participant's session) can say whether those queries fall where
help is needed. The measures, over the teaching decisions only (evaluation episodes never
reach a recorder's ``step``):

* ``auroc``: the area under the ROC curve of a score for a boolean outcome (Mann-Whitney U over
  n_pos n_neg, ties counted one half): 1 when the score ranks every positive above every
  negative, 0.5 for a score that carries no information;
* ``query_lift``: P(agent wrong | queried) / P(agent wrong | not queried);
* ``InformativenessReport``: the AUROCs of u_e and u_a for "the agent's action is not the
  oracle's", of u_a for "the label at this state is wrong" (the rule of
  ``session.audit.label_is_right``) and for "the state is in the teacher's inconsistency region",
  the lifts of EQ and AQ, counts per sixtieth of the run (``BINS``) and per region, from which
  the query shares of its first tenth, last quarter, thirds and tenths (Fig. 6's fading epistemic
  queries) and in and outside the region follow, and the quantiles of u_e and u_a over the run.

``InformativenessAudit`` is the recorder that collects them: a ``session.LabelAudit`` (every call
handed on unchanged to ``inner``, the labels tallied) that also keeps a few numbers per decision
and makes the report at the end. It extends the label audit rather than sitting beside it, so
the oracle is asked once per decision and both audits judge the same action.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import MISSING, dataclass, field, fields
from typing import Any

import numpy as np

from learner import Correction, Feedback, QueryThresholds, StepResult
from session.audit import LabelAudit
from session.recorders import Recorder

BINS = 60
"""Equal parts of a run's teaching decisions, by decision index (60 divides into tenths, quarters and thirds)."""
FIRST_TENTH = slice(0, BINS // 10)
LAST_QUARTER = slice(BINS - BINS // 4, BINS)
FIRST_THIRD = slice(0, BINS // 3)
LAST_THIRD = slice(BINS - BINS // 3, BINS)
TENTHS = tuple(slice(k * BINS // 10, (k + 1) * BINS // 10) for k in range(10))
QUANTILE_LEVELS = tuple(k / 100 for k in range(101))
"""The levels of a report's ``uncertainty_quantiles``."""

BIN_FIELDS = (
    "bin_decisions",
    "bin_epistemic_queries",
    "bin_aleatoric_queries",
    "bin_agent_wrong",
    "bin_epistemic_uncertain",
)
"""The report's counts per bin."""

StepAuditSink = Callable[[int | None, bool | None, bool | None], object]
"""Takes (oracle action, the step's teacher label right, state in the region) of each step, after it was recorded."""


def auroc(scores: Sequence[float] | np.ndarray, positives: Sequence[bool] | np.ndarray) -> float:
    """The area under the ROC curve of ``scores`` for ``positives``: U / (n_pos n_neg), ties counted one half.

    U is the Mann-Whitney statistic of the positives' scores, from mid-ranks (tied scores share the
    mean of their ranks). NaN when either class is empty.
    """
    values = np.asarray(scores, dtype=float)
    labels = np.asarray(positives, dtype=bool)
    if values.ndim != 1 or values.shape != labels.shape:
        raise ValueError(
            f"expected scores and positives of one equal length, got shapes {values.shape} and {labels.shape}"
        )
    if np.isnan(values).any():
        raise ValueError("expected scores without NaN")
    n_pos = int(labels.sum())
    n_neg = labels.size - n_pos
    if n_pos == 0 or n_neg == 0:
        return math.nan
    order = np.argsort(values, kind="stable")
    _, first, counts = np.unique(values[order], return_index=True, return_counts=True)
    ranks = np.empty(values.size)
    ranks[order] = np.repeat(first + (counts + 1) / 2.0, counts)  # 1-based mid-ranks
    u = ranks[labels].sum() - n_pos * (n_pos + 1) / 2.0
    return float(u / (n_pos * n_neg))


def query_lift(agent_wrong: Sequence[bool] | np.ndarray, queried: Sequence[bool] | np.ndarray) -> float:
    """P(agent wrong | queried) / P(agent wrong | not queried).

    NaN when no step was queried, when every step was (either group empty), or when the agent
    was never wrong at an unqueried step (the denominator is 0).
    """
    wrong = np.asarray(agent_wrong, dtype=bool)
    asked = np.asarray(queried, dtype=bool)
    if wrong.ndim != 1 or wrong.shape != asked.shape:
        raise ValueError(
            f"expected agent_wrong and queried of one equal length, got shapes {wrong.shape} and {asked.shape}"
        )
    n_asked = int(asked.sum())
    if n_asked == 0 or n_asked == asked.size:
        return math.nan
    unasked_wrong = wrong[~asked].mean()
    if unasked_wrong == 0:
        return math.nan
    return float(wrong[asked].mean() / unasked_wrong)


def _share(numerator: float, denominator: float) -> float:
    return numerator / denominator if denominator else math.nan


def _plain(value: Any) -> Any:
    """JSON-ready: NaN as None, tuples as lists (inside mappings too)."""
    if isinstance(value, Mapping):
        return {key: _plain(item) for key, item in value.items()}
    if isinstance(value, tuple | list):
        return [_plain(item) for item in value]
    if isinstance(value, float) and math.isnan(value):
        return None
    return value


def _quantile_grid(data: Mapping[str, Sequence[float | None]]) -> dict[str, tuple[float, ...]]:
    """A stored quantile grid read back: lists as tuples, None as NaN."""
    return {key: tuple(math.nan if v is None else float(v) for v in values) for key, values in data.items()}


def uncertainty_quantiles(epistemic: np.ndarray, aleatoric: np.ndarray) -> dict[str, tuple[float, ...]]:
    """The ``QUANTILE_LEVELS`` quantiles of u_e and u_a over a run's decisions (linear interpolation; NaN without
    a decision): ``levels``, ``epistemic``, ``aleatoric``."""
    grid = {"levels": QUANTILE_LEVELS}
    for kind, values in (("epistemic", epistemic), ("aleatoric", aleatoric)):
        found = np.quantile(values, QUANTILE_LEVELS) if len(values) else np.full(len(QUANTILE_LEVELS), math.nan)
        grid[kind] = tuple(float(v) for v in found)
    return grid


@dataclass(frozen=True)
class InformativenessReport:
    """Whether a run's queries fell where the agent was wrong, over its teaching decisions (module docstring).

    A decision counts when the oracle's action in its state was known and the agent made it
    (a person's own moves are not the agent's). ``kind`` below is 'epistemic' or 'aleatoric'.
    """

    decisions: int
    agent_wrong_share: float
    """Share of the decisions whose policy action differs from the oracle's."""
    auroc_epistemic_agent_wrong: float
    """AUROC of u_e for "the agent's action differs from the oracle's"."""
    auroc_aleatoric_label_wrong: float
    """AUROC of u_a at the labelled state (s_t for a correction at t, s_{t-1} for an evaluation at t) for
    "the teacher's label is wrong", over the teacher labels that landed."""
    auroc_aleatoric_agent_wrong: float
    """AUROC of u_a for "the agent's action differs from the oracle's"."""
    auroc_aleatoric_region: float
    """AUROC of u_a for "the state is in the teacher's inconsistency region" (NaN without region information)."""
    lift_epistemic: float
    """``query_lift`` of the epistemic queries."""
    lift_aleatoric: float
    """``query_lift`` of the aleatoric queries."""
    labels: int
    """Teacher labels in ``auroc_aleatoric_label_wrong``."""
    bin_decisions: tuple[int, ...]
    """Decisions per sixtieth of the run (``BINS``; decision i of n falls in bin i * 60 // n)."""
    bin_epistemic_queries: tuple[int, ...]
    bin_aleatoric_queries: tuple[int, ...]
    bin_agent_wrong: tuple[int, ...]
    bin_epistemic_uncertain: tuple[int, ...]
    """u_e > the th_e in force, whether or not the condition queries (Fig. 6's uncertain ratio)."""
    queries: int = 0
    """Decisions with a query of either cause."""
    decisions_in_region: int = 0
    decisions_outside_region: int = 0
    """Decisions whose state was known to be outside the region (both 0 without region information)."""
    aleatoric_queries_in_region: int = 0
    aleatoric_queries_outside_region: int = 0
    epistemic_queries_in_region: int = 0
    epistemic_queries_outside_region: int = 0
    uncertainty_quantiles: Mapping[str, tuple[float, ...]] = field(default_factory=dict)
    """``uncertainty_quantiles`` of the decisions' u_e and u_a (``levels`` 0, 0.01, ..., 1), e.g. for thresholds
    that a learner like this one would exceed on a given share of its steps."""

    def __post_init__(self) -> None:
        for name in BIN_FIELDS:
            counts = tuple(int(c) for c in getattr(self, name))
            if len(counts) != BINS:
                raise ValueError(f"InformativenessReport.{name}: expected {BINS} counts, got {len(counts)}")
            object.__setattr__(self, name, counts)
        if sum(self.bin_decisions) != self.decisions:
            raise ValueError(
                f"InformativenessReport: expected bin_decisions to sum to decisions ({self.decisions}), "
                f"got {sum(self.bin_decisions)}"
            )
        object.__setattr__(self, "uncertainty_quantiles", _quantile_grid(self.uncertainty_quantiles))

    # ------------------------------------------------------------------ shares over the run
    def query_share_over(self, kind: str, span: slice) -> float:
        """Queries of ``kind`` per decision in the bins ``span`` (NaN without a decision there)."""
        if kind not in QUERY_KINDS:
            raise ValueError(f"expected a query kind of {QUERY_KINDS}, got {kind!r}")
        queries = self.bin_epistemic_queries if kind == "epistemic" else self.bin_aleatoric_queries
        return _share(sum(queries[span]), sum(self.bin_decisions[span]))

    def first_tenth(self, kind: str) -> float:
        """Queries of ``kind`` per decision in the run's first tenth."""
        return self.query_share_over(kind, FIRST_TENTH)

    def last_quarter(self, kind: str) -> float:
        """... in its last quarter."""
        return self.query_share_over(kind, LAST_QUARTER)

    def first_third(self, kind: str) -> float:
        """... in its first third."""
        return self.query_share_over(kind, FIRST_THIRD)

    def last_third(self, kind: str) -> float:
        """... in its last third."""
        return self.query_share_over(kind, LAST_THIRD)

    def per_tenth(self, kind: str) -> tuple[float, ...]:
        """... in each tenth of the run (10 values)."""
        return tuple(self.query_share_over(kind, span) for span in TENTHS)

    @property
    def query_share(self) -> float:
        """Decisions with a query per decision."""
        return _share(self.queries, self.decisions)

    # ------------------------------------------------------------------ the region
    @property
    def region_share(self) -> float:
        """Share of the decisions with region information that were in the region."""
        return _share(self.decisions_in_region, self.decisions_in_region + self.decisions_outside_region)

    @property
    def aleatoric_query_share_region(self) -> float:
        """Aleatoric queries per decision in the region (NaN without a decision there)."""
        return _share(self.aleatoric_queries_in_region, self.decisions_in_region)

    @property
    def aleatoric_query_share_outside(self) -> float:
        """Aleatoric queries per decision outside the region (NaN without a decision known to be there)."""
        return _share(self.aleatoric_queries_outside_region, self.decisions_outside_region)

    @property
    def aleatoric_region_ratio(self) -> float:
        """``aleatoric_query_share_region`` / ``aleatoric_query_share_outside`` (NaN if either is NaN or the latter 0)."""
        outside = self.aleatoric_query_share_outside
        return math.nan if math.isnan(outside) or outside == 0 else self.aleatoric_query_share_region / outside

    # ------------------------------------------------------------------ as data
    def measures(self) -> dict[str, float]:
        """The report's numbers by name (``MEASURES``), for tables of runs."""
        spans = {f"{kind}_query_share_{name}": getattr(self, name)(kind) for kind in QUERY_KINDS for name in SPAN_NAMES}
        return {name: float(spans[name] if name in spans else getattr(self, name)) for name in MEASURES}

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready plain data (NaN as None, the bins as lists); ``from_dict`` reads it back."""
        return {f.name: _plain(getattr(self, f.name)) for f in fields(self)}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> InformativenessReport:
        values = {}
        for f in fields(cls):
            if f.name not in data:
                if f.default is MISSING and f.default_factory is MISSING:
                    raise ValueError(
                        f"InformativenessReport.from_dict: expected the key {f.name!r}, got {sorted(data)}"
                    )
                continue
            value = data[f.name]
            values[f.name] = math.nan if value is None and f.type == "float" else value
        return cls(**values)


QUERY_KINDS = ("epistemic", "aleatoric")
SPAN_NAMES = ("first_tenth", "last_quarter", "first_third", "last_third")
"""The named spans of ``InformativenessReport`` (its methods of these names)."""
MEASURES = (
    "agent_wrong_share",
    "auroc_epistemic_agent_wrong",
    "auroc_aleatoric_label_wrong",
    "auroc_aleatoric_agent_wrong",
    "auroc_aleatoric_region",
    "lift_epistemic",
    "lift_aleatoric",
    "query_share",
    *(f"{kind}_query_share_{name}" for kind in QUERY_KINDS for name in SPAN_NAMES),
    "region_share",
    "aleatoric_query_share_region",
    "aleatoric_query_share_outside",
    "aleatoric_region_ratio",
)
"""The scalar measures of a report (``InformativenessReport.measures``): its fields and properties, and
'<kind>_query_share_<span>' for the named spans."""


def _bin_counts(index: np.ndarray, mask: np.ndarray | None = None) -> tuple[int, ...]:
    chosen = index if mask is None else index[mask]
    return tuple(int(c) for c in np.bincount(chosen, minlength=BINS))


def informativeness_report(
    *,
    epistemic: np.ndarray,
    aleatoric: np.ndarray,
    query_epistemic: np.ndarray,
    query_aleatoric: np.ndarray,
    agent_wrong: np.ndarray,
    epistemic_threshold: np.ndarray,
    in_region: np.ndarray,
    label_aleatoric: np.ndarray,
    label_wrong: np.ndarray,
) -> InformativenessReport:
    """The report of a run's decisions, one entry per decision in order (``in_region``: 1 in, 0 outside,
    -1 unknown), and of its teacher labels (u_a at the labelled state, whether the label is wrong)."""
    n = len(epistemic)
    index = np.arange(n) * BINS // max(n, 1)
    known = in_region >= 0
    inside = in_region == 1
    outside = in_region == 0
    region = auroc(aleatoric[known], inside[known]) if known.any() else math.nan
    return InformativenessReport(
        decisions=n,
        agent_wrong_share=float(agent_wrong.mean()) if n else math.nan,
        auroc_epistemic_agent_wrong=auroc(epistemic, agent_wrong),
        auroc_aleatoric_label_wrong=auroc(label_aleatoric, label_wrong),
        auroc_aleatoric_agent_wrong=auroc(aleatoric, agent_wrong),
        auroc_aleatoric_region=region,
        lift_epistemic=query_lift(agent_wrong, query_epistemic),
        lift_aleatoric=query_lift(agent_wrong, query_aleatoric),
        labels=len(label_wrong),
        bin_decisions=_bin_counts(index),
        bin_epistemic_queries=_bin_counts(index, query_epistemic),
        bin_aleatoric_queries=_bin_counts(index, query_aleatoric),
        bin_agent_wrong=_bin_counts(index, agent_wrong),
        bin_epistemic_uncertain=_bin_counts(index, epistemic > epistemic_threshold),
        decisions_in_region=int(inside.sum()),
        decisions_outside_region=int(outside.sum()),
        aleatoric_queries_in_region=int((query_aleatoric & inside).sum()),
        aleatoric_queries_outside_region=int((query_aleatoric & outside).sum()),
        epistemic_queries_in_region=int((query_epistemic & inside).sum()),
        epistemic_queries_outside_region=int((query_epistemic & outside).sum()),
        queries=int((query_epistemic | query_aleatoric).sum()),
        uncertainty_quantiles=uncertainty_quantiles(epistemic, aleatoric),
    )


class InformativenessAudit(LabelAudit):
    """A ``LabelAudit`` that also keeps what ``InformativenessReport`` needs of every decision (module docstring).

    ``oracle_action`` and ``in_region`` (True, False, or None for no region) are asked once per
    step, after the teacher answered it. A step recorded without the agent's result (a person
    playing) or without the oracle's action is not part of the report (its labels are still
    tallied as ``LabelAudit`` does). ``on_step``, when given, gets each step's (oracle action, whether
    its teacher label was right (None without one), in the region) after ``inner`` recorded the step
    (a ``session.StoreRecorder`` keeps them beside the step: ``StoreRecorder.audit_step``).
    The cost per step is a few list appends; the arrays are made by ``report``.
    """

    def __init__(
        self,
        inner: Recorder,
        oracle_action: Callable[[], int | None],
        in_region: Callable[[], bool | None] | None = None,
        *,
        on_step: StepAuditSink | None = None,
    ) -> None:
        super().__init__(inner, oracle_action)
        self._in_region = in_region
        self._on_step = on_step
        self._epistemic: list[float] = []
        self._aleatoric: list[float] = []
        self._query_epistemic: list[bool] = []
        self._query_aleatoric: list[bool] = []
        self._agent_wrong: list[bool] = []
        self._region: list[int] = []
        """1 in the region, 0 outside, -1 unknown."""
        self._thresholds: list[float] = []
        """th_e in force at each decision of the closed episodes."""
        self._label_aleatoric: list[float] = []
        self._label_wrong: list[bool] = []
        self._result: StepResult | None = None
        self._previous_aleatoric: float | None = None
        """u_a of the previous decision of the episode, the state an evaluation now labels (None: not audited)."""
        self._step_label: bool | None = None
        self.last_step_audit: tuple[int | None, bool | None, bool | None] = (None, None, None)
        """(oracle action, the teacher label right, in the region) of the latest step."""

    def step(self, **step: Any) -> object:
        recorded = super().step(**step)
        if self._on_step is not None:
            self._on_step(*self.last_step_audit)
        return recorded

    def _audit(
        self, oracle: int | None, executed_action: int, feedback: Sequence[Feedback], result: StepResult | None
    ) -> None:
        region = self._in_region() if self._in_region is not None else None
        self._result = result
        self._step_label = None
        super()._audit(oracle, executed_action, feedback, result)
        self.last_step_audit = (oracle, self._step_label, region)
        if result is None or oracle is None:
            self._previous_aleatoric = None
            return
        self._epistemic.append(result.epistemic_uncertainty)
        self._aleatoric.append(result.aleatoric_uncertainty)
        self._query_epistemic.append(result.query_epistemic)
        self._query_aleatoric.append(result.query_aleatoric)
        self._agent_wrong.append(result.policy_action != oracle)
        self._region.append(-1 if region is None else int(region))
        self._previous_aleatoric = result.aleatoric_uncertainty

    def _label_checked(self, value: Feedback, right: bool) -> None:
        self._step_label = right
        # u_a of the state labelled: s_t for a correction, s_{t-1} for an evaluation (label_is_right's rule)
        if isinstance(value, Correction):
            labelled = None if self._result is None else self._result.aleatoric_uncertainty
        else:
            labelled = self._previous_aleatoric
        if labelled is not None:
            self._label_aleatoric.append(labelled)
            self._label_wrong.append(not right)

    def _episode_ended(self, thresholds: QueryThresholds | None) -> None:
        epistemic = thresholds.epistemic if thresholds is not None else math.inf
        self._thresholds.extend([epistemic] * (len(self._epistemic) - len(self._thresholds)))
        self._previous_aleatoric = None

    def report(self) -> InformativenessReport:
        """The report of the decisions so far (those of an episode not closed yet judged by the last th_e known)."""
        n = len(self._epistemic)
        last = self._thresholds[-1] if self._thresholds else math.inf
        thresholds = np.array(self._thresholds + [last] * (n - len(self._thresholds)), dtype=float)
        return informativeness_report(
            epistemic=np.array(self._epistemic, dtype=float),
            aleatoric=np.array(self._aleatoric, dtype=float),
            query_epistemic=np.array(self._query_epistemic, dtype=bool),
            query_aleatoric=np.array(self._query_aleatoric, dtype=bool),
            agent_wrong=np.array(self._agent_wrong, dtype=bool),
            epistemic_threshold=thresholds,
            in_region=np.array(self._region, dtype=np.int8),
            label_aleatoric=np.array(self._label_aleatoric, dtype=float),
            label_wrong=np.array(self._label_wrong, dtype=bool),
        )
