"""Measuring a `StateRegion`'s threshold: the feature over the states a task's oracle visits.

Each task's `inconsistency_region` (Sect. 3.2.2: a person is inconsistent in some situations)
is thresholded by one rule: the value that puts ``share`` (25%) of the states the task's oracle
expert visits in its own episodes from fixed seeds inside the region. ``oracle_feature_values``
runs those episodes and reads the feature at every decision; ``threshold_for_share`` picks the
threshold (the quantile, or for a feature of whole numbers with ties the value whose share comes
closest; among the states where the feature is defined); ``share_inside`` is the share of all
visited states that a threshold puts inside. ``bench/inconsistency_regions.py``
prints them for every task; the thresholds are constants in the task modules.
"""

from __future__ import annotations

from collections.abc import Callable

import gymnasium as gym
import numpy as np

from tasks.base import Task

Feature = Callable[[gym.Env, np.ndarray], float]


def oracle_feature_values(
    task: Task, feature: Feature, *, episodes: int = 20, max_decisions: int | None = None, first_seed: int = 0
) -> np.ndarray:
    """``feature(env, s_t)`` at every decision of the oracle's greedy episodes (float64, NaN kept).

    Episode i runs from seed ``first_seed + i`` (simulated-run settings, sticky actions included);
    the measurement stops after ``episodes`` episodes or ``max_decisions`` decisions, whichever comes
    first (long games: Pong and Enduro episodes last thousands of decisions).
    """
    if episodes < 1:
        raise ValueError(f"expected at least 1 episode, got {episodes}")
    if max_decisions is not None and max_decisions < 1:
        raise ValueError(f"expected max_decisions None or >= 1, got {max_decisions}")
    values: list[float] = []
    env = task.make_env()
    oracle = task.make_oracle()
    try:
        for episode in range(episodes):
            observation, _ = env.reset(seed=first_seed + episode)
            oracle.reset(env)
            done = False
            while not done:
                if max_decisions is not None and len(values) >= max_decisions:
                    return np.asarray(values)
                values.append(float(feature(env, observation)))
                action = oracle.act(env, observation)
                observation, _, terminated, truncated, _ = env.step(action)
                oracle.observe(action)
                done = terminated or truncated
    finally:
        env.close()
    return np.asarray(values)


def share_inside(values: np.ndarray, threshold: float, above: bool) -> float:
    """The share of ``values`` inside the region (NaN values count as outside)."""
    values = np.asarray(values, dtype=np.float64)
    if values.size == 0:
        raise ValueError("expected at least one feature value, got none")
    with np.errstate(invalid="ignore"):
        inside = values >= threshold if above else values <= threshold
    return float(np.mean(inside))


def threshold_for_share(values: np.ndarray, share: float, above: bool) -> float:
    """The threshold among the finite ``values`` whose region holds the share closest to ``share`` of them.

    For a continuous feature this is the (1 - share) quantile (``above``) or the share quantile;
    for whole-number features (RAM bytes) with ties it is the value whose share is nearest. The
    share is among the states where the feature is defined (NaN values are left out: Pong's
    quantile is over the states with the ball in play).
    """
    if not 0.0 < share < 1.0:
        raise ValueError(f"expected a share strictly between 0 and 1, got {share!r}")
    values = np.asarray(values, dtype=np.float64)
    finite = np.sort(values[np.isfinite(values)])
    if finite.size == 0:
        raise ValueError("expected at least one finite feature value, got none")
    candidates = np.unique(finite)
    if above:  # share of values >= c
        shares = (finite.size - np.searchsorted(finite, candidates, side="left")) / finite.size
    else:  # share of values <= c
        shares = np.searchsorted(finite, candidates, side="right") / finite.size
    return float(candidates[int(np.argmin(np.abs(shares - share)))])
