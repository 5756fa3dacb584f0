"""The grace period of Eq. (8) and the passive-rewarding timer of Sect. 3.3 with a fake clock."""

import math

import pytest

from learner.errors import SettingsError
from learner.grace import ResponseTimeModel, grace_period
from learner.passive import PassiveRewardTimer, passive_reward_step


def _gamma2_cdf(t: float, scale: float) -> float:
    x = t / scale
    return 1.0 - math.exp(-x) * (1.0 + x)  # closed form of the Gamma(2) CDF


def test_grace_period_of_gamma_2_028_is_its_95_percent_quantile():
    low, high = 0.0, 10.0
    for _ in range(200):  # bisection on the closed form, independent of scipy
        mid = (low + high) / 2
        low, high = (mid, high) if _gamma2_cdf(mid, 0.28) < 0.95 else (low, mid)
    assert grace_period() == pytest.approx(low, abs=1e-6)
    assert abs(grace_period() - 1.3283) < 0.01


def test_grace_period_scales_with_the_model():
    assert grace_period(ResponseTimeModel(2.0, 0.56)) == pytest.approx(2 * grace_period(), rel=1e-9)


def test_bad_response_model_and_coverage():
    with pytest.raises(SettingsError, match="shape > 0"):
        ResponseTimeModel(0.0, 0.28)
    with pytest.raises(SettingsError, match="coverage"):
        grace_period(coverage=1.0)


def _run(timer, steps):
    """Drive the timer through (now, querying, feedback, hold, unsure) tuples; list the rewarded times."""
    rewarded = []
    for now, querying, feedback, hold, unsure in steps:
        decision = passive_reward_step(
            timer, now=now, querying=querying, feedback_given=feedback, on_hold=hold, unsure=unsure
        )
        timer = decision.timer
        if decision.reward:
            rewarded.append(round(now, 3))
    return rewarded


def _silent_queries(start, stop, dt=0.1):
    n = round((stop - start) / dt)
    return [(round(start + i * dt, 3), True, False, False, False) for i in range(n)]


def test_rewards_exactly_the_steps_after_the_grace_period():
    timer = PassiveRewardTimer(grace_period=1.0)
    rewarded = _run(timer, _silent_queries(0.0, 1.5))
    # silence starts at 0.0; strictly more than 1.0 s later: 1.1, 1.2, 1.3, 1.4
    assert rewarded == [1.1, 1.2, 1.3, 1.4]


def test_feedback_restarts_the_timer():
    timer = PassiveRewardTimer(grace_period=1.0)
    steps = _silent_queries(0.0, 1.2) + [(1.2, True, True, False, False)] + _silent_queries(1.3, 2.6)
    # rewarded 1.1 before the feedback at 1.2; silence restarts at 1.3 -> rewarded from 2.4
    assert _run(timer, steps) == [1.1, 2.4, 2.5]


@pytest.mark.parametrize("field", ["query_end", "hold", "unsure"])
def test_query_end_hold_and_unsure_restart_the_timer(field):
    interruption = {
        "query_end": (0.9, False, False, False, False),
        "hold": (0.9, True, False, True, False),
        "unsure": (0.9, True, False, False, True),
    }[field]
    steps = _silent_queries(0.0, 0.9) + [interruption] + _silent_queries(1.0, 2.2)
    assert _run(PassiveRewardTimer(grace_period=1.0), steps) == [2.1]


def test_no_reward_without_queries():
    steps = [(i * 0.1, False, False, False, False) for i in range(50)]
    assert _run(PassiveRewardTimer(grace_period=1.0), steps) == []
