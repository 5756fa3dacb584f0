"""MuJoCo versions of the paper's real-robot tasks (Celemin & Kober, Sect. 4.1.3, Fig. 5).

Four gymnasium environments with rule-based experts, key and gamepad maps:

- `box_pushing` (`tasks.robot.box_pushing`): push a box beside a second box,
  same orientation, within 2 minutes; objective: success rate.
- `goalkeeper` (`tasks.robot.goalkeeper`): intercept a sliding puck on a line;
  objective: success rate.
- `pendulum_1d`, `pendulum_2d` (`tasks.robot.pendulum`): stop a ball swinging
  on a rope from the end effector; objective: minus the time to stop.

The robot arm is not modelled: the end effector is a servo-driven body on
slide joints (`tasks.robot.end_effector`), moved by discrete position changes
(`tasks.robot.moves`); goalkeeper and box pushing share the table and top view
of `tasks.robot.table_top`, and the experts share `tasks.robot.oracle`'s
`RobotOracle`. Views are drawn with numpy (`tasks.robot.canvas`), so
``render_mode="rgb_array"`` works headless without OpenGL.

The four tasks and their gymnasium ids are registered by `tasks/__init__.py`,
which calls `register_robot_tasks` (`tasks.robot.catalog`). This package does
not import MuJoCo: the environment and oracle classes below are loaded on
first use.
"""

from __future__ import annotations

import importlib
from typing import Any

from tasks.robot.catalog import (
    BOX_PUSHING,
    GOALKEEPER,
    GYM_IDS,
    PENDULUM_1D,
    PENDULUM_2D,
    ROBOT_TASKS,
    register_robot_tasks,
)
from tasks.robot.configs import (
    BoxPushingConfig,
    GoalkeeperConfig,
    Pendulum1DConfig,
    Pendulum2DConfig,
    RobotTaskConfig,
)
from tasks.robot.moves import LINE_MOVES, PLANE_MOVES, Moves

_LAZY_MODULES = {
    "BoxPushingEnv": "tasks.robot.box_pushing",
    "BoxPushingOracle": "tasks.robot.box_pushing",
    "GoalkeeperEnv": "tasks.robot.goalkeeper",
    "GoalkeeperOracle": "tasks.robot.goalkeeper",
    "PendulumStopping1DEnv": "tasks.robot.pendulum",
    "PendulumStopping2DEnv": "tasks.robot.pendulum",
    "PendulumOracle": "tasks.robot.pendulum",
    "EndEffectorEnv": "tasks.robot.end_effector",
    "TableTopEnv": "tasks.robot.table_top",
    "RobotOracle": "tasks.robot.oracle",
}


def __getattr__(name: str) -> Any:
    """Load the MuJoCo-side classes on first access (PEP 562)."""
    if name in _LAZY_MODULES:
        return getattr(importlib.import_module(_LAZY_MODULES[name]), name)
    raise AttributeError(f"module 'tasks.robot' has no attribute {name!r}")


__all__ = [
    "BOX_PUSHING",
    "GOALKEEPER",
    "GYM_IDS",
    "LINE_MOVES",
    "PENDULUM_1D",
    "PENDULUM_2D",
    "PLANE_MOVES",
    "ROBOT_TASKS",
    "BoxPushingConfig",
    "BoxPushingEnv",
    "BoxPushingOracle",
    "EndEffectorEnv",
    "GoalkeeperConfig",
    "GoalkeeperEnv",
    "GoalkeeperOracle",
    "Moves",
    "Pendulum1DConfig",
    "Pendulum2DConfig",
    "PendulumOracle",
    "PendulumStopping1DEnv",
    "PendulumStopping2DEnv",
    "RobotOracle",
    "RobotTaskConfig",
    "TableTopEnv",
    "register_robot_tasks",
]
