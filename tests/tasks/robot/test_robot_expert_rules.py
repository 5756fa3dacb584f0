"""Known answers of the experts' building blocks: path planning round the boxes, the pendulum rule, binding."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from tasks.robot import (
    BoxPushingOracle,
    GoalkeeperEnv,
    GoalkeeperOracle,
    PendulumOracle,
    PendulumStopping1DEnv,
    PendulumStopping2DEnv,
)
from tasks.robot.box_pushing import Rectangle, shortest_path_waypoint
from tasks.robot.pendulum import pendulum_observation_names, pendulum_observation_units

SQUARE = Rectangle(np.zeros(2), np.array([1.0, 1.0]), 0.0)


def test_segment_blocking() -> None:
    assert SQUARE.blocks(np.array([-2.0, 0.0]), np.array([2.0, 0.0]))
    assert not SQUARE.blocks(np.array([-2.0, 1.5]), np.array([2.0, 1.5]))
    assert not SQUARE.blocks(np.array([-2.0, 0.0]), np.array([-1.5, 0.0]))  # stops short
    turned = Rectangle(np.zeros(2), np.array([1.0, 0.1]), math.pi / 2)  # a vertical bar
    assert turned.blocks(np.array([-2.0, 0.5]), np.array([2.0, 0.5]))
    assert not turned.blocks(np.array([-2.0, 1.5]), np.array([2.0, 1.5]))


def test_escape_point_leaves_through_the_nearest_side() -> None:
    np.testing.assert_allclose(SQUARE.escape_point(np.array([0.9, 0.2]), 0.1), [1.1, 0.2])
    np.testing.assert_allclose(SQUARE.escape_point(np.array([0.1, -0.8]), 0.1), [0.1, -1.1])


def test_shortest_path_goes_straight_when_clear_and_round_the_corner_when_not() -> None:
    start, goal = np.array([-2.0, 0.0]), np.array([-2.0, 3.0])
    np.testing.assert_allclose(shortest_path_waypoint(start, goal, [SQUARE], 0.2, 0.01), goal)
    behind = np.array([2.0, 0.0])
    waypoint = shortest_path_waypoint(start, behind, [SQUARE], 0.2, 0.01)
    assert abs(waypoint[0]) == pytest.approx(1.2) and abs(waypoint[1]) == pytest.approx(1.2)
    assert waypoint[0] < 0  # the near corner first
    inside = shortest_path_waypoint(np.array([0.5, 0.95]), behind, [SQUARE], 0.2, 0.01)
    np.testing.assert_allclose(inside, [0.5, 1.2])


def _oracle_action_for(angle: float, angular_velocity: float) -> str:
    env = PendulumStopping1DEnv(release_angle_range=(0.3, 0.3))
    env.reset(seed=0)
    env.data.qpos[env.model.joint("swing").qposadr[0]] = angle
    env.data.qvel[env.model.joint("swing").dofadr[0]] = angular_velocity
    mujoco.mj_forward(env.model, env.data)
    oracle = PendulumOracle()
    oracle.reset(env)
    return env.moves.names[oracle.act(env, env._observation())]


def test_pendulum_rule_moves_towards_the_ball_and_rests_when_it_hangs_still() -> None:
    # A positive hinge angle swings the ball to -x (left).
    assert _oracle_action_for(0.5, 0.0) == "left"
    assert _oracle_action_for(-0.5, 0.0) == "right"
    assert _oracle_action_for(0.0, 0.0) == "stay"


@pytest.mark.parametrize(
    ("oracle_type", "expected"),
    [(BoxPushingOracle, "BoxPushingEnv"), (GoalkeeperOracle, "GoalkeeperEnv")],
)
def test_an_expert_refuses_another_tasks_environment(oracle_type, expected: str) -> None:
    env = PendulumStopping1DEnv()
    with pytest.raises(TypeError, match=f"expected a {expected}, got PendulumStopping1DEnv"):
        oracle_type().reset(env)
    with pytest.raises(TypeError, match="expected a PendulumStoppingEnv, got GoalkeeperEnv"):
        PendulumOracle().reset(GoalkeeperEnv())


def test_an_expert_checks_the_observation_shape_of_its_task() -> None:
    env = GoalkeeperEnv()
    observation, _ = env.reset(seed=0)
    oracle = GoalkeeperOracle()
    assert 0 <= oracle.act(env, observation) < 3  # binds to the new environment on first use
    with pytest.raises(ValueError, match=r"expected a GoalkeeperEnv observation of shape \(6,\), got shape \(5,\)"):
        oracle.act(env, observation[:5])


def test_pendulum_observation_layout_follows_the_moved_axes() -> None:
    assert pendulum_observation_names(("x",)) == ("ee_x", "ball_x", "ball_z", "ee_vx", "ball_vx", "ball_vz")
    assert PendulumStopping2DEnv.observation_names[:5] == ("ee_x", "ee_y", "ball_x", "ball_y", "ball_z")
    assert pendulum_observation_units(("x", "y")) == ("m",) * 5 + ("m/s",) * 5
