"""The ``icreate`` command line: one subcommand per job.

Subcommands register themselves through ``COMMANDS``: a name, a function that
adds its arguments to a parser, and a function that runs it. Errors a user can
fix (an unknown task, method or table, a bad number) are printed as one clear
message with exit status 2, never as a traceback.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True)
class Command:
    """A subcommand of ``icreate``."""

    name: str
    help: str
    add_arguments: Callable[[argparse.ArgumentParser], None]
    run: Callable[[argparse.Namespace], int]


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 1, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 1, got {value}")
    return value


def _share(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number between 0 and 1, got {text!r}") from None
    if not 0.0 <= value <= 1.0:
        raise argparse.ArgumentTypeError(f"expected a number between 0 and 1, got {value}")
    return value


# ----------------------------------------------------------------- simulate
def _add_simulate(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--task", required=True, help="task name (cartpole, skiing, pong, enduro, ...)")
    parser.add_argument("--method", required=True, help="condition preset (ICREATe, HG-DAgger, D-TAMER, CEILing, ...)")
    parser.add_argument("--seeds", type=_positive_int, default=1, help="number of seeds, runs use seeds 0..N-1")
    parser.add_argument("--episodes", type=_positive_int, help="teaching episodes (default: the task's)")
    parser.add_argument("--evaluation-episodes", type=int, default=5, help="episodes without feedback at the end")
    parser.add_argument(
        "--correction-share",
        type=_share,
        default=None,
        help="share of corrections in the teacher's feedback (default 0.5; 0 for D-TAMER)",
    )
    parser.add_argument("--mistake-rate", type=_share, default=0.4, help="share of wrong feedback (default 0.4)")
    parser.add_argument("--no-mistakes-in-aq", action="store_true", help="no mistakes when the agent queries for A(s)")
    parser.add_argument("--feedback-rate", type=_share, help="share of steps with feedback (default: the task's)")
    parser.add_argument("--out", type=Path, default=Path("runs/simulate"), help="output folder (resumable)")
    parser.add_argument("--store", type=Path, help="study store to add the runs to (default: OUT/runs.sqlite)")
    parser.add_argument("--workers", type=_positive_int, help="local worker processes (default: all cores)")
    parser.add_argument("--ray-address", help="run on a Ray cluster at this address ('local' starts one)")


def _store_results(path: Path, results) -> None:
    import time

    from experiments.records import open_or_create_store, record_runs

    with open_or_create_store(path) as store:
        written = record_runs(store, results, wall_time=time.time())
    print(f"study store: {path} ({written} new run(s))")


def _run_simulate(args: argparse.Namespace) -> int:
    import pandas as pd

    from experiments.run import EPISODE_COLUMNS, RunSpec, task_teacher
    from experiments.sweep import run_sweep
    from learner import get_condition

    condition = get_condition(args.method)
    share = args.correction_share
    if share is None:
        share = 0.5 if condition.corrections and condition.evaluations else (1.0 if condition.corrections else 0.0)
    overrides = {
        "correction_share": share,
        "mistake_rate": args.mistake_rate,
        "no_mistakes_in_aq": args.no_mistakes_in_aq,
    }
    if args.episodes is not None:
        overrides["feedback_episodes"] = args.episodes
    if args.feedback_rate is not None:
        overrides["feedback_rate"] = args.feedback_rate
    teacher = task_teacher(args.task, **overrides)
    specs = [
        RunSpec(
            args.task, condition.name, seed, teacher, args.evaluation_episodes, label=f"{args.task}-{condition.name}"
        )
        for seed in range(args.seeds)
    ]
    results = run_sweep(specs, args.out, workers=args.workers, ray_address=args.ray_address)
    frame = pd.DataFrame([e for r in results for e in r.episodes], columns=list(EPISODE_COLUMNS))
    args.out.mkdir(parents=True, exist_ok=True)
    frame.to_csv(args.out / "episodes.csv", index=False)
    frame.to_parquet(args.out / "episodes.parquet", index=False)
    from experiments.metrics import convergence_episode, final_return

    for r in results:
        print(
            f"seed {r.spec.seed}: Return {final_return(r.teaching_returns, r.evaluation_returns):.1f}, "
            f"Episodes {convergence_episode(r.teaching_returns)}, teaching returns {r.teaching_returns.round(1).tolist()}"
        )
    print(f"per-episode records: {args.out / 'episodes.csv'} and episodes.parquet")
    _store_results(args.store or args.out / "runs.sqlite", results)
    return 0


# ---------------------------------------------------------------- reproduce
def _add_reproduce(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("target", help="table1, table2, table3, table4 or fig6")
    parser.add_argument("--seeds", type=_positive_int, default=5, help="seeds per row (default 5)")
    parser.add_argument("--episodes", type=_positive_int, help="teaching episodes per run (default: the task's)")
    parser.add_argument("--rows", help="comma-separated row numbers (default: all)")
    parser.add_argument("--out", type=Path, default=Path("runs/reproduce"), help="output folder (resumable)")
    parser.add_argument("--workers", type=_positive_int, help="local worker processes (default: all cores)")
    parser.add_argument("--ray-address", help="run on a Ray cluster at this address ('local' starts one)")


def _run_reproduce(args: argparse.Namespace) -> int:
    from experiments.reproduce import TARGETS, reproduce_fig6, reproduce_table

    if args.target not in TARGETS:
        raise ValueError(f"unknown target {args.target!r}; expected one of: {', '.join(TARGETS)}")
    rows = None
    if args.rows:
        try:
            rows = [int(x) for x in args.rows.split(",")]
        except ValueError:
            raise ValueError(f"--rows expects comma-separated numbers such as 1,7,15, got {args.rows!r}") from None
    args.out.mkdir(parents=True, exist_ok=True)
    common = {"seeds": args.seeds, "episodes": args.episodes, "workers": args.workers, "ray_address": args.ray_address}
    if args.target == "fig6":
        path = reproduce_fig6(args.out, **common)
    else:
        path = reproduce_table(args.target, args.out, rows=rows, **common)
        print(path.read_text())
    print(f"written: {path}")
    return 0


COMMANDS: list[Command] = [
    Command("simulate", "learning runs with a simulated teacher", _add_simulate, _run_simulate),
    Command("reproduce", "reproduce a table or figure of the paper", _add_reproduce, _run_reproduce),
]


def build_parser() -> argparse.ArgumentParser:
    """The parser of every subcommand."""
    parser = argparse.ArgumentParser(prog="icreate", description="ICREATe: interactive learning from people.")
    subparsers = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for command in COMMANDS:
        sub = subparsers.add_parser(command.name, help=command.help, description=command.help)
        command.add_arguments(sub)
        sub.set_defaults(_run=command.run)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``icreate`` console command."""
    args = build_parser().parse_args(argv)
    try:
        return args._run(args)
    except (ValueError, KeyError) as error:  # user-fixable input: one clear line
        message = error.args[0] if error.args else str(error)
        print(f"icreate {args.command}: error: {message}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"icreate {args.command}: interrupted; finished runs are kept, rerun to resume", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
