"""Active queries (Algorithm 3, lines 9-14): the agent asks for feedback when
u_e = G(s) > th_e (epistemic, EQ) or u_a = A(s) > th_a (aleatoric, AQ).

Thresholds are fixed by default. As an option (as ThriftyDAgger does), they are
recomputed at each episode end from a target query rate: th = the (1 - rate)
quantile of the uncertainties of recent steps, so that about ``rate`` of the
states seen lately would have queried.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from common.vocabulary import QueryCause
from learner.errors import SettingsError


@dataclass(frozen=True)
class QueryThresholds:
    """th_e and th_a."""

    epistemic: float
    aleatoric: float


@dataclass(frozen=True)
class QueryDecision:
    """Which uncertainty triggers a query at one state."""

    epistemic: bool
    aleatoric: bool

    @property
    def query(self) -> bool:
        """Whether the agent queries (env.queryFeedbackAlert())."""
        return self.epistemic or self.aleatoric

    @property
    def cause(self) -> QueryCause | None:
        """Epistemic, aleatoric, both, or None."""
        if self.epistemic and self.aleatoric:
            return QueryCause.BOTH
        if self.epistemic:
            return QueryCause.EPISTEMIC
        return QueryCause.ALEATORIC if self.aleatoric else None


def decide_query(
    epistemic_uncertainty: float,
    aleatoric_uncertainty: float,
    thresholds: QueryThresholds,
    *,
    epistemic_queries: bool,
    aleatoric_queries: bool,
) -> QueryDecision:
    """Lines 9-14 of Algorithm 3, each test enabled by the condition (EQ, AQ)."""
    return QueryDecision(
        epistemic=epistemic_queries and epistemic_uncertainty > thresholds.epistemic,
        aleatoric=aleatoric_queries and aleatoric_uncertainty > thresholds.aleatoric,
    )


def target_rate_threshold(recent_uncertainties: np.ndarray, rate: float) -> float:
    """The (1 - rate) quantile of recent uncertainties: about ``rate`` of them lie above it."""
    if not 0.0 < rate < 1.0:
        raise SettingsError(f"a target query rate must lie in (0, 1), got {rate}")
    values = np.asarray(recent_uncertainties, dtype=np.float64)
    if values.size == 0:
        raise SettingsError("a target-rate threshold needs at least one recent uncertainty, got none")
    return float(np.quantile(values, 1.0 - rate))
