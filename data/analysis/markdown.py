"""GitHub-flavoured Markdown tables, for the study report and the simulated-teacher tables alike.

Pure text, standard library only: importing it costs nothing (no pandas), so the experiments'
writers can use it too.
"""

from __future__ import annotations

from collections.abc import Sequence


def _cell(text: object) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def markdown_table(headers: Sequence[str], rows: Sequence[Sequence[object]]) -> list[str]:
    """A GitHub-flavoured Markdown table (pipes in cells escaped)."""
    lines = ["| " + " | ".join(_cell(h) for h in headers) + " |", "|" + "---|" * len(headers)]
    lines += ["| " + " | ".join(_cell(c) for c in row) + " |" for row in rows]
    return lines
