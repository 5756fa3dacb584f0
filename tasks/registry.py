"""The task registry: built-in tasks by name, plus `register_task` for packages that add more.

`TASKS` is a read-only view that also shows tasks registered later (for
example by `tasks.robot`). The built-in tasks are cartpole, skiing, pong and
enduro (see their modules for settings and the reasons behind them).
"""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType

from tasks.base import Task
from tasks.errors import DuplicateTaskError, UnknownTaskError

_TASKS: dict[str, Task] = {}

TASKS: Mapping[str, Task] = MappingProxyType(_TASKS)
"""Read-only mapping name -> Task of every registered task."""


def register_task(task: Task) -> Task:
    """Add `task` under `task.name`; refuses a name that is already registered."""
    if not isinstance(task, Task):
        raise TypeError(f"expected a tasks.Task, got {type(task).__name__}")
    if task.name in _TASKS:
        raise DuplicateTaskError(
            f"a task named {task.name!r} is already registered; registered names: {', '.join(sorted(_TASKS))}"
        )
    _TASKS[task.name] = task
    return task


def get_task(name: str) -> Task:
    """The registered task called `name`; `UnknownTaskError` lists the valid names otherwise."""
    try:
        return _TASKS[name]
    except (KeyError, TypeError):
        raise UnknownTaskError(f"expected one of the task names {', '.join(sorted(_TASKS))}; got {name!r}") from None


def _register_builtin_tasks() -> None:
    from tasks.cartpole import CARTPOLE
    from tasks.enduro import ENDURO
    from tasks.pong import PONG
    from tasks.skiing import SKIING

    for task in (CARTPOLE, SKIING, PONG, ENDURO):
        register_task(task)


_register_builtin_tasks()

import tasks.robot  # noqa: E402, F401  (registers box_pushing, goalkeeper, pendulum_1d, pendulum_2d)
