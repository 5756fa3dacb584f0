"""The ``icreate`` command line: one subcommand per job.

Subcommands register themselves through ``COMMANDS``: a name, a function that
adds its arguments to a parser, and a function that runs it. Errors a user can
fix (an unknown task, method or table, a bad number) are printed as one clear
message with exit status 2, never as a traceback; so are faults of the
study store (``data.StoreFaultError``: a read-only or full disk...) and files
the system refuses (an ``OSError``). ``--teacher`` and ``--learner``
take ``NAME=VALUE`` with the one value grammar of ``common.overrides`` (the teacher's
``model`` and ``inconsistency`` take their words bare: ``--teacher inconsistency=regional``).
"""

from __future__ import annotations

import argparse
import errno
import math
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

from common.arguments import number_type, positive_int
from common.overrides import EXPECTED, parse_setting


@dataclass(frozen=True)
class Command:
    """A subcommand of ``icreate``."""

    name: str
    help: str
    add_arguments: Callable[[argparse.ArgumentParser], None]
    run: Callable[[argparse.Namespace], int]


_share = number_type(float, "a number between 0 and 1", lambda value: 0.0 <= value <= 1.0)
_scale = number_type(float, "a positive number", lambda value: value > 0)
_interval = number_type(float, "a finite number of seconds > 0", lambda value: math.isfinite(value) and value > 0)


def _learner_setting(text: str) -> tuple[str, object]:
    """``--learner NAME=VALUE`` (the grammar of ``common.overrides``); the names are checked by ``make_settings``."""
    try:
        return parse_setting(text)
    except ValueError as error:
        raise argparse.ArgumentTypeError(str(error)) from None


# ----------------------------------------------------------------- simulate
def _add_simulate(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--task", required=True, help="task name (cartpole, skiing, pong, enduro, ...)")
    parser.add_argument("--method", required=True, help="condition preset (ICREATe, HG-DAgger, D-TAMER, CEILing, ...)")
    parser.add_argument("--seeds", type=positive_int, default=1, help="number of seeds, runs use seeds 0..N-1")
    parser.add_argument("--episodes", type=positive_int, help="teaching episodes (default: the task's)")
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
    _add_teacher_model_and_profile(parser)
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
        type=_share,
        default=0.4,
        help="regional: share of wrong feedback judging a state in the task's region (default 0.4)",
    )
    parser.add_argument("--out", type=Path, default=Path("runs/simulate"), help="output folder (resumable)")
    parser.add_argument("--store", type=Path, help="study store to add the runs to (default: OUT/runs.sqlite)")
    parser.add_argument("--workers", type=positive_int, help="local worker processes (default: all cores)")
    parser.add_argument("--ray-address", help="run on a Ray cluster at this address ('local' starts one)")
    parser.add_argument(
        "--store-steps",
        action="store_true",
        help="keep every step in the study store, as a person's session (one process; no episodes.csv)",
    )


def _add_teacher_model_and_profile(parser: argparse.ArgumentParser) -> None:
    """``--teacher-model`` and ``--profile`` of simulated runs (defaults: the protocol's first)."""
    from session import TEACHER_MODELS

    parser.add_argument(
        "--teacher-model",
        choices=TEACHER_MODELS,
        default="paper",
        help="the simulated teacher (session.simulated; default: paper, Sect. 4.1.1's one budget of feedback)",
    )
    _add_profile(parser, "expressive", "as docs/results/protocol.md")


def _add_profile(parser: argparse.ArgumentParser, default: str, whose: str) -> None:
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


def _run_simulate(args: argparse.Namespace) -> int:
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


# ---------------------------------------------------------------- reproduce
def _add_reproduce(parser: argparse.ArgumentParser) -> None:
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
        type=_learner_setting,
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help=f"override a learner setting, e.g. aleatoric_threshold=0.5; VALUE is {EXPECTED} (repeatable)",
    )
    _add_teacher_model_and_profile(parser)
    parser.add_argument("--out", type=Path, default=Path("runs/reproduce"), help="output folder (resumable)")
    parser.add_argument("--workers", type=positive_int, help="local worker processes (default: all cores)")
    parser.add_argument("--ray-address", help="run on a Ray cluster at this address ('local' starts one)")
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


def _run_reproduce(args: argparse.Namespace) -> int:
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


# ------------------------------------------------------------ study and play
def _window(text: str) -> tuple[int, int]:
    try:
        width, height = (int(part) for part in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected WIDTHxHEIGHT such as 1280x720, got {text!r}") from None
    return width, height


def _add_app_options(parser: argparse.ArgumentParser) -> None:
    """Options of the desktop application shared by ``study`` and ``play``."""
    group = parser.add_argument_group("window and time")
    group.add_argument("--headless", action="store_true", help="SDL dummy video/audio drivers: no window, same code")
    group.add_argument("--window", type=_window, default=(1280, 720), help="logical window size (default 1280x720)")
    group.add_argument("--fullscreen", action="store_true", help="scale the window to the whole screen")
    group.add_argument("--fps", type=_scale, default=60.0, help="display frames per second (default 60)")
    group.add_argument(
        "--time-scale",
        type=_scale,
        default=1.0,
        help="app seconds per real second (e.g. 60: a 10-minute session passes in 10 s; default 1)",
    )
    group.add_argument(
        "--clock",
        choices=("wall", "stepped"),
        help="wall: real time paced at --fps; stepped: each frame advances time-scale/fps "
        "seconds, unpaced (default: stepped with --script, else wall)",
    )
    group.add_argument(
        "--frame-limit", type=positive_int, help="stop after N frames (as an interruption; default: no limit)"
    )
    group = parser.add_argument_group("teaching")
    group.add_argument(
        "--evaluation-episodes",
        type=int,
        default=3,
        help="greedy episodes of the final policy after each session, off screen (default 3)",
    )
    group.add_argument(
        "--evaluation-max-steps", type=positive_int, help="cap of an evaluation episode (default: the task's cap)"
    )
    group.add_argument(
        "--learner",
        type=_learner_setting,
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help=f"learner setting override for pilots and tests (recorded with each session), on top of the study's "
        f"learner profile; VALUE is {EXPECTED}; repeatable (default: none, the profile's settings)",
    )
    group.add_argument("--no-observations", action="store_true", help="do not store each step's observation")
    group = parser.add_argument_group("scripted participant and screenshots")
    group.add_argument("--script", action="store_true", help="a scripted participant instead of a person")
    group.add_argument("--script-seed", type=int, default=0, help="seed of the scripted participant (default 0)")
    group.add_argument(
        "--script-style",
        choices=("human_like", "tapping", "closed_loop"),
        default="human_like",
        help="how the scripted participant teaches: human_like holds correction keys over stretches and taps "
        "rewards and punishments, with late reactions, look-aways and mistakes; tapping taps one key per look; "
        "closed_loop watches the game while it holds a key and lets go when the turn is done, in a style drawn "
        "from the simulated population with --script-seed (default human_like)",
    )
    group.add_argument(
        "--mistake-rate", type=_share, default=0.2, help="share of the script's wrong feedback (default 0.2)"
    )
    group.add_argument("--script-log", type=Path, help="write what the script pressed and answered (JSON)")
    group.add_argument(
        "--script-decline-consent",
        action="store_true",
        help='the scripted participant selects "I do not agree" on the consent form (with --script)',
    )
    group.add_argument("--screenshots", type=Path, help="save the first frame of every new screen as PNG here")
    group.add_argument(
        "--screenshot-after",
        type=positive_int,
        default=1,
        help="take a screen's picture after it has been shown for N frames (default 1)",
    )


def _app_settings(args: argparse.Namespace, *, decision_rate: float | None = None, texts=None):
    from app.settings import AppSettings, DisplaySettings, LiveSettings, RunSettings, ScriptSettings
    from learner.settings import make_settings

    overrides = tuple(args.learner)
    make_settings(**dict(overrides))  # an unknown or invalid setting fails here, with the valid names
    if args.evaluation_episodes < 0:
        raise ValueError(f"--evaluation-episodes: expected a number >= 0, got {args.evaluation_episodes}")
    width, height = args.window
    return AppSettings(
        display=DisplaySettings(width=width, height=height, fps=args.fps, fullscreen=args.fullscreen),
        run=RunSettings(
            clock=args.clock or ("stepped" if args.script else "wall"),
            time_scale=args.time_scale,
            frame_limit=args.frame_limit,
            headless=args.headless,
        ),
        live=LiveSettings(
            decision_rate_hz=decision_rate,
            evaluation_episodes=args.evaluation_episodes,
            evaluation_max_steps=args.evaluation_max_steps,
            learner_overrides=overrides,
            store_observations=not args.no_observations,
        ),
        script=ScriptSettings(
            seed=args.script_seed,
            style=args.script_style,
            mistake_rate=args.mistake_rate,
            decline_consent=getattr(args, "script_decline_consent", False),
        )
        if args.script
        else None,
        screenshot_dir=args.screenshots,
        screenshot_after_frames=args.screenshot_after,
        **({"texts": texts} if texts is not None else {}),
    )


def _finish_app_run(run, args: argparse.Namespace) -> None:
    if args.script_log is not None and run.script is not None:
        run.script.record.write(args.script_log)


def _add_study(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--store",
        type=Path,
        help="the study's SQLite store, created if missing; its folder must exist (default studies/default.sqlite, "
        "with --script studies/dry-run.sqlite)",
    )
    parser.add_argument(
        "--pilot",
        action="store_true",
        help="a pilot participant: the same protocol, numbered apart from people, left out of 'icreate analyze'",
    )
    parser.add_argument(
        "--config",
        type=Path,
        help="study configuration (TOML) for a new store; must match an "
        "existing store's (default: studies/default.toml, created if missing)",
    )
    who = parser.add_mutually_exclusive_group()
    who.add_argument("--participant", metavar="ID", help="start a new participant with this id")
    who.add_argument("--new-participant", action="store_true", help="start a new participant with the next free id")
    who.add_argument("--resume", metavar="ID", help="continue a participant where they stopped")
    parser.add_argument(
        "--consent-text", type=Path, help="a text file with the consent form to show (the same as --text consent=FILE)"
    )
    parser.add_argument(
        "--text",
        action="append",
        default=[],
        metavar="NAME=FILE",
        help="replace a participant-facing text with this file, a template like the built-in one (NAME: consent, "
        "practice_instructions, teaching_instructions, end, withdrawn; placeholders such as {sessions} and "
        "{session_minutes}: see study_protocol/texts.py); repeatable",
    )
    _add_app_options(parser)


def _read_text(path: Path, flag: str) -> str:
    """A UTF-8 text file named on the command line, or one clear error naming the flag and the file."""
    try:
        return path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ValueError(f"{flag}: there is no file {path}; give the path of a text file") from None
    except OSError as error:
        raise ValueError(f"{flag}: cannot read {path}: {error.strerror or error}; give a readable text file") from None
    except UnicodeDecodeError as error:
        raise ValueError(
            f"{flag}: {path} is not UTF-8 text ({error.reason} at byte {error.start}); save it as UTF-8"
        ) from None


def _study_texts(args: argparse.Namespace):
    """The study's texts: the built-in templates, with the files of ``--consent-text`` and ``--text`` in place."""
    from study_protocol.texts import TEMPLATE_NAMES, StudyTexts

    files: dict[str, tuple[Path, str]] = {}
    if args.consent_text:
        files["consent"] = (args.consent_text, "--consent-text")
    for pair in args.text:
        name, sep, file = pair.partition("=")
        if not sep or not file:
            raise ValueError(f"--text: expected NAME=FILE such as consent=my-consent.txt, got {pair!r}")
        if name not in TEMPLATE_NAMES:
            raise ValueError(f"--text: unknown text {name!r}; the texts are {', '.join(TEMPLATE_NAMES)}")
        if name in files:
            raise ValueError(f"--text: the {name} text is given twice ({files[name][0]} and {file})")
        files[name] = (Path(file), f"--text {name}")
    overrides = {name: (_read_text(path, flag), str(path)) for name, (path, flag) in files.items()}
    return StudyTexts.with_overrides(overrides)


def _run_study(args: argparse.Namespace) -> int:
    from app.runner import run_study
    from app.study import ParticipantRequest, describe_exit

    if args.pilot and args.script:
        raise ValueError("expected at most one of --pilot and --script: a scripted participant is never a pilot")
    if args.script_decline_consent and not args.script:
        raise ValueError("--script-decline-consent: expected --script as well (it tells the scripted participant)")
    settings = _app_settings(args, texts=_study_texts(args))
    kind = "scripted" if args.script else "pilot" if args.pilot else "human"
    request = ParticipantRequest(
        new_id=args.participant, generate=args.new_participant, resume_id=args.resume, kind=kind
    )
    run = run_study(settings, store_path=args.store, config_path=args.config, request=request)
    _finish_app_run(run, args)
    declined = bool(getattr(run.flow, "declined", False))
    print(describe_exit(run.store_path, run.participant_id, run.reason, declined=declined))
    return run.exit_status


def _add_play(parser: argparse.ArgumentParser) -> None:
    from study_protocol import default_config

    parser.add_argument("--task", default="skiing", help="task name (default skiing)")
    parser.add_argument(
        "--condition", default="EAQPR", help="learner condition (PL, EQ, AQ, EAQ, EAQPR, ICREATe...; default EAQPR)"
    )
    parser.add_argument("--seed", type=int, default=0, help="agent seed (environments get child seeds; default 0)")
    parser.add_argument("--minutes", type=_scale, help="session length (default: until Escape)")
    parser.add_argument("--participant", default="demo", help="participant id to file the session under (default demo)")
    parser.add_argument(
        "--store",
        type=Path,
        default=Path("studies/play.sqlite"),
        help="store, created if missing; its folder must exist (default studies/play.sqlite)",
    )
    parser.add_argument("--decision-rate", type=_scale, help="decisions per second (default: the task's)")
    parser.add_argument(
        "--update-interval",
        type=_interval,
        metavar="SECONDS",
        help="session seconds between the agent's updates within an episode (default: at episode ends only)",
    )
    _add_profile(parser, default_config().learner_profile, "the study's")
    _add_app_options(parser)


def _run_play(args: argparse.Namespace) -> int:
    from app.play import PlayRequest
    from app.runner import run_play

    if args.seed < 0:
        raise ValueError(f"--seed: expected a number >= 0, got {args.seed}")
    settings = _app_settings(args, decision_rate=args.decision_rate)
    request = PlayRequest(
        args.condition,
        args.seed,
        args.minutes,
        args.participant,
        args.store,
        update_interval_s=args.update_interval,
        learner_profile=args.profile,
    )
    run = run_play(settings, request, args.task)
    _finish_app_run(run, args)
    print(f"icreate play: {run.reason}; session stored in {run.store_path}")
    return run.exit_status


def _add_screenshots(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--out", type=Path, default=Path("docs/screenshots"), help="folder of the PNGs (default docs/screenshots)"
    )
    parser.add_argument(
        "--config", type=Path, help="study configuration whose texts and forms are shown (default: the defaults)"
    )


def _run_screenshots(args: argparse.Namespace) -> int:
    from app.locations import read_config
    from app.screenshots import render_form_screens
    from study_protocol import check_config, default_config

    config = read_config(args.config) if args.config else check_config(default_config())
    for name, path in render_form_screens(args.out, config).items():
        print(f"{name}: {path}")
    return 0


COMMANDS: list[Command] = [
    Command("simulate", "learning runs with a simulated teacher", _add_simulate, _run_simulate),
    Command("reproduce", "reproduce a table or figure of the paper", _add_reproduce, _run_reproduce),
    Command(
        "study",
        "run the user study app (setup, consent, practice, five sessions, questionnaires)",
        _add_study,
        _run_study,
    ),
    Command("play", "free teaching with the study's screen and keys, without the protocol", _add_play, _run_play),
    Command(
        "participants",
        "the experimenter's list of a study's participants; withdraw, exclude, erase, note",
        lambda parser: __import__("data.experimenter", fromlist=["add_participants_arguments"]).add_participants_arguments(
            parser
        ),
        lambda args: __import__("data.experimenter", fromlist=["run_participants"]).run_participants(args),
    ),
    Command(
        "export",
        "every record of a study store as long-format CSV and Parquet tables",
        lambda parser: __import__("data.experimenter", fromlist=["add_export_arguments"]).add_export_arguments(parser),
        lambda args: __import__("data.experimenter", fromlist=["run_export"]).run_export(args),
    ),
    Command(
        "screenshots",
        "save PNGs of the consent and the forms' screens (demographics, comment, ranking, open question), headless",
        _add_screenshots,
        _run_screenshots,
    ),
    Command(
        "analyze",
        "experimenter analysis of a study store: completeness, Table 5, statistics, figures",
        lambda parser: __import__("data.analysis.command", fromlist=["add_arguments"]).add_arguments(parser),
        lambda args: __import__("data.analysis.command", fromlist=["run"]).run(args),
    ),
]


class _Version(argparse.Action):
    """``--version``: the installed version and the git commit of the source, looked up only when asked."""

    def __init__(self, option_strings: Sequence[str], dest: str = argparse.SUPPRESS, **kwargs) -> None:
        super().__init__(option_strings, dest, nargs=0, default=argparse.SUPPRESS, **kwargs)

    def __call__(self, parser, namespace, values, option_string=None) -> None:
        from data.provenance import git_commit, package_version

        commit = git_commit()
        sys.stdout.write(f"icreate {package_version()}" + (f" (commit {commit})" if commit else "") + "\n")
        parser.exit()


def build_parser() -> argparse.ArgumentParser:
    """The parser of every subcommand."""
    parser = argparse.ArgumentParser(prog="icreate", description="ICREATe: interactive learning from people.")
    parser.add_argument("--version", action=_Version, help="show the version (and git commit) and exit")
    subparsers = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for command in COMMANDS:
        sub = subparsers.add_parser(command.name, help=command.help, description=command.help)
        command.add_arguments(sub)
        sub.set_defaults(_run=command.run)
    return parser


def describe_os_error(error: OSError) -> str:
    """An operating-system error as one line: what failed on which file, and what to do."""
    where = f" {error.filename}" if error.filename else ""
    what = error.strerror or str(error)
    if error.errno in (errno.ENOSPC, errno.EDQUOT):
        advice = "free some space or use another disk; files written before are kept"
    elif error.errno in (errno.EROFS, errno.EACCES, errno.EPERM):
        advice = "make it writable or choose another place; files written before are kept"
    elif error.errno == errno.ENOENT:
        advice = "check the path"
    else:
        advice = "files written before are kept"
    return f"{what}:{where} ({advice})"


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``icreate`` console command."""
    args = build_parser().parse_args(argv)
    try:
        return args._run(args)
    except (ValueError, KeyError) as error:  # user-fixable input: one clear line
        message = error.args[0] if error.args else str(error)
        print(f"icreate {args.command}: error: {message}", file=sys.stderr)
        return 2
    except OSError as error:  # a file or folder the system refused: one clear line too
        if error.errno is None:
            raise
        print(f"icreate {args.command}: error: {describe_os_error(error)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"icreate {args.command}: interrupted; finished runs are kept, rerun to resume", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
