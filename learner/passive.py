"""Passive rewarding under uncertainty (Sect. 3.3; Algorithm 3, lines 27-31).

While the agent queries continuously and the teacher stays silent (no correction,
no evaluation, not on hold, not "unsure"), the teacher is assumed to accept the
executed behaviour once the silence has lasted longer than the grace period t_g
(Eq. 8); from then on every step is aggregated as (s_t, a_t, +1). As soon as any
of those conditions changes, passive rewarding stops and the timer restarts the
next time they hold again. Time is the caller's clock (``now`` in seconds), never
the wall clock, and measured, not a nominal step length.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from learner.errors import SettingsError


@dataclass(frozen=True)
class PassiveRewardTimer:
    """The state of the grace-period timer."""

    grace_period: float
    """t_g in seconds (Eq. 8)."""
    silent_since: float | None = None
    """When the current uninterrupted stretch of silent queries began, or None."""


@dataclass(frozen=True)
class PassiveRewardDecision:
    """What the timer decided at one step."""

    timer: PassiveRewardTimer
    reward: bool
    """True when this step is passively rewarded with h = +1."""


def passive_reward_step(
    timer: PassiveRewardTimer,
    *,
    now: float,
    querying: bool,
    feedback_given: bool,
    on_hold: bool,
    unsure: bool,
) -> PassiveRewardDecision:
    """Advance the timer by one step and say whether this step is passively rewarded."""
    if not (querying and not feedback_given and not on_hold and not unsure):
        return PassiveRewardDecision(replace(timer, silent_since=None), False)
    if timer.silent_since is None:
        return PassiveRewardDecision(replace(timer, silent_since=now), False)
    if now < timer.silent_since:
        raise SettingsError(
            f"time must not go backwards: the silence started at {timer.silent_since} s, now is {now} s"
        )
    return PassiveRewardDecision(timer, now - timer.silent_since > timer.grace_period)
