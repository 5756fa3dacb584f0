"""Range checks for frozen settings: one call per rule, one message style ("x must be ..., got ...").

Each check takes the value, the name to show (``what``) and the error class of the
calling package (``SettingsError``, ``AppError``, ...), and raises it with a message
that says what was expected and what came. ``bool`` is never accepted as a number.
``kind_of`` names what came for the messages of file loaders.
"""

from __future__ import annotations

import math
from collections.abc import Iterable


def _is_number(value: object) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def require_int(value: object, what: str, *, minimum: int = 0, error: type[Exception] = ValueError) -> None:
    """``value`` is an int >= ``minimum`` (``minimum=1``: "a positive int")."""
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        expected = "a positive int" if minimum == 1 else f"an int >= {minimum}"
        raise error(f"{what} must be {expected}, got {value!r}")


def require_optional_int(value: object, what: str, *, minimum: int = 0, error: type[Exception] = ValueError) -> None:
    """``value`` is None or an int >= ``minimum``."""
    if value is None:
        return
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise error(f"{what} must be None or an int >= {minimum}, got {value!r}")


def require_positive(value: object, what: str, *, error: type[Exception] = ValueError) -> None:
    """``value`` is a finite number > 0."""
    if not (_is_number(value) and math.isfinite(value) and value > 0):
        raise error(f"{what} must be > 0, got {value!r}")


def require_at_least(value: object, what: str, minimum: float = 0.0, *, error: type[Exception] = ValueError) -> None:
    """``value`` is a number >= ``minimum`` (infinity allowed, NaN refused)."""
    if not (_is_number(value) and value >= minimum):
        raise error(f"{what} must be >= {minimum:g}, got {value!r}")


def require_in(
    value: object,
    what: str,
    low: float = -math.inf,
    high: float = math.inf,
    *,
    open_low: bool = False,
    open_high: bool = False,
    error: type[Exception] = ValueError,
) -> None:
    """``low <= value <= high`` (strict at an open end); NaN and non-numbers are refused."""
    ok = _is_number(value) and not math.isnan(value)
    if ok:
        ok = (value > low if open_low else value >= low) and (value < high if open_high else value <= high)
    if not ok:
        interval = f"{'(' if open_low else '['}{low:g}, {high:g}{')' if open_high else ']'}"
        raise error(f"{what} must lie in {interval}, got {value!r}")


def require_fractions(
    owner: object, names: Iterable[str], *, prefix: str = "", error: type[Exception] = ValueError
) -> None:
    """Every attribute ``names`` of ``owner`` lies in [0, 1]."""
    for name in names:
        require_in(getattr(owner, name), f"{prefix}{name}", 0.0, 1.0, error=error)


_KINDS = {str: "a string", int: "an integer", float: "a number", bool: "a boolean", list: "a list", dict: "a table"}


def kind_of(value: object) -> str:
    """What came, in words, for a message about a parsed TOML or JSON value ("a string", "a table"...)."""
    return _KINDS.get(type(value), type(value).__name__)
