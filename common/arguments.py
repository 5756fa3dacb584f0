"""Value types of the command lines (``argparse`` ``type=``): numbers with a range, one message style.

``number_type`` builds a type from a conversion and a rule; a refused value raises
``argparse.ArgumentTypeError`` with "expected <what>, got <what was typed>", which
argparse prints as the one line of a usage error (exit status 2).
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from typing import TypeVar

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
