"""Stand-ins for an update, importable by a trainer process (the tests put this folder on sys.path)."""

import os
import time


def echo(value, *, stop):
    """Returns what it was given."""
    return value


def sleepy(seconds, *, stop):
    """Sleeps, asking ``stop`` like a gradient loop; returns the seconds slept."""
    start = time.monotonic()
    while time.monotonic() - start < seconds:
        if stop():
            from learner.errors import UpdateCancelled

            raise UpdateCancelled("stopped")
        time.sleep(0.01)
    return seconds


def failing(message, *, stop):
    """An update whose own code raises."""
    raise ValueError(message)


def dying(code, *, stop):
    """A trainer that ends in the middle of an update (as a crash or the OOM killer would)."""
    os._exit(code)
