"""Gymnasium API of the robot environments: checker, seeding, errors, rendering, outcomes."""

from __future__ import annotations

import math
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from tasks.robot import (
    GYM_IDS,
    BoxPushingEnv,
    GoalkeeperEnv,
    PendulumStopping1DEnv,
    PendulumStopping2DEnv,
)

ENV_CLASSES = [BoxPushingEnv, GoalkeeperEnv, PendulumStopping1DEnv, PendulumStopping2DEnv]


@pytest.mark.parametrize("env_id", sorted(GYM_IDS))
def test_env_checker_passes_without_warnings(env_id: str) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(gym.make(env_id, render_mode="rgb_array").unwrapped, skip_render_check=False)
        check_env(gym.make(env_id).unwrapped)


@pytest.mark.parametrize("env_class", ENV_CLASSES)
def test_spaces_match_the_documented_observation(env_class) -> None:
    env = env_class()
    assert env.action_space == gym.spaces.Discrete(len(env.moves.names))
    assert env.action_space.n <= 9
    assert env.observation_space.shape == (len(env.observation_names),)
    assert env.observation_space.dtype == np.float32
    observation, info = env.reset(seed=0)
    assert observation.dtype == np.float32 and observation in env.observation_space
    assert info["time"] == 0.0


def _rollout(env: gym.Env, seed: int, n_steps: int) -> np.ndarray:
    """Observations of a rollout with actions drawn from a generator seeded like the env."""
    rng = np.random.default_rng(seed)
    observations = [env.reset(seed=seed)[0]]
    for _ in range(n_steps):
        observation, _, terminated, truncated, _ = env.step(int(rng.integers(env.action_space.n)))
        observations.append(observation)
        if terminated or truncated:
            observations.append(env.reset()[0])
    return np.stack(observations)


@pytest.mark.parametrize("env_class", ENV_CLASSES)
def test_same_seed_same_trajectory_other_seed_other_start(env_class) -> None:
    first = _rollout(env_class(), seed=7, n_steps=60)
    second = _rollout(env_class(), seed=7, n_steps=60)
    np.testing.assert_array_equal(first, second)
    other = _rollout(env_class(), seed=8, n_steps=0)
    assert not np.array_equal(first[0], other[0])


@pytest.mark.parametrize("env_class", ENV_CLASSES)
def test_seeded_once_later_resets_draw_new_starts(env_class) -> None:
    env = env_class()
    first, _ = env.reset(seed=3)
    second, _ = env.reset()
    assert not np.array_equal(first, second)
    again = env_class()
    np.testing.assert_array_equal(again.reset(seed=3)[0], first)
    np.testing.assert_array_equal(again.reset()[0], second)


@pytest.mark.parametrize("env_class", ENV_CLASSES)
def test_rgb_array_render_is_headless_and_shaped(env_class) -> None:
    env = env_class(render_mode="rgb_array")
    env.reset(seed=0)
    env.step(0)
    frame = env.render()
    assert frame.shape == (400, 400, 3) and frame.dtype == np.uint8
    assert len(np.unique(frame.reshape(-1, 3), axis=0)) >= 4  # background, table or rail, bodies
    before = env.data.qpos.copy()
    env.render()
    np.testing.assert_array_equal(env.data.qpos, before)  # drawing changes nothing

    small = env_class(render_mode="rgb_array", render_size=(320, 240))
    small.reset(seed=0)
    assert small.render().shape == (240, 320, 3)


def test_render_without_a_render_mode_warns_and_returns_none() -> None:
    env = GoalkeeperEnv()
    env.reset(seed=0)
    with pytest.warns(UserWarning, match="render_mode"):
        assert env.render() is None


def test_unknown_render_mode_is_refused() -> None:
    with pytest.raises(ValueError, match="render_mode"):
        GoalkeeperEnv(render_mode="human")


@pytest.mark.parametrize("action", [-1, 3, 1.5, "left", True])
def test_invalid_actions_are_refused_with_the_valid_range(action) -> None:
    env = PendulumStopping1DEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"0\.\.2"):
        env.step(action)


def test_numpy_integer_actions_are_accepted() -> None:
    env = PendulumStopping2DEnv()
    env.reset(seed=0)
    env.step(np.int64(8))


def test_step_before_reset_and_after_the_end_is_refused() -> None:
    env = GoalkeeperEnv()
    with pytest.raises(RuntimeError, match="reset"):
        env.step(0)
    env.reset(seed=0)
    terminated = truncated = False
    while not (terminated or truncated):
        _, _, terminated, truncated, _ = env.step(0)
    with pytest.raises(RuntimeError, match="reset"):
        env.step(0)


def test_unknown_config_field_names_the_valid_ones() -> None:
    with pytest.raises(TypeError, match="rope_length"):
        PendulumStopping1DEnv(rope_lenght=0.4)


def test_box_at_the_target_pose_turned_half_way_round_is_a_success() -> None:
    from tasks.robot import BoxPushingConfig

    tx, ty = BoxPushingConfig().target_position
    env = BoxPushingEnv(
        start_x_range=(tx + 0.01, tx + 0.01),
        start_y_range=(ty, ty),
        start_yaw_range=(math.pi - 0.05, math.pi - 0.05),  # same pose as yaw -0.05: a plain box
    )
    env.reset(seed=0)
    _, reward, terminated, truncated, info = env.step(env.moves.stay)
    assert terminated and not truncated and info["is_success"] and reward == 1.0


def test_box_pushing_truncates_after_two_minutes_as_a_failure() -> None:
    env = gym.make("icreate/BoxPushing-v0", episode_seconds=1.0)
    env.reset(seed=0)
    for _ in range(9):
        assert env.step(0)[3] is False
    _, reward, terminated, truncated, info = env.step(0)
    assert truncated and not terminated and info["is_success"] is False and reward == 0.0
    assert gym.make("icreate/BoxPushing-v0").unwrapped.config.max_episode_steps == 1200


def test_pendulum_at_rest_is_stopped_at_once_and_the_return_is_minus_the_time() -> None:
    env = PendulumStopping1DEnv(release_angle_range=(0.01, 0.01))
    env.reset(seed=0)
    _, reward, terminated, _, info = env.step(env.moves.stay)
    assert terminated and info["is_success"]
    assert reward == pytest.approx(-0.1)
    assert info["swing_speed"] < env.config.stop_speed


def test_pendulum_swing_keeps_going_without_control_until_truncation() -> None:
    env = PendulumStopping2DEnv()
    env.reset(seed=0)
    total, steps = 0.0, 0
    while True:
        _, reward, terminated, truncated, _ = env.step(env.moves.stay)
        total += reward
        steps += 1
        if terminated or truncated:
            break
    assert truncated and not terminated
    assert steps == env.config.max_episode_steps
    assert total == pytest.approx(-env.config.episode_seconds)


def test_box_pushed_off_the_table_ends_the_episode_as_a_failure() -> None:
    env = BoxPushingEnv(
        start_x_range=(0.6, 0.6), start_y_range=(0.0, 0.0), start_yaw_range=(0.0, 0.0), end_effector_start=(0.45, 0.0)
    )
    env.reset(seed=0)
    right = env.moves.index((1, 0))
    for _ in range(30):
        _, reward, terminated, _, info = env.step(right)
        if terminated:
            break
    assert terminated and info["off_table"] and not info["is_success"] and reward == 0.0


@pytest.mark.parametrize("env_class", ENV_CLASSES)
def test_every_step_reports_the_objective_so_far(env_class) -> None:
    env = env_class()
    env.reset(seed=0)
    _, _, _, _, info = env.step(0)
    assert info["is_success"] is False and info["time"] == pytest.approx(0.1)
