"""Validation and derived values of the robot tasks' frozen configs, and the pure helpers."""

from __future__ import annotations

import dataclasses
import math

import pytest

from tasks.robot.configs import (
    BoxPushingConfig,
    GoalkeeperConfig,
    Pendulum1DConfig,
    Pendulum2DConfig,
    RobotTaskConfig,
    build_config,
    wrap_half_turn,
)
from tasks.robot.pendulum import swing_speed


def test_derived_values() -> None:
    config = RobotTaskConfig(decision_rate_hz=10.0, timestep=0.002, episode_seconds=6.0)
    assert config.frame_skip == 50
    assert config.max_episode_steps == 60
    assert config.decision_seconds == pytest.approx(0.1)
    assert config.max_speed == pytest.approx(0.3)
    assert config.servo_kp == pytest.approx(3200.0) and config.servo_kv == pytest.approx(160.0)
    assert BoxPushingConfig().target_position == pytest.approx((-0.28, 0.0))
    pendulum = Pendulum1DConfig()
    assert pendulum.small_swing_period == pytest.approx(2 * math.pi * math.sqrt(0.50072 / 9.81))


def test_configs_are_frozen_and_hashable() -> None:
    config = BoxPushingConfig(start_x_range=[0.1, 0.2])  # a list, as from JSON
    assert config.start_x_range == (0.1, 0.2)
    hash(config)
    with pytest.raises(dataclasses.FrozenInstanceError):
        config.step_size = 0.1  # type: ignore[misc]


@pytest.mark.parametrize(
    ("config_type", "fields", "message"),
    [
        (RobotTaskConfig, {"timestep": 0.003}, "integer"),
        (RobotTaskConfig, {"step_size": -0.01}, r"RobotTaskConfig\.step_size must be > 0, got -0\.01"),
        (RobotTaskConfig, {"decision_rate_hz": True}, "decision_rate_hz must be > 0, got True"),
        (Pendulum1DConfig, {"pivot_damping": float("inf")}, r"pivot_damping must lie in \[0, inf\), got inf"),
        (Pendulum1DConfig, {"release_angle_range": (2.0, 1.0)}, "low <= high"),
        (Pendulum1DConfig, {"ball_radius": 0.6}, "ball_radius < rope_length"),
        (Pendulum2DConfig, {"cone_angle_range": (0.2, 2.0)}, "cone_angle_range"),
        (GoalkeeperConfig, {"line_y": -0.5}, "start_y < line_y"),
        (GoalkeeperConfig, {"speed_range": (0.0, 0.5)}, "speed_range"),
        (BoxPushingConfig, {"box_half_size": (0.1, 0.1)}, "3 finite positive"),
        (BoxPushingConfig, {"reference_position": (2.0, 0.0)}, "on the table"),
        (BoxPushingConfig, {"table_half_size": (0.7, -0.4)}, "table_half_size: expected 2 finite positive"),
    ],
)
def test_invalid_settings_say_what_was_expected(config_type, fields, message) -> None:
    with pytest.raises(ValueError, match=message):
        config_type(**fields)


def test_build_config_merges_overrides_and_names_valid_fields() -> None:
    base = GoalkeeperConfig(speed_range=(0.4, 0.4))
    merged = build_config(GoalkeeperConfig, base, {"line_y": 0.4})
    assert merged.speed_range == (0.4, 0.4) and merged.line_y == 0.4
    with pytest.raises(TypeError, match="speed_range"):
        build_config(GoalkeeperConfig, None, {"speed": 1.0})
    with pytest.raises(TypeError, match="GoalkeeperConfig"):
        build_config(GoalkeeperConfig, BoxPushingConfig(), {})


@pytest.mark.parametrize(
    ("angle", "expected"),
    [(0.0, 0.0), (0.3, 0.3), (math.pi, 0.0), (math.pi - 0.1, -0.1), (-math.pi / 2 - 0.1, math.pi / 2 - 0.1)],
)
def test_wrap_half_turn(angle: float, expected: float) -> None:
    assert wrap_half_turn(angle) == pytest.approx(expected)


def test_swing_speed_from_energy() -> None:
    import numpy as np

    length = 0.5
    at_bottom = swing_speed(np.array([0.0, 0.0, -length]), np.array([1.2, 0.0, 0.0]), length)
    assert at_bottom == pytest.approx(1.2)
    # At a turning point 60 degrees out the ball is still, yet the swing speed is sqrt(2 g h).
    angle = math.radians(60)
    turning = swing_speed(np.array([length * math.sin(angle), 0.0, -length * math.cos(angle)]), np.zeros(3), length)
    assert turning == pytest.approx(math.sqrt(2 * 9.81 * length * (1 - math.cos(angle))))
