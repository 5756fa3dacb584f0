"""The session package's errors: ``ValueError`` subclasses that say what was expected and what came.

``EvaluationCancelled`` is no mistake but the end of an evaluation that was asked to stop.
"""

from __future__ import annotations


class SessionError(ValueError):
    """A teaching session asked for something it cannot do (a bad rate, a loop driven out of order)."""


class EvaluationCancelled(Exception):
    """A final-policy evaluation stopped by ``PolicyEvaluator.cancel`` before its episodes were played."""
