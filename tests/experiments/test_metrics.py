"""Known answers for the Return and Episodes definitions."""

import numpy as np
import pytest

from experiments.metrics import convergence_episode, final_return, trailing_mean


def test_trailing_mean():
    np.testing.assert_allclose(trailing_mean(np.array([1, 2, 3, 4, 5, 6]), 3), [1, 1.5, 2, 3, 4, 5])


def test_final_return_prefers_evaluation_episodes():
    assert final_return(np.array([1, 2, 3]), np.array([10, 20])) == 15
    assert final_return(np.arange(10), np.array([])) == pytest.approx(np.mean([5, 6, 7, 8, 9]))


def test_convergence_episode_known_answer():
    returns = np.array([10, 10, 10, 10, 10, 200, 200, 200, 200, 200, 200, 200])
    # trailing means: 10 x5, then 48, 86, 124, 162, 200...; 90% of the way from 10 to 200 is 181
    assert convergence_episode(returns) == 10


def test_no_progress_counts_every_episode():
    assert convergence_episode(np.array([50, 40, 30, 20])) == 4
