"""The app's exception hierarchy: every error says what was expected and what came.

All are ``ValueError`` subclasses so that the command line prints them as one
clear line (exit status 2) instead of a traceback.
"""

from __future__ import annotations


class AppError(ValueError):
    """Base class of the app's errors."""


class BindingError(AppError):
    """A key or gamepad binding that cannot be used (unknown key name, or a key used twice)."""


class SetupError(AppError):
    """The study cannot start as asked (store and configuration disagree, unknown participant...)."""


class SceneError(AppError):
    """A scene was driven out of its life cycle (drawn before ``enter``, updated after ``exit``...)."""
