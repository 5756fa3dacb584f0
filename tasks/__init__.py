"""Environments, their oracle experts, key maps and decision rates.

Public API: `Task` (one environment with its controls and expert), `Oracle`
(the expert protocol), `StateRegion` (where a regional simulated teacher is inconsistent;
every built-in task has one, measured by `bench/inconsistency_regions.py` with
`tasks.regions`), `TASKS` (read-only name -> Task), `get_task(name)` and
`register_task(task)`; `key_combo(*controls)` names held key combinations in key maps.

The catalogue is built here, once, by explicit calls: the classic and Atari tasks
(cartpole, skiing, pong, enduro), the reproduction protocol's extra `pong_decoded`, and then
the MuJoCo robot tasks of `tasks.robot`
(box_pushing, goalkeeper, pendulum_1d, pendulum_2d). `tasks.registry` itself knows no
task, so no module registers anything as a side effect of being imported.
`unfinished_episode_penalty` is what an episode that ended without terminating is
charged (Skiing's unpassed gates).
"""

from tasks import cartpole, enduro, pong, skiing
from tasks.base import Oracle, StateRegion, Task, key_combo, unfinished_episode_penalty
from tasks.errors import DuplicateTaskError, TaskDefinitionError, TaskError, UnknownTaskError
from tasks.registry import TASKS, get_task, register_task
from tasks.robot.catalog import register_robot_tasks


def _build_catalogue() -> None:
    """Register the built-in tasks in the order the paper introduces them, then `pong_decoded` (an extra
    of the reproduction protocol), the robot tasks last."""
    for task in (cartpole.CARTPOLE, skiing.SKIING, pong.PONG, enduro.ENDURO, pong.PONG_DECODED):
        register_task(task)
    register_robot_tasks()


_build_catalogue()

__all__ = [
    "TASKS",
    "DuplicateTaskError",
    "Oracle",
    "StateRegion",
    "Task",
    "TaskDefinitionError",
    "TaskError",
    "UnknownTaskError",
    "get_task",
    "key_combo",
    "register_task",
    "unfinished_episode_penalty",
]
