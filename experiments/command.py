"""The experiments' commands: ``icreate simulate`` and ``icreate reproduce``, their arguments and what they run.

``simulate`` runs a condition with the simulated teacher of Sect. 4.1.1 over seeds
(``experiments.sweep``) and stores per-episode records, or every step as a
person's session (``--store-steps``); ``reproduce`` reruns a table or figure of the
paper (``experiments.reproduce``), says which of its runs are stored (``--status``),
or summarises the claims of a results folder. ``--teacher`` and ``--learner`` take
``NAME=VALUE`` with the one value grammar of ``common.overrides`` (the teacher's
``model`` and ``inconsistency`` take their words bare: ``--teacher inconsistency=regional``).
A wrong choice raises a ``ValueError`` that the command line prints as one line.
The heavy imports (the learner, the sweep, pandas) wait until a command runs or its
parser is built.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path

from common.arguments import positive_int, setting_pair, share
from common.overrides import EXPECTED, parse_setting

SIMULATE_HELP = "learning runs with a simulated teacher"
REPRODUCE_HELP = "reproduce a table or figure of the paper"


def add_simulate_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--task", required=True, help="task name (cartpole, skiing, pong, enduro, ...)")
    parser.add_argument("--method", required=True, help="condition preset (ICREATe, HG-DAgger, D-TAMER, CEILing, ...)")
    parser.add_argument("--seeds", type=positive_int, default=1, help="number of seeds, runs use seeds 0..N-1")
    parser.add_argument("--episodes", type=positive_int, help="teaching episodes (default: the task's)")
    parser.add_argument("--evaluation-episodes", type=int, default=5, help="episodes without feedback at the end")
    parser.add_argument(
        "--correction-share",
        type=share,
        default=None,
        help="share of corrections in the teacher's feedback (default 0.5; 0 for D-TAMER)",
    )
    parser.add_argument("--mistake-rate", type=share, default=0.4, help="share of wrong feedback (default 0.4)")
    parser.add_argument("--no-mistakes-in-aq", action="store_true", help="no mistakes when the agent queries for A(s)")
    parser.add_argument("--feedback-rate", type=share, help="share of steps with feedback (default: the task's)")
    add_teacher_model_and_profile(parser)
    from session.simulated import TEACHER_INCONSISTENCIES

    parser.add_argument(
        "--teacher-inconsistency",
        choices=TEACHER_INCONSISTENCIES,
        default="uniform",
        help="where the teacher's mistakes fall: uniform (default, --mistake-rate everywhere) or regional "
        "(--region-mistake-rate in the task's inconsistency region, --mistake-rate elsewhere; Sect. 3.2.2)",
    )
    parser.add_argument(
        "--region-mistake-rate",
        type=share,
        default=0.4,
        help="regional: share of wrong feedback judging a state in the task's region (default 0.4)",
    )
    parser.add_argument("--out", type=Path, default=Path("runs/simulate"), help="output folder (resumable)")
    parser.add_argument("--store", type=Path, help="study store to add the runs to (default: OUT/runs.sqlite)")
    add_runner_arguments(parser)
    parser.add_argument(
        "--store-steps",
        action="store_true",
        help="keep every step in the study store, as a person's session (one process; no episodes.csv)",
    )


def add_runner_arguments(parser: argparse.ArgumentParser) -> None:
    """Where the runs of a sweep go: local worker processes, or a Ray cluster."""
    parser.add_argument("--workers", type=positive_int, help="local worker processes (default: all cores)")
    parser.add_argument("--ray-address", help="run on a Ray cluster at this address ('local' starts one)")


def add_teacher_model_and_profile(parser: argparse.ArgumentParser) -> None:
    """``--teacher-model`` and ``--profile`` of simulated runs (defaults: the protocol's first)."""
    from session import TEACHER_MODELS

    parser.add_argument(
        "--teacher-model",
        choices=TEACHER_MODELS,
        default="paper",
        help="the simulated teacher (session.simulated; default: paper, Sect. 4.1.1's one budget of feedback)",
    )
    add_profile(parser, "expressive", "as docs/results/protocol.md")


def add_profile(parser: argparse.ArgumentParser, default: str, whose: str) -> None:
    """``--profile``: a name of ``learner.LEARNER_PROFILES``, ``default`` unless given (``whose``: why that one)."""
    from learner import LEARNER_PROFILES

    parser.add_argument(
        "--profile",
        choices=tuple(LEARNER_PROFILES),
        default=default,
        help=f"the learner profile (learner.LEARNER_PROFILES; default: {default}, {whose})",
    )


def _store_steps(path: Path, specs) -> int:
    import time

    from experiments.records import open_or_create_store, run_into_store

    path.parent.mkdir(parents=True, exist_ok=True)
    with open_or_create_store(path) as store:
        for spec in specs:
            session_id = run_into_store(store, spec, wall_time=time.time)
            if session_id is None:
                print(f"seed {spec.seed}: already in the store")
                continue
            episodes = store.episodes(session_id)
            teaching = [round(e.episode_return, 1) for e in episodes if not e.evaluation]
            evaluation = [round(e.episode_return, 1) for e in episodes if e.evaluation]
            steps = len(store.steps(session_id))
            print(
                f"seed {spec.seed}: session {session_id}, {steps} steps, teaching returns {teaching}, evaluation {evaluation}"
            )
    print(f"study store: {path}")
    return 0


def _store_results(path: Path, results) -> None:
    import time

    from experiments.records import open_or_create_store, record_runs

    with open_or_create_store(path) as store:
        written = record_runs(store, results, wall_time=time.time())
    print(f"study store: {path} ({written} new run(s))")


def run_simulate(args: argparse.Namespace) -> int:
    import pandas as pd

    from experiments.run import EPISODE_COLUMNS, RunSpec, task_teacher
    from experiments.sweep import run_sweep
    from learner import get_condition
    from session.simulated import task_region
    from tasks import get_task

    condition = get_condition(args.method)
    share = args.correction_share
    if share is None:
        share = 0.5 if condition.corrections and condition.evaluations else (1.0 if condition.corrections else 0.0)
    overrides = {
        "correction_share": share,
        "mistake_rate": args.mistake_rate,
        "no_mistakes_in_aq": args.no_mistakes_in_aq,
        "model": args.teacher_model,
        "inconsistency": args.teacher_inconsistency,
        "region_mistake_rate": args.region_mistake_rate,
    }
    if args.episodes is not None:
        overrides["feedback_episodes"] = args.episodes
    if args.feedback_rate is not None:
        overrides["feedback_rate"] = args.feedback_rate
    teacher = task_teacher(args.task, **overrides)
    task_region(get_task(args.task), teacher)  # regional needs the task's region: refused here, not in a worker
    specs = [
        RunSpec(
            args.task,
            condition.name,
            seed,
            teacher,
            args.evaluation_episodes,
            label=f"{args.task}-{condition.name}",
            profile=args.profile,
        )
        for seed in range(args.seeds)
    ]
    if args.store_steps:
        return _store_steps(args.store or args.out / "runs.sqlite", specs)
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


def add_reproduce_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "target", help="table1, table2, table3, table4, fig6, fig7, or claims (summarise the folders under --out)"
    )
    parser.add_argument("--seeds", type=positive_int, default=5, help="seeds per row (default 5)")
    parser.add_argument("--episodes", type=positive_int, help="teaching episodes per run (default: the task's)")
    parser.add_argument("--rows", help="comma-separated row numbers (default: all)")
    parser.add_argument(
        "--task",
        help="run a table's rows on a variant of its task with the same actions, e.g. table3 on pong_decoded "
        "(default: the table's own task); for fig6, the game it is drawn on: cartpole (Table 1's rows 15-16, "
        "the default) or skiing (Table 2's rows 7-8)",
    )
    parser.add_argument(
        "--teacher",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help=f"override a simulated-teacher setting, e.g. attention_span_steps=20; VALUE is {EXPECTED} (repeatable)",
    )
    parser.add_argument(
        "--learner",
        type=setting_pair,
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help=f"override a learner setting, e.g. aleatoric_threshold=0.5; VALUE is {EXPECTED} (repeatable)",
    )
    add_teacher_model_and_profile(parser)
    parser.add_argument("--out", type=Path, default=Path("runs/reproduce"), help="output folder (resumable)")
    add_runner_arguments(parser)
    parser.add_argument(
        "--status",
        action="store_true",
        help="run nothing: print which runs of the table (or fig6) are stored in --out with these settings",
    )


def _overrides(
    pairs: Sequence[str], settings_type: type, flag: str, choices: dict[str, Sequence[str]] | None = None
) -> dict[str, object]:
    """NAME=VALUE pairs (the grammar of ``common.overrides``) as overrides of the fields of a settings dataclass;
    ``choices``: the words of fields with named choices."""
    from dataclasses import fields

    names = {f.name for f in fields(settings_type)}
    try:
        return dict(parse_setting(pair, names, choices) for pair in pairs)
    except ValueError as error:
        raise ValueError(f"{flag} {error}") from None


def run_reproduce(args: argparse.Namespace) -> int:
    from experiments.reproduce import TARGETS, reproduce_fig6, reproduce_fig7, reproduce_table
    from experiments.tables import TABLES

    if args.target not in TARGETS:
        raise ValueError(f"unknown target {args.target!r}; expected one of: {', '.join(TARGETS)}")
    rows = None
    if args.rows:
        try:
            rows = [int(x) for x in args.rows.split(",")]
        except ValueError:
            raise ValueError(f"--rows expects comma-separated numbers such as 1,7,15, got {args.rows!r}") from None
    from learner.settings import make_settings
    from session import TeacherConfig
    from session.simulated import TEACHER_INCONSISTENCIES, TEACHER_MODELS

    words = {"model": TEACHER_MODELS, "inconsistency": TEACHER_INCONSISTENCIES}
    teacher = {"model": args.teacher_model} | _overrides(args.teacher, TeacherConfig, "--teacher", words)
    TeacherConfig(**teacher)  # a bad value (a rate above 1...) fails here, before any run
    learner_settings = dict(args.learner)
    make_settings(**learner_settings)  # an unknown or invalid setting fails here, with the valid names
    fig6_table = "table1"
    if args.task is not None and args.target == "fig6":
        from experiments.reproduce import FIG6_ROWS

        by_task = {TABLES[name].task: name for name in FIG6_ROWS}
        if args.task not in by_task:
            raise ValueError(f"fig6 --task must be one of {', '.join(by_task)} (the tables it is drawn from), got {args.task!r}")
        fig6_table = by_task[args.task]
    elif args.task is not None and args.target not in TABLES:
        raise ValueError(f"--task applies to the tables and fig6 only ({', '.join(TABLES)}, fig6), not to {args.target}")
    if args.target == "claims":
        from experiments.summary import claims_summary

        if not args.out.is_dir():
            raise ValueError(f"--out must be a results folder with one sub-folder per setting, got {str(args.out)!r}")
        path = claims_summary(args.out)
        print(path.read_text())
        print(f"written: {path}")
        return 0
    if args.status:
        from experiments.reproduce import run_status

        chosen = {"teacher": teacher, "learner_settings": learner_settings, "profile": args.profile, "task": args.task}
        print(run_status(args.target, args.out, seeds=args.seeds, episodes=args.episodes, rows=rows, **chosen), end="")
        return 0
    args.out.mkdir(parents=True, exist_ok=True)
    common = {"seeds": args.seeds, "episodes": args.episodes, "workers": args.workers, "ray_address": args.ray_address}
    if args.target == "fig7":
        if args.teacher or learner_settings:
            raise ValueError("--teacher and --learner apply to the tables and fig6 only")
        path = reproduce_fig7(args.out, **common)
    else:
        chosen = {"teacher": teacher, "learner_settings": learner_settings, "profile": args.profile}
        if args.target == "fig6":
            path = reproduce_fig6(args.out, **common, **chosen, table=fig6_table)
            shape = path.with_name(f"{path.stem}-shape.csv")  # claim (e); the figure itself is a PNG
            if shape.is_file():
                print(shape.read_text(encoding="utf-8"))
        else:
            path = reproduce_table(args.target, args.out, rows=rows, task=args.task, **chosen, **common)
            print(path.read_text(encoding="utf-8"))
    print(f"written: {path}")
    return 0
