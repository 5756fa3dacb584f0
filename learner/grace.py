"""The grace period of passive rewarding (Sect. 3.3, Eq. 8).

t_g solves  integral_0^{t_g} P(x) dx = 0.95  for a human response-time density P,
i.e. it is the 95% quantile of the response-time distribution. With the TAMER
model P ~ Gamma(shape 2, scale 0.28 s) (Knox & Stone) it is about 1.33 s.
"""

from __future__ import annotations

from dataclasses import dataclass

from scipy import stats

from learner.errors import SettingsError


@dataclass(frozen=True)
class ResponseTimeModel:
    """A Gamma distribution of human response times, in seconds."""

    shape: float = 2.0
    """Gamma shape k."""
    scale: float = 0.28
    """Gamma scale theta, in seconds."""

    def __post_init__(self) -> None:
        if not (self.shape > 0 and self.scale > 0):
            raise SettingsError(
                f"a Gamma response-time model needs shape > 0 and scale > 0, got {self.shape}, {self.scale}"
            )


def grace_period(model: ResponseTimeModel = ResponseTimeModel(), coverage: float = 0.95) -> float:
    """Eq. (8): the time t_g at which the response-time CDF reaches ``coverage``."""
    if not 0.0 < coverage < 1.0:
        raise SettingsError(f"coverage must lie strictly between 0 and 1, got {coverage}")
    return float(stats.gamma.ppf(coverage, a=model.shape, scale=model.scale))
