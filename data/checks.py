"""Checks of a record's fields on construction: each failure is a ``RecordError`` that names the field.

The messages read ``<Record>.<field>: expected <what>, got <value>``, the same for
every record type (``data.records``) and the observation blobs (``data.observations``).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from data.errors import RecordError


def fail(record: str, name: str, expected: str, value: Any) -> RecordError:
    return RecordError(f"{record}.{name}: expected {expected}, got {value!r}")


def check_int(record: str, name: str, value: Any, minimum: int | None = 0) -> None:
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        raise fail(record, name, "an integer", value)
    if minimum is not None and value < minimum:
        raise fail(record, name, f"an integer >= {minimum}", value)


def check_float(record: str, name: str, value: Any, *, optional: bool = False) -> None:
    if value is None and optional:
        return
    if isinstance(value, bool) or not isinstance(value, int | float | np.floating | np.integer) or math.isnan(value):
        raise fail(record, name, "a number" + (" or None" if optional else ""), value)


def check_bool(record: str, name: str, value: Any) -> None:
    if not isinstance(value, bool | np.bool_):
        raise fail(record, name, "True or False", value)


def check_choice(record: str, name: str, value: Any, choices: tuple[str, ...], *, optional: bool = False) -> None:
    if value is None and optional:
        return
    if value not in choices:
        shown = ", ".join(repr(c) for c in choices) + (" or None" if optional else "")
        raise fail(record, name, f"one of {shown}", value)


def check_text(record: str, name: str, value: Any, *, optional: bool = False) -> None:
    if value is None and optional:
        return
    if not isinstance(value, str) or not value:
        raise fail(record, name, "a non-empty string" + (" or None" if optional else ""), value)
