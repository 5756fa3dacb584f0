"""The tasks package's exception hierarchy: every error says what was expected and what came."""


class TaskError(Exception):
    """Base class of the tasks package's errors."""


class TaskDefinitionError(TaskError, ValueError):
    """A `Task` was built with inconsistent settings (a key mapped to a missing action...)."""


class UnknownTaskError(TaskError, ValueError):
    """A task name that is not in the registry; the message lists the valid names."""


class DuplicateTaskError(TaskError, ValueError):
    """A task was registered under a name that is already taken."""
