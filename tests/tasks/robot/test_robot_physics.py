"""Physics sanity of the MuJoCo robot tasks: pendulum period, a resting box, servo tracking."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from tasks.robot import (
    BoxPushingEnv,
    GoalkeeperEnv,
    PendulumStopping1DEnv,
    PendulumStopping2DEnv,
)
from tasks.robot.configs import GRAVITY


def _measured_period(env, axis: int, seconds: float) -> float:
    """Mean period of the ball's swing along `axis` (0 x, 1 y) from upward zero crossings."""
    pivot, ball = env.model.sensor("pivot_position").adr[0], env.model.sensor("ball_position").adr[0]
    dt = env.model.opt.timestep
    samples = []
    for _ in range(round(seconds / dt)):
        mujoco.mj_step(env.model, env.data)  # ctrl stays 0: the servo holds the end effector still
        samples.append(env.data.sensordata[ball + axis] - env.data.sensordata[pivot + axis])
    r = np.asarray(samples)
    up = np.nonzero((r[:-1] < 0) & (r[1:] >= 0))[0]
    crossings = (up + r[up] / (r[up] - r[up + 1])) * dt  # linear interpolation between samples
    assert len(crossings) >= 5, f"expected at least 5 swings, got {len(crossings)} crossings"
    return float(np.mean(np.diff(crossings)))


def test_pendulum_1d_small_swing_period_matches_simple_pendulum() -> None:
    env = PendulumStopping1DEnv(release_angle_range=(0.05, 0.05))
    env.reset(seed=0)
    period = _measured_period(env, axis=0, seconds=12.0)
    length = env.config.rope_length
    assert period == pytest.approx(2 * math.pi * math.sqrt(length / GRAVITY), rel=0.01)
    # The solid ball's correction (L + 2 r^2 / 5L) brings it within 0.2%.
    assert period == pytest.approx(env.config.small_swing_period, rel=0.002)


def test_pendulum_2d_small_swing_period_matches_simple_pendulum() -> None:
    env = PendulumStopping2DEnv(cone_angle_range=(0.05, 0.05), circular_speed_range=(0.0, 0.0))
    env.reset(seed=1)
    axis = int(np.argmax(np.abs(env.ball_position[:2])))
    period = _measured_period(env, axis=axis, seconds=12.0)
    length = env.config.rope_length
    assert period == pytest.approx(2 * math.pi * math.sqrt(length / GRAVITY), rel=0.01)


def test_pendulum_end_effector_held_still_while_the_ball_swings() -> None:
    env = PendulumStopping1DEnv()
    env.reset(seed=2)
    positions = []
    for _ in range(30):
        env.step(env.moves.stay)
        positions.append(env.end_effector_position[0])
    # The servo's reaction to the swinging ball (up to 110 degrees) stays sub-millimetre.
    assert np.max(np.abs(positions)) < 1e-3


def test_pendulum_1d_starts_above_the_end_effector_and_swings_freely() -> None:
    env = PendulumStopping1DEnv()
    env.reset(seed=3)
    assert env.ball_position[2] > env.config.height  # "placed higher than the end-effector"
    speeds = []
    for _ in range(100):
        _, _, terminated, _, info = env.step(env.moves.stay)
        assert not terminated
        speeds.append(info["swing_speed"])
    # Little loss in 10 s without control (decay time constant about 100 s).
    assert speeds[-1] > 0.85 * speeds[0] > 1.0


def test_pendulum_2d_circular_start_keeps_its_cone_angle() -> None:
    env = PendulumStopping2DEnv(circular_speed_range=(1.0, 1.0))
    env.reset(seed=4)
    radii = []
    for _ in range(20):
        env.step(env.moves.stay)
        radii.append(float(np.linalg.norm(env.ball_position[:2] - env.end_effector_position)))
    # A circle, not a planar swing (which would pass through r = 0); the pivot damping
    # shrinks it by about 1% per second.
    assert np.ptp(radii) < 0.03 * np.mean(radii)


def test_free_box_stays_put_on_the_table() -> None:
    env = BoxPushingEnv()
    env.reset(seed=5)
    start = env.box_pose
    for _ in range(50):
        env.step(env.moves.stay)
    end = env.box_pose
    assert math.hypot(end.x - start.x, end.y - start.y) < 1e-3
    assert abs(end.yaw - start.yaw) < math.radians(0.1)
    assert not env.is_off_table()


def test_pushing_moves_the_box() -> None:
    env = BoxPushingEnv(start_x_range=(0.3, 0.3), start_y_range=(0.0, 0.0), start_yaw_range=(0.0, 0.0))
    env.reset(seed=0)
    right = env.moves.index((1, 0))
    up = env.moves.index((0, 1))
    left = env.moves.index((-1, 0))
    for action in [right] * 25 + [up] * 15 + [left] * 20:  # go round to the box's right side, push left
        env.step(action)
    assert env.box_pose.x < 0.3 - 0.05


def test_end_effector_tracks_its_setpoint_and_stays_in_the_workspace() -> None:
    env = BoxPushingEnv()
    env.reset(seed=0)
    step = env.config.step_size
    env.step(env.moves.index((1, 1)))
    start = np.array(env.config.end_effector_start)
    np.testing.assert_allclose(env.setpoint, start + step)
    np.testing.assert_allclose(env.end_effector_position, start + step, atol=1e-3)
    for _ in range(50):
        env.step(env.moves.index((1, 0)))
    assert env.setpoint[0] == pytest.approx(env.workspace_high[0])
    assert env.end_effector_position[0] == pytest.approx(env.workspace_high[0], abs=1e-3)
    assert env.end_effector_velocity[0] == pytest.approx(0.0, abs=1e-3)


def _puck_from(x: float) -> tuple[float, dict]:
    """The last reward and info of a goalkeeper episode whose puck runs straight up at `x`, the paddle still."""
    env = GoalkeeperEnv(start_x_range=(x, x), aim_x_range=(x, x))
    env.reset(seed=0)
    for _ in range(env.config.max_episode_steps):
        _, reward, terminated, _, info = env.step(env.moves.stay)
        if terminated:
            break
    return reward, info


def test_goalkeeper_puck_aimed_at_the_paddle_is_intercepted_and_beside_it_scores() -> None:
    reward, info = _puck_from(0.0)
    assert info["is_success"] and info["intercepted"] and reward == 1.0
    reward, info = _puck_from(0.3)
    assert info["goal"] and not info["is_success"] and reward == 0.0
