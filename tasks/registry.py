"""The task registry: tasks by name, `register_task` to add one and `get_task` to look one up.

A leaf of the package: it knows the `Task` type and the errors, no task. The
catalogue (cartpole, skiing, pong, enduro and the robot tasks) is registered
by `tasks/__init__.py`; `TASKS` is a read-only view that also shows tasks
registered later.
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
