"""The experimenter's report of a study store: ``analyze`` (pure), ``write_report`` (files), ``run_analysis`` (both).

The report's facade: ``analyze`` and ``Analysis`` (``data.analysis.results``), ``render_markdown``
(``data.analysis.sections``) and ``draw_figures`` (``data.analysis.figures``) are importable from here too.
Every table of the report is written as a CSV under ``tables/`` and every figure as a PNG under
``figures/`` with the CSV it draws, beside ``report.md``. Output files are derived data: they are
replaced on every run, and files of an earlier run that this run does not produce are removed (only
names this module writes).
"""

from __future__ import annotations

from collections.abc import Collection
from dataclasses import dataclass
from pathlib import Path

from data.analysis.errors import AnalysisError
from data.analysis.figures import FIGURES, draw_figures
from data.analysis.results import DEFAULT_BIN_SECONDS, OPTIONAL_TABLES, TABLES, Analysis, analyze
from data.analysis.sections import render_markdown
from data.analysis.study import load_study
from data.analysis.timeseries import check_bin_seconds
from data.exports import DEFAULT_LAST_EPISODES
from data.store import StudyStore

__all__ = [
    "DEFAULT_BIN_SECONDS",
    "FIGURES",
    "OPTIONAL_TABLES",
    "TABLES",
    "Analysis",
    "ReportFiles",
    "analyze",
    "draw_figures",
    "render_markdown",
    "run_analysis",
    "write_report",
]


@dataclass(frozen=True)
class ReportFiles:
    """What ``write_report`` wrote."""

    report: Path
    tables: tuple[Path, ...]
    figures: tuple[Path, ...]
    problems: tuple[str, ...]


def write_report(analysis: Analysis, directory: str | Path) -> ReportFiles:
    """report.md, tables/*.csv and figures/*.png into ``directory`` (created if needed).

    Raises ``AnalysisError`` naming the folder when it cannot be written.
    """
    directory = Path(directory)
    try:
        return _write(analysis, directory)
    except OSError as error:
        raise AnalysisError(
            f"cannot write the report to {directory}: {error.strerror or error} "
            f"({error.filename or directory}); choose another folder with --out"
        ) from error


def _write(analysis: Analysis, directory: Path) -> ReportFiles:
    table_dir, figure_dir = directory / "tables", directory / "figures"
    table_dir.mkdir(parents=True, exist_ok=True)
    figure_dir.mkdir(parents=True, exist_ok=True)
    table_paths = []
    tables = analysis.tables()
    for name in OPTIONAL_TABLES:
        if name not in tables:
            (table_dir / f"{name}.csv").unlink(missing_ok=True)  # no such forms now: an old table would mislead
    for name, frame in tables.items():
        path = table_dir / f"{name}.csv"
        frame.to_csv(path, index=False)
        table_paths.append(path)
    written = draw_figures(analysis, figure_dir)
    for name, path in written.items():
        if path is None:
            (figure_dir / f"{name}.png").unlink(missing_ok=True)  # a stale figure of an earlier run would mislead
    report = directory / "report.md"
    report.write_text(render_markdown(analysis, written), encoding="utf-8")
    return ReportFiles(report, tuple(table_paths), tuple(p for p in written.values() if p), analysis.problems)


def run_analysis(
    store_path: str | Path,
    directory: str | Path,
    *,
    bin_seconds: float = DEFAULT_BIN_SECONDS,
    last_episodes: int = DEFAULT_LAST_EPISODES,
    include: Collection[str] = (),
) -> ReportFiles:
    """Open the store read-only, analyse it and write the report (raises ``NotAStoreError`` for other files).

    ``include`` adds pilots and / or scripted participants to the people analysed ('pilot', 'scripted').
    """
    bin_seconds = check_bin_seconds(bin_seconds)
    with StudyStore.open(store_path, read_only=True) as store:
        data = load_study(store, last_episodes=last_episodes, include=include)
    return write_report(analyze(data, bin_seconds=bin_seconds), directory)
