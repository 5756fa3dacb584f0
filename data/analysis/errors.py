"""Errors of the experimenter analysis: every one says what was expected and what came.

``AnalysisError`` is a ``data.DataError`` (so a ``ValueError``): the command line
prints it as one clear line. A study that is too small for a statistic is not an
error: the analysis writes what it can and lists the reason among its problems.
"""

from __future__ import annotations

from data.errors import DataError


class AnalysisError(DataError):
    """Input that an analysis function cannot use (a wrong shape, a missing column, a bad option)."""
