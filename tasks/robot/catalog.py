"""The four MuJoCo robot tasks as `tasks.Task` entries, and their registration.

Paper Sect. 4.1.3 / Fig. 5 / Fig. 7: box pushing, goalkeeper, pendulum stopping
1D and 2D, taught on a KUKA iiwa 7 with a gamepad. Here each task is a
gymnasium environment of this package (registered under the ids in `GYM_IDS`,
entry points given as strings so MuJoCo is imported only when an environment
is made) with its rule-based expert, keys and gamepad controls.

Settings and why:

- Decisions at 10 Hz for people, as the project's other tasks (the authors'
  code waited 0.1 s between steps); the simulated clock per decision is the
  same 0.1 s of simulated time.
- Episode caps: box pushing 2 min (the paper's limit), goalkeeper 6 s (the
  slowest puck arrives in under 3 s), pendulums 20 s (the experts stop every
  start in under 8 s).
- Actions: 3 moves along one axis (goalkeeper, pendulum 1D) or the 9 planar
  moves (box pushing, pendulum 2D); "no key" means stay.
- Simulated teacher defaults: the paper gives none for these tasks (a person
  taught them); feedback on 30% of the steps as for cartpole, over 30-40
  episodes (more for the short goalkeeper episodes and the two-axis pendulum).
  These are starting points for the simulated-teacher experiments, not tuned.

Controls. Keys (pygame names): arrows move; space (and "down" on one-axis
tasks) is stay; on planar tasks q / e / z / c are the diagonals up-left /
up-right / down-left / down-right, and the numeric keypad ("[1]".."[9]", "[5]"
stay) gives all nine. Gamepad: the d-pad (with its diagonals "dpad_up_left"
etc. on planar tasks), the left stick ("axis0-/+" left/right, "axis1-/+" up/down,
pygame's sign) and "button_x" for stay.
"""

from __future__ import annotations

from collections.abc import Mapping

import gymnasium as gym

from tasks.base import Oracle, Task
from tasks.registry import TASKS, register_task
from tasks.robot.configs import (
    BoxPushingConfig,
    GoalkeeperConfig,
    Pendulum1DConfig,
    Pendulum2DConfig,
)
from tasks.robot.moves import LINE_MOVES, PLANE_MOVES, Moves

GYM_IDS: Mapping[str, str] = {
    "icreate/BoxPushing-v0": "tasks.robot.box_pushing:BoxPushingEnv",
    "icreate/Goalkeeper-v0": "tasks.robot.goalkeeper:GoalkeeperEnv",
    "icreate/PendulumStopping1D-v0": "tasks.robot.pendulum:PendulumStopping1DEnv",
    "icreate/PendulumStopping2D-v0": "tasks.robot.pendulum:PendulumStopping2DEnv",
}
"""Gymnasium id -> entry point of each robot environment."""


def make_box_pushing_oracle() -> Oracle:
    """A new box pushing expert (imports MuJoCo-side code only when called)."""
    from tasks.robot.box_pushing import BoxPushingOracle

    return BoxPushingOracle()


def make_goalkeeper_oracle() -> Oracle:
    """A new goalkeeper expert."""
    from tasks.robot.goalkeeper import GoalkeeperOracle

    return GoalkeeperOracle()


def make_pendulum_oracle() -> Oracle:
    """A new pendulum stopping expert (the same rule serves 1D and 2D)."""
    from tasks.robot.pendulum import PendulumOracle

    return PendulumOracle()


def _line_key_map(moves: Moves) -> dict[str, int]:
    left, right, stay = moves.index((-1,)), moves.index((1,)), moves.stay
    return {
        "left": left,
        "right": right,
        "down": stay,
        "space": stay,
        "[4]": left,
        "[6]": right,
        "[5]": stay,
    }


def _line_gamepad_map(moves: Moves) -> dict[str, int]:
    left, right, stay = moves.index((-1,)), moves.index((1,)), moves.stay
    return {
        "dpad_left": left,
        "dpad_right": right,
        "dpad_down": stay,
        "axis0-": left,
        "axis0+": right,
        "button_x": stay,
    }


def _plane_key_map(moves: Moves) -> dict[str, int]:
    keypad = {
        "[1]": (-1, -1),
        "[2]": (0, -1),
        "[3]": (1, -1),
        "[4]": (-1, 0),
        "[5]": (0, 0),
        "[6]": (1, 0),
        "[7]": (-1, 1),
        "[8]": (0, 1),
        "[9]": (1, 1),
    }
    named = {
        "left": (-1, 0),
        "right": (1, 0),
        "up": (0, 1),
        "down": (0, -1),
        "space": (0, 0),
        "q": (-1, 1),
        "e": (1, 1),
        "z": (-1, -1),
        "c": (1, -1),
    }
    return {key: moves.index(direction) for key, direction in {**named, **keypad}.items()}


def _plane_gamepad_map(moves: Moves) -> dict[str, int]:
    controls = {
        "dpad_left": (-1, 0),
        "dpad_right": (1, 0),
        "dpad_up": (0, 1),
        "dpad_down": (0, -1),
        "dpad_up_left": (-1, 1),
        "dpad_up_right": (1, 1),
        "dpad_down_left": (-1, -1),
        "dpad_down_right": (1, -1),
        "axis0-": (-1, 0),
        "axis0+": (1, 0),
        "axis1-": (0, 1),
        "axis1+": (0, -1),
        "button_x": (0, 0),
    }
    return {control: moves.index(direction) for control, direction in controls.items()}


_BOX = BoxPushingConfig()
_GOALKEEPER = GoalkeeperConfig()
_PENDULUM_1D = Pendulum1DConfig()
_PENDULUM_2D = Pendulum2DConfig()

BOX_PUSHING = Task(
    name="box_pushing",
    env_id="icreate/BoxPushing-v0",
    observation_kind="state",
    action_names=PLANE_MOVES.names,
    key_map=_plane_key_map(PLANE_MOVES),
    gamepad_map=_plane_gamepad_map(PLANE_MOVES),
    noop_action=PLANE_MOVES.stay,
    decision_rate_hz=_BOX.decision_rate_hz,
    max_episode_steps=_BOX.max_episode_steps,
    oracle_factory=make_box_pushing_oracle,
    feedback_rate=0.3,
    feedback_episodes=30,
    description=(
        "Push the orange box next to the grey box so that it sits in the green outline, "
        "lined up the same way (2 minutes at most)."
    ),
    instructions=(
        "The blue finger moves where you point it: arrows, q/e/z/c for diagonals, space to stay. "
        "Push on a side of the box to slide it; push near a corner to turn it. "
        "Reward (R) good moves, punish (F) bad ones."
    ),
)

GOALKEEPER = Task(
    name="goalkeeper",
    env_id="icreate/Goalkeeper-v0",
    observation_kind="state",
    action_names=LINE_MOVES.names,
    key_map=_line_key_map(LINE_MOVES),
    gamepad_map=_line_gamepad_map(LINE_MOVES),
    noop_action=LINE_MOVES.stay,
    decision_rate_hz=_GOALKEEPER.decision_rate_hz,
    max_episode_steps=_GOALKEEPER.max_episode_steps,
    oracle_factory=make_goalkeeper_oracle,
    feedback_rate=0.3,
    feedback_episodes=40,
    description=("Stop the green puck with the blue paddle before it crosses the red goal line."),
    instructions=(
        "LEFT and RIGHT move the paddle along the line; space or DOWN keeps it still. "
        "Reward (R) good moves, punish (F) bad ones."
    ),
)

PENDULUM_1D = Task(
    name="pendulum_1d",
    env_id="icreate/PendulumStopping1D-v0",
    observation_kind="state",
    action_names=LINE_MOVES.names,
    key_map=_line_key_map(LINE_MOVES),
    gamepad_map=_line_gamepad_map(LINE_MOVES),
    noop_action=LINE_MOVES.stay,
    decision_rate_hz=_PENDULUM_1D.decision_rate_hz,
    max_episode_steps=_PENDULUM_1D.max_episode_steps,
    oracle_factory=make_pendulum_oracle,
    feedback_rate=0.3,
    feedback_episodes=30,
    description=(
        "Stop the ball swinging on its rope as fast as you can by moving the hand it hangs from "
        f"({_PENDULUM_1D.episode_seconds:g} seconds at most)."
    ),
    instructions=(
        "LEFT and RIGHT move the hand; space or DOWN keeps it still. Moving towards the side "
        "where the ball is calms the swing. The bar turns green when the swing is stopped. "
        "Reward (R) good moves, punish (F) bad ones."
    ),
)

PENDULUM_2D = Task(
    name="pendulum_2d",
    env_id="icreate/PendulumStopping2D-v0",
    observation_kind="state",
    action_names=PLANE_MOVES.names,
    key_map=_plane_key_map(PLANE_MOVES),
    gamepad_map=_plane_gamepad_map(PLANE_MOVES),
    noop_action=PLANE_MOVES.stay,
    decision_rate_hz=_PENDULUM_2D.decision_rate_hz,
    max_episode_steps=_PENDULUM_2D.max_episode_steps,
    oracle_factory=make_pendulum_oracle,
    feedback_rate=0.3,
    feedback_episodes=40,
    description=(
        "Seen from above, the ball circles under the hand it hangs from: stop it as fast as you can "
        f"({_PENDULUM_2D.episode_seconds:g} seconds at most)."
    ),
    instructions=(
        "Arrows move the hand, q/e/z/c diagonally, space keeps it still. Moving towards the side "
        "where the ball is calms the swing. The bar turns green when the swing is stopped. "
        "Reward (R) good moves, punish (F) bad ones."
    ),
)

ROBOT_TASKS: tuple[Task, ...] = (BOX_PUSHING, GOALKEEPER, PENDULUM_1D, PENDULUM_2D)
"""The robot tasks in the paper's order (Fig. 5)."""


def register_gym_environments() -> None:
    """Register the robot environments with gymnasium (ids already present are left alone)."""
    for env_id, entry_point in GYM_IDS.items():
        if env_id not in gym.registry:
            gym.register(id=env_id, entry_point=entry_point)


def register_robot_tasks() -> None:
    """Register the gymnasium ids and the four tasks; calling it again changes nothing.

    A different task already registered under one of the names raises
    `tasks.DuplicateTaskError`.
    """
    register_gym_environments()
    for task in ROBOT_TASKS:
        if TASKS.get(task.name) is not task:
            register_task(task)
