"""Value types of the command lines (``argparse`` ``type=``): numbers with a range, one message style.

``number_type`` builds a type from a conversion and a rule; a refused value raises
``argparse.ArgumentTypeError`` with "expected <what>, got <what was typed>", which
argparse prints as the one line of a usage error (exit status 2). ``setting_pair``
reads ``NAME=VALUE`` with the one value grammar of ``common.overrides``.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable
from typing import TypeVar

from common.overrides import parse_setting

T = TypeVar("T", int, float)


def number_type(convert: Callable[[str], T], expected: str, accept: Callable[[T], bool]) -> Callable[[str], T]:
    """An argparse type: ``convert(text)`` (``int`` or ``float``) if ``accept`` takes it, else a usage error."""

    def parse(text: str) -> T:
        try:
            value = convert(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected {expected}, got {text!r}") from None
        if not accept(value):
            raise argparse.ArgumentTypeError(f"expected {expected}, got {text}")
        return value

    parse.__name__ = f"{convert.__name__}_argument"
    return parse


positive_int = number_type(int, "a whole number >= 1", lambda value: value >= 1)
"""A whole number >= 1 (seeds, episodes, workers, frames)."""

share = number_type(float, "a number between 0 and 1", lambda value: 0.0 <= value <= 1.0)
"""A share or a rate between 0 and 1 (mistakes, corrections, feedback)."""

positive_number = number_type(float, "a positive number", lambda value: value > 0)
"""A number > 0 (a time scale, frames per second, minutes, a decision rate)."""

seconds_interval = number_type(
    float, "a finite number of seconds > 0", lambda value: math.isfinite(value) and value > 0
)
"""A finite number of seconds > 0 (the interval of updates within an episode)."""


def setting_pair(text: str) -> tuple[str, object]:
    """``NAME=VALUE`` (the grammar of ``common.overrides``) as ``(NAME, value)``; the names are checked later."""
    try:
        return parse_setting(text)
    except ValueError as error:
        raise argparse.ArgumentTypeError(str(error)) from None
