"""``NAME=VALUE`` overrides of settings on the command line (``--learner``, ``--teacher``): one grammar.

NAME is a field of the settings dataclass (checked here when the caller passes the
valid names, else by the settings themselves); VALUE is one of

- a number: ``20``, ``-3``, ``1_000``, ``0x10`` (an int); ``0.5``, ``.5``, ``1e-3``, ``inf``, ``nan`` (a float);
- ``true`` / ``false`` (also ``True`` / ``False``), and ``none`` (also ``None``) for an optional field;
- a quoted string: ``'cuda'`` or ``"cuda"`` (in a shell: ``--learner "device='cuda'"``);
- a tuple of the above: ``(1, 1, 2)`` or ``[1, 1, 2]`` (both give a tuple, as frozen settings hold);
- for a field with named choices (the caller's ``choices``, e.g. the teacher's ``model`` and
  ``inconsistency``), one of those words, bare or quoted: ``inconsistency=regional``.

Anything else (a bare word such as ``cuda``, a word not among a field's choices, a table, a nested
tuple) is refused with a ``ValueError`` that says what was expected and what came; no text silently
becomes a string.
"""

from __future__ import annotations

import ast
import math
from collections.abc import Collection, Mapping

EXPECTED = "a number or true/false, none, a quoted 'string' or a tuple (1, 2)"
"""What a VALUE may be, in the words of the error messages."""

_WORDS = {"true": True, "false": False, "none": None, "inf": math.inf, "nan": math.nan}
"""The words of the grammar besides Python's own ``True``, ``False`` and ``None``."""
_REFUSED = object()


def parse_setting(
    text: str, names: Collection[str] | None = None, choices: Mapping[str, Collection[str]] | None = None
) -> tuple[str, object]:
    """``NAME=VALUE`` -> ``(NAME, value)``, NAME one of ``names`` if given.

    ``choices`` maps the names of fields with named choices to their words (``parse_choice``).
    A ``ValueError`` for a missing ``=``, an empty or unknown NAME ("expects NAME=VALUE ...;
    got ...", to follow the option's name) or a VALUE outside the grammar.
    """
    name, sep, raw = text.partition("=")
    name = name.strip()
    if not sep or not name or (names is not None and name not in names):
        form = "such as episode_update_steps=100" if names is None else f"with NAME one of {', '.join(sorted(names))}"
        raise ValueError(f"expects NAME=VALUE {form}; got {text!r}")
    if choices is not None and name in choices:
        return name, parse_choice(raw, choices[name], name)
    return name, parse_value(raw, name)


def parse_choice(text: str, words: Collection[str], name: str = "value") -> str:
    """One of ``words``, bare or quoted (``regional``, ``'regional'``); ``name`` is shown in the error."""
    word = text.strip()
    if len(word) >= 2 and word[0] == word[-1] and word[0] in "'\"":
        word = word[1:-1]
    if word not in words:
        raise ValueError(f"{name}: expected one of {', '.join(words)}, got {text.strip()!r}")
    return word


def parse_value(text: str, name: str = "value") -> object:
    """A VALUE of the grammar above as a Python value; ``name`` is shown in the error."""
    try:
        node = ast.parse(text.strip(), mode="eval").body
    except (SyntaxError, ValueError):  # ValueError: a NUL character
        node = None
    if isinstance(node, ast.Tuple | ast.List):
        value = tuple(_scalar(item) for item in node.elts)
        refused = _REFUSED in value
    else:
        value = _REFUSED if node is None else _scalar(node)
        refused = value is _REFUSED
    if refused:
        raise ValueError(f"{name}: expected {EXPECTED}, got {text!r}")
    return value


def _scalar(node: ast.expr) -> object:
    """The value of a number, word or string node, or ``_REFUSED``."""
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.UAdd | ast.USub):
        value = _scalar(node.operand)
        if isinstance(value, bool) or not isinstance(value, int | float):
            return _REFUSED
        return -value if isinstance(node.op, ast.USub) else value
    if isinstance(node, ast.Name):
        return _WORDS.get(node.id, _REFUSED)
    if isinstance(node, ast.Constant) and (node.value is None or isinstance(node.value, bool | int | float | str)):
        return node.value
    return _REFUSED
