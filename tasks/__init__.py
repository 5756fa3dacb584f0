"""Environments, their oracle experts, key maps and decision rates.

Public API: `Task` (one environment with its controls and expert), `Oracle`
(the expert protocol), `TASKS` (read-only name -> Task), `get_task(name)` and
`register_task(task)`; `key_combo(*controls)` names held key combinations in key maps.

The built-in tasks are cartpole, skiing, pong and enduro, and the MuJoCo robot tasks of
`tasks.robot` (registered on import). `unfinished_episode_penalty` is what an episode that
ended without terminating is charged (Skiing's unpassed gates).
"""

from tasks.base import Oracle, Task, key_combo, unfinished_episode_penalty
from tasks.errors import DuplicateTaskError, TaskDefinitionError, TaskError, UnknownTaskError
from tasks.registry import TASKS, get_task, register_task

__all__ = [
    "TASKS",
    "DuplicateTaskError",
    "Oracle",
    "Task",
    "TaskDefinitionError",
    "TaskError",
    "UnknownTaskError",
    "get_task",
    "key_combo",
    "register_task",
    "unfinished_episode_penalty",
]
