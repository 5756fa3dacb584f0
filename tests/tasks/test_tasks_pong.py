"""Tests of the Pong tasks: `pong` with its ball-predicting, paddle-modelling expert, and `pong_decoded`."""

import gymnasium as gym
import numpy as np
import pytest

from tasks import get_task
from tasks.atari import ram
from tasks.pong import (
    BOTTOM_WALL,
    DOWN,
    HOME,
    NOOP,
    PADDLE_MAX,
    PONG,
    PONG_DECODED,
    TOP_WALL,
    UP,
    PongMarkovOracle,
    PongOracle,
    _plan_outcomes,
    decoded_observation,
    frames_to_meet,
    markov_action,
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


def test_decoded_observation_known_answers():
    frame = np.zeros(128, np.uint8)
    frame[[51, 50, 49, 54]] = (192, 64, 128, 0)  # player y, opponent y, ball x, ball y
    frame[56], frame[58] = 2, 252  # vy +2, and 252 read as int8 is -4 (minus vx: the ball moves right)
    expected = np.array([1.0, -1.0, 0.0, -2.0, 0.5, -1.0], np.float32)
    decoded = decoded_observation(frame)
    assert decoded.dtype == np.float32
    np.testing.assert_array_equal(decoded, expected)
    np.testing.assert_array_equal(decoded_observation(np.stack([frame, frame])), np.stack([expected, expected]))
    with pytest.raises(ValueError, match=r"expected 128 RAM bytes \(uint8\).*got shape \(6,\)"):
        decoded_observation(np.zeros(6, np.uint8))
    with pytest.raises(ValueError, match="of float64"):
        decoded_observation(np.zeros(128))


def test_markov_rule_known_answers():
    # Ball at x 180 coming right at 4 per frame meets the paddle in 2 frames at y 100 + 2 * 3 = 106;
    # the paddle's top should then be at 106 - 6.5 = 99.5.
    assert markov_action(99.5, 180.0, 100.0, 3.0, 4.0, dead_band=8.0) == NOOP
    assert markov_action(120.0, 180.0, 100.0, 3.0, 4.0, dead_band=8.0) == UP  # 99.5 < 120 - 8
    assert markov_action(80.0, 180.0, 100.0, 3.0, 4.0, dead_band=8.0) == DOWN  # 99.5 > 80 + 8
    assert markov_action(HOME, 50.0, 0.0, 0.0, 0.0, dead_band=8.0) == NOOP  # no ball: wait at home
    assert markov_action(HOME + 20.0, 190.0, 100.0, 3.0, 4.0, dead_band=8.0) == UP  # passed: back home
    # From y 47 going up 3 per frame, in 2 frames the ball bounces off the top wall (45) to 49: top at 42.5.
    assert markov_action(42.5, 180.0, TOP_WALL + 2.0, -3.0, 4.0, dead_band=0.0) == NOOP
    assert markov_action(42.0, 180.0, TOP_WALL + 2.0, -3.0, 4.0, dead_band=0.0) == DOWN


def test_pong_decoded_is_pong_with_another_observation_and_expert():
    env = PONG_DECODED.make_env(seed=3)
    observation, _ = env.reset()
    oracle = PONG_DECODED.make_oracle()
    assert isinstance(oracle, PongMarkovOracle)
    oracle.reset(env)
    for _ in range(300):
        np.testing.assert_array_equal(observation, decoded_observation(ram(env)))
        assert env.observation_space.contains(observation)
        action = oracle.act(env, observation)
        oracle.observe(action)
        observation, *_ = env.step(action)
    env.close()
    for name in ("env_id", "env_kwargs", "people_env_kwargs", "action_names", "key_map", "max_episode_steps"):
        assert getattr(PONG_DECODED, name) == getattr(PONG, name)
    with pytest.raises(ValueError, match="expected a Pong action in 0..5, got 6"):
        oracle.observe(6)
    with pytest.raises(ValueError, match="dead_band of 0 or more"):
        PongMarkovOracle(dead_band=-1.0)


def test_markov_expert_wins_with_sticky_actions(rollout):
    # About 5 s: one full game with the simulated runs' sticky actions (0.25).
    assert rollout("pong_decoded", seed=0).episode_return > 0
