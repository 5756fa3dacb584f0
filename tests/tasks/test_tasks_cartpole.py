"""Tests of the CartPole task and its linear-rule expert."""

import numpy as np
import pytest

from tasks import get_task
from tasks.cartpole import PUSH_LEFT, PUSH_RIGHT, CartPoleOracle


def test_rule_known_answers():
    oracle = CartPoleOracle()
    assert oracle.act(None, np.array([0.0, 0.0, 0.01, 0.0])) == PUSH_RIGHT  # pole leans right
    assert oracle.act(None, np.array([0.0, 0.0, -0.01, 0.0])) == PUSH_LEFT
    assert oracle.act(None, np.array([1.0, 0.0, -0.005, 0.0])) == PUSH_RIGHT  # 0.1 - 0.05 > 0
    assert oracle.act(None, np.zeros(4)) == PUSH_LEFT  # not > 0


def test_rule_refuses_other_observations():
    with pytest.raises(ValueError, match=r"expected a CartPole state of shape \(4,\), got shape \(3,\)"):
        CartPoleOracle().act(None, np.zeros(3))


@pytest.mark.parametrize("seed", range(5))
def test_expert_balances_to_the_200_step_cap(rollout, seed):
    result = rollout("cartpole", seed=seed)
    assert result.episode_return == 200.0
    assert result.truncated and not result.terminated


def test_paper_cap_and_controls():
    task = get_task("cartpole")
    assert task.max_episode_steps == 200
    assert dict(task.key_map) == {"left": PUSH_LEFT, "right": PUSH_RIGHT}
    assert task.noop_action is None
