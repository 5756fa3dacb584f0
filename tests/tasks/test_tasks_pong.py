"""Tests of the Pong task and its ball-predicting, paddle-modelling expert."""

import gymnasium as gym
import numpy as np
import pytest

from tasks import get_task
from tasks.pong import (
    BOTTOM_WALL,
    DOWN,
    NOOP,
    PADDLE_MAX,
    TOP_WALL,
    UP,
    PongOracle,
    _plan_outcomes,
    frames_to_meet,
    paddle_after,
    reflect,
)


def test_reflect_known_answers():
    assert reflect(100.0) == 100.0
    assert reflect(TOP_WALL - 5.0) == TOP_WALL + 5.0
    assert reflect(BOTTOM_WALL + 3.0) == BOTTOM_WALL - 3.0
    span = BOTTOM_WALL - TOP_WALL
    assert reflect(TOP_WALL + 2 * span + 7.0) == pytest.approx(TOP_WALL + 7.0)  # two bounces


def test_paddle_model_known_answers():
    # At rest the paddle stays; one decision of UP moves the hidden paddle 23 at once,
    # the drawn one only part of the way (it halves the gap every other frame).
    assert paddle_after(100.0, 100.0, (0,), 4) == (100.0, 100.0)
    drawn, hidden = paddle_after(109.0, 109.0, (-1,), 4)
    assert hidden == 86.0 and drawn == 98.0
    drawn, hidden = paddle_after(drawn, hidden, (0,), 12)
    assert hidden == 86.0 and 86.0 <= drawn <= 87.0
    assert paddle_after(200.0, 200.0, (1, 1), 8)[1] == PADDLE_MAX  # clamped at the bottom


@pytest.mark.parametrize("sticky", [0.0, 0.25])
def test_plan_outcome_probabilities_sum_to_one_per_plan(sticky):
    plans, index, weight, per_frame = _plan_outcomes(2, -1, 7, sticky)
    assert len(plans) == 9 and per_frame.shape == (len(weight), 7)
    np.testing.assert_allclose(np.bincount(index, weights=weight), np.ones(9))
    if sticky == 0.0:
        assert len(weight) == 9  # no delays without sticky actions
        assert per_frame[plans.index((1, 0))].tolist() == [1, 1, 1, 1, 0, 0, 0]


def test_oracle_must_be_reset_and_told_valid_actions():
    oracle = PongOracle()
    env = get_task("pong").make_env(seed=0)
    obs, _ = env.reset()
    with pytest.raises(RuntimeError, match="before reset"):
        oracle.act(env, obs)
    oracle.reset(env)
    assert oracle.act(env, obs) in (NOOP, UP, DOWN)
    with pytest.raises(ValueError, match="expected a Pong action in 0..5, got 7"):
        oracle.observe(7)
    with pytest.raises(ValueError, match="lookahead_steps"):
        PongOracle(lookahead_steps=9)


def test_oracle_refuses_another_frameskip():
    env = gym.make("ALE/Pong-v5", obs_type="ram", frameskip=2)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="models frameskip 4; the environment has 2"):
        PongOracle().reset(env)


def test_without_sticky_actions_the_expert_wins_and_the_game_ends(rollout):
    result = rollout("pong", seed=0, for_people=True)
    assert result.terminated  # no endless rally up to the cap
    assert result.episode_return >= 15


def test_expert_scores_above_15_with_sticky_actions(rollout):
    # About 5 s: two full games with the simulated runs' sticky actions (0.25).
    returns = [rollout("pong", seed=seed).episode_return for seed in range(2)]
    assert np.mean(returns) > 15, returns


def test_frames_to_meet_known_answers():
    assert frames_to_meet(180.0, 4.0) == 2  # ceil((188 - 180) / 4)
    assert frames_to_meet(188.0, 4.0) == 1  # at the paddle: at least one frame
    assert frames_to_meet(190.0, 4.0) is None  # passed the paddle
    assert frames_to_meet(100.0, -4.0) == 38.0  # (100 - 68) / 4 to the opponent, then 120 / 4 back
    assert frames_to_meet(100.0, 0.0) is None
