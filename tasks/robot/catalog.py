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

Inconsistency regions (Sect. 3.2.2: where a regional simulated teacher errs more often), one
scalar a person sees per task, thresholded by `bench/inconsistency_regions.py` so that 25% of
the states the task's expert visits lie inside: box pushing, the box close to its target
(the distance at or below the 25th percentile: the fine last pushes); goalkeeper, the puck
close to the goal line (object_y at or above the 75th percentile); the pendulums, the ball
swinging fast (its horizontal speed at or above the 75th percentile). The short episodes of
goalkeeper and the pendulums are measured over 100 episodes, box pushing over 20.

Controls. Keys (pygame names): arrows move; space (and "down" on one-axis
tasks) is stay; on planar tasks q / e / z / c are the diagonals up-left /
up-right / down-left / down-right, and the numeric keypad ("[1]".."[9]", "[5]"
stay) gives all nine. Gamepad: the d-pad (with its diagonals "dpad_up_left"
etc. on planar tasks), the left stick ("axis0-/+" left/right, "axis1-/+" up/down,
pygame's sign) and "button_x" for stay.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from typing import Any

import gymnasium as gym

from tasks.base import Oracle, StateRegion, Task
from tasks.registry import TASKS, register_task
from tasks.robot.configs import (
    BoxPushingConfig,
    GoalkeeperConfig,
    Pendulum1DConfig,
    Pendulum2DConfig,
    RobotTaskConfig,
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


def observation_entry(env: gym.Env, observation: Any, name: str) -> float:
    """The entry ``name`` of a robot task's observation (by the environment's ``observation_names``)."""
    return float(observation[env.unwrapped.observation_names.index(name)])


def box_target_distance(env: gym.Env, observation: Any) -> float:
    """How far the box's centre is from the target's (m), from the observed box_x and box_y."""
    target_x, target_y = env.unwrapped.config.target_position
    box_x, box_y = observation_entry(env, observation, "box_x"), observation_entry(env, observation, "box_y")
    return math.hypot(box_x - target_x, box_y - target_y)


def puck_y(env: gym.Env, observation: Any) -> float:
    """The puck's y (m); the goal line is at GoalkeeperConfig.line_y (0.45), the start at -0.45."""
    return observation_entry(env, observation, "object_y")


def ball_horizontal_speed(env: gym.Env, observation: Any) -> float:
    """The ball's horizontal speed in the world frame (m/s): |ball_vx| in 1D, |(ball_vx, ball_vy)| in 2D."""
    names = env.unwrapped.observation_names
    velocity = [float(observation[names.index(n)]) for n in ("ball_vx", "ball_vy") if n in names]
    return math.hypot(*velocity)


BOX_NEAR_TARGET_THRESHOLD = 0.1469
"""Metres at the 25th percentile of the expert's visited states; measured by bench/inconsistency_regions.py
(20 episodes, seeds 0-19, 2,215 states): 25.0% of them inside."""
PUCK_NEAR_LINE_THRESHOLD = 0.1800
"""object_y (m) at the 75th percentile; measured by bench/inconsistency_regions.py (100 episodes, seeds 0-99,
2,155 states): 25.0% of them inside."""
FAST_BALL_1D_THRESHOLD = 1.148
"""|ball_vx| (m/s) at the 75th percentile; measured by bench/inconsistency_regions.py (100 episodes,
seeds 0-99, 5,472 states): 25.0% of them inside."""
FAST_BALL_2D_THRESHOLD = 0.6508
"""|(ball_vx, ball_vy)| (m/s) at the 75th percentile; measured by bench/inconsistency_regions.py
(100 episodes, seeds 0-99, 2,521 states): 25.0% of them inside."""

BOX_NEAR_TARGET = StateRegion(
    "box_near_target",
    "the box is close to its target outline",
    box_target_distance,
    BOX_NEAR_TARGET_THRESHOLD,
    above=False,
    share=0.25,
)
PUCK_NEAR_LINE = StateRegion(
    "puck_near_line", "the puck is close to the goal line", puck_y, PUCK_NEAR_LINE_THRESHOLD, above=True, share=0.25
)
FAST_BALL_1D = StateRegion(
    "fast_ball", "the ball swings fast", ball_horizontal_speed, FAST_BALL_1D_THRESHOLD, above=True, share=0.25
)
FAST_BALL_2D = StateRegion(
    "fast_ball", "the ball swings fast", ball_horizontal_speed, FAST_BALL_2D_THRESHOLD, above=True, share=0.25
)


Direction = tuple[int, ...]

_LINE_KEYS: Mapping[str, Direction] = {
    "left": (-1,),
    "right": (1,),
    "down": (0,),
    "space": (0,),
    "[4]": (-1,),
    "[6]": (1,),
    "[5]": (0,),
}
"""Key -> move direction on the one-axis tasks (goalkeeper, pendulum 1D)."""

_LINE_GAMEPAD: Mapping[str, Direction] = {
    "dpad_left": (-1,),
    "dpad_right": (1,),
    "dpad_down": (0,),
    "axis0-": (-1,),
    "axis0+": (1,),
    "button_x": (0,),
}
"""Gamepad control -> move direction on the one-axis tasks."""

_PLANE_KEYS: Mapping[str, Direction] = {
    "left": (-1, 0),
    "right": (1, 0),
    "up": (0, 1),
    "down": (0, -1),
    "space": (0, 0),
    "q": (-1, 1),
    "e": (1, 1),
    "z": (-1, -1),
    "c": (1, -1),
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
"""Key -> move direction on the planar tasks (box pushing, pendulum 2D): named keys, then the keypad."""

_PLANE_GAMEPAD: Mapping[str, Direction] = {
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
"""Gamepad control -> move direction on the planar tasks (pygame's stick sign: axis1- is up)."""

_CONTROLS_BY_AXES: Mapping[int, tuple[Mapping[str, Direction], Mapping[str, Direction]]] = {
    1: (_LINE_KEYS, _LINE_GAMEPAD),
    2: (_PLANE_KEYS, _PLANE_GAMEPAD),
}
"""Number of end-effector axes -> (keys, gamepad controls) of the tasks that move along them."""


def control_map(moves: Moves, controls: Mapping[str, Direction]) -> dict[str, int]:
    """Control name -> the index of the move in `moves` that the control's direction names."""
    return {control: moves.index(direction) for control, direction in controls.items()}


def _robot_task(
    name: str,
    env_id: str,
    moves: Moves,
    config: RobotTaskConfig,
    oracle_factory: Callable[[], Oracle],
    feedback_episodes: int,
    description: str,
    instructions: str,
    inconsistency_region: StateRegion,
) -> Task:
    """A robot task acting by `moves`: its controls follow from the moves' axes, its rate and cap from `config`.

    Every robot task observes the state, has "stay" as its no-key action and gives feedback on 30% of the steps.
    """
    keys, gamepad = _CONTROLS_BY_AXES[moves.n_axes]
    return Task(
        name=name,
        env_id=env_id,
        observation_kind="state",
        action_names=moves.names,
        key_map=control_map(moves, keys),
        gamepad_map=control_map(moves, gamepad),
        noop_action=moves.stay,
        decision_rate_hz=config.decision_rate_hz,
        max_episode_steps=config.max_episode_steps,
        oracle_factory=oracle_factory,
        feedback_rate=0.3,
        feedback_episodes=feedback_episodes,
        description=description,
        instructions=instructions,
        inconsistency_region=inconsistency_region,
    )


_PENDULUM_1D = Pendulum1DConfig()
_PENDULUM_2D = Pendulum2DConfig()

BOX_PUSHING = _robot_task(
    "box_pushing",
    "icreate/BoxPushing-v0",
    PLANE_MOVES,
    BoxPushingConfig(),
    make_box_pushing_oracle,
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
    inconsistency_region=BOX_NEAR_TARGET,
)

GOALKEEPER = _robot_task(
    "goalkeeper",
    "icreate/Goalkeeper-v0",
    LINE_MOVES,
    GoalkeeperConfig(),
    make_goalkeeper_oracle,
    feedback_episodes=40,
    description="Stop the green puck with the blue paddle before it crosses the red goal line.",
    instructions=(
        "LEFT and RIGHT move the paddle along the line; space or DOWN keeps it still. "
        "Reward (R) good moves, punish (F) bad ones."
    ),
    inconsistency_region=PUCK_NEAR_LINE,
)

PENDULUM_1D = _robot_task(
    "pendulum_1d",
    "icreate/PendulumStopping1D-v0",
    LINE_MOVES,
    _PENDULUM_1D,
    make_pendulum_oracle,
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
    inconsistency_region=FAST_BALL_1D,
)

PENDULUM_2D = _robot_task(
    "pendulum_2d",
    "icreate/PendulumStopping2D-v0",
    PLANE_MOVES,
    _PENDULUM_2D,
    make_pendulum_oracle,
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
    inconsistency_region=FAST_BALL_2D,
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
