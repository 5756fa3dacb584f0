"""The two numbers of the paper's Tables 1-4, defined once and applied to every row.

* **Return** (final performance) of a run: the mean return of its evaluation
  episodes, played by the greedy policy after teaching, without feedback or
  learning (the last 5 teaching episodes if a run has no evaluation episodes).
  A table cell is the mean over seeds (with the standard deviation beside it).
* **Episodes** (convergence) of a run: the first teaching episode (counted from 1)
  at which the trailing mean of the last ``window`` (5) teaching returns has
  covered ``level`` (90%) of the way from the first teaching episode's return to
  the best trailing mean of the run. A run that never improves on its first
  episode gets the number of teaching episodes. A table cell is the mean over seeds.
"""

from __future__ import annotations

import numpy as np


def trailing_mean(returns: np.ndarray, window: int = 5) -> np.ndarray:
    """Mean of the last ``window`` returns at every episode (fewer at the start)."""
    returns = np.asarray(returns, dtype=float)
    cumulative = np.concatenate([[0.0], np.cumsum(returns)])
    ends = np.arange(1, len(returns) + 1)
    starts = np.maximum(0, ends - window)
    return (cumulative[ends] - cumulative[starts]) / (ends - starts)


def final_return(teaching_returns: np.ndarray, evaluation_returns: np.ndarray) -> float:
    """The run's Return (see the module docstring)."""
    if len(evaluation_returns):
        return float(np.mean(evaluation_returns))
    if not len(teaching_returns):
        raise ValueError("a run without any episode has no return")
    return float(np.mean(np.asarray(teaching_returns)[-5:]))


def convergence_episode(teaching_returns: np.ndarray, window: int = 5, level: float = 0.9) -> int:
    """The run's Episodes (see the module docstring)."""
    returns = np.asarray(teaching_returns, dtype=float)
    if not len(returns):
        raise ValueError("a run without teaching episodes has no convergence episode")
    smooth = trailing_mean(returns, window)
    start, best = returns[0], smooth.max()
    if best <= start:
        return len(returns)
    reached = np.nonzero(smooth >= start + level * (best - start))[0]
    return int(reached[0]) + 1
