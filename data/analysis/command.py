"""The ``icreate analyze STORE [--out DIR]`` subcommand: arguments and the run function for ``app.cli``.

Importing this module is cheap (argparse, pathlib and ``common.arguments`` only); the analysis itself
is imported when the command runs.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from common.arguments import number_type, positive_int

HELP = "experimenter analysis of a study store: completeness, Table 5, statistics, figures"


_seconds = number_type(float, "a number of seconds > 0", lambda value: math.isfinite(value) and value > 0)


def _kinds(text: str) -> tuple[str, ...]:
    """``--include pilot,scripted``: the participant kinds to analyse besides people."""
    kinds = tuple(part.strip() for part in text.split(",") if part.strip())
    unknown = [kind for kind in kinds if kind not in ("pilot", "scripted")]
    if unknown or not kinds:
        raise argparse.ArgumentTypeError(f"expected pilot and / or scripted, comma-separated, got {text!r}")
    return kinds


def default_out(store: Path) -> Path:
    """``<store folder>/<store name without suffix>-analysis``."""
    return store.with_name(f"{store.stem}-analysis")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``icreate analyze``."""
    parser.add_argument("store", type=Path, metavar="STORE", help="the study store (SQLite file) to analyse")
    parser.add_argument(
        "--out",
        type=Path,
        metavar="DIR",
        help="output folder for report.md, tables/ and figures/ (default: STORE-analysis beside it)",
    )
    parser.add_argument(
        "--bin-seconds",
        type=_seconds,
        default=60.0,
        metavar="S",
        help="width of the session-time bins of the curves, in seconds (default 60)",
    )
    parser.add_argument(
        "--include",
        type=_kinds,
        default=(),
        metavar="KINDS",
        help="also analyse these participant kinds, comma-separated: pilot, scripted (default: people only; "
        "the report lists who was left out)",
    )
    parser.add_argument(
        "--last-episodes",
        type=positive_int,
        default=3,
        metavar="N",
        help="performance of a session without evaluation episodes: mean return of its last N "
        "episodes (default 3, as the exports)",
    )


def run(args: argparse.Namespace) -> int:
    """Write the report; print what was written and every problem. 0 when a report was written."""
    from data.analysis.report import run_analysis

    out = args.out if args.out is not None else default_out(args.store)
    files = run_analysis(
        args.store, out, bin_seconds=args.bin_seconds, last_episodes=args.last_episodes, include=args.include
    )
    for problem in files.problems:
        print(f"icreate analyze: warning: {problem}", file=sys.stderr)
    print(f"report: {files.report}")
    print(f"tables: {len(files.tables)} CSV files in {files.report.parent / 'tables'}")
    print(f"figures: {len(files.figures)} PNG files in {files.report.parent / 'figures'}")
    return 0
