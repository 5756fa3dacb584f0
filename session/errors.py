"""The session package's errors: ``ValueError`` subclasses that say what was expected and what came."""

from __future__ import annotations


class SessionError(ValueError):
    """A teaching session asked for something it cannot do (a bad rate, a loop driven out of order)."""
