"""The app's own commands: ``icreate study``, ``icreate play`` and ``icreate screenshots``.

``study`` runs the user study (setup, consent, practice, the teaching sessions,
questionnaires) for a person or a scripted participant; ``play`` one free teaching
session with the study's screen and keys, without the protocol; ``screenshots``
saves PNGs of the consent and the forms' screens, headless. Their window, time,
teaching and script options are parsed here into ``app.settings.AppSettings``
(``app_settings``); pygame and the learner are imported when a command runs.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from common.arguments import positive_int, positive_number, seconds_interval, setting_pair, share
from common.overrides import EXPECTED
from experiments.command import add_profile

STUDY_HELP = "run the user study app (setup, consent, practice, five sessions, questionnaires)"
PLAY_HELP = "free teaching with the study's screen and keys, without the protocol"
SCREENSHOTS_HELP = (
    "save PNGs of the consent and the forms' screens (demographics, comment, ranking, open question), headless"
)


def _window(text: str) -> tuple[int, int]:
    try:
        width, height = (int(part) for part in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected WIDTHxHEIGHT such as 1280x720, got {text!r}") from None
    return width, height


def add_app_options(parser: argparse.ArgumentParser) -> None:
    """Options of the desktop application shared by ``study`` and ``play``."""
    group = parser.add_argument_group("window and time")
    group.add_argument("--headless", action="store_true", help="SDL dummy video/audio drivers: no window, same code")
    group.add_argument("--window", type=_window, default=(1280, 720), help="logical window size (default 1280x720)")
    group.add_argument("--fullscreen", action="store_true", help="scale the window to the whole screen")
    group.add_argument("--fps", type=positive_number, default=60.0, help="display frames per second (default 60)")
    group.add_argument(
        "--time-scale",
        type=positive_number,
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
        type=setting_pair,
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
        "--mistake-rate", type=share, default=0.2, help="share of the script's wrong feedback (default 0.2)"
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


def app_settings(args: argparse.Namespace, *, decision_rate: float | None = None, texts=None):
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


def add_study_arguments(parser: argparse.ArgumentParser) -> None:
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
    add_app_options(parser)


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


def run_study(args: argparse.Namespace) -> int:
    from app.runner import run_study as run_app_study
    from app.study import ParticipantRequest, describe_exit

    if args.pilot and args.script:
        raise ValueError("expected at most one of --pilot and --script: a scripted participant is never a pilot")
    if args.script_decline_consent and not args.script:
        raise ValueError("--script-decline-consent: expected --script as well (it tells the scripted participant)")
    settings = app_settings(args, texts=_study_texts(args))
    kind = "scripted" if args.script else "pilot" if args.pilot else "human"
    request = ParticipantRequest(
        new_id=args.participant, generate=args.new_participant, resume_id=args.resume, kind=kind
    )
    run = run_app_study(settings, store_path=args.store, config_path=args.config, request=request)
    _finish_app_run(run, args)
    declined = bool(getattr(run.flow, "declined", False))
    print(describe_exit(run.store_path, run.participant_id, run.reason, declined=declined))
    return run.exit_status


def add_play_arguments(parser: argparse.ArgumentParser) -> None:
    from study_protocol import default_config

    parser.add_argument("--task", default="skiing", help="task name (default skiing)")
    parser.add_argument(
        "--condition", default="EAQPR", help="learner condition (PL, EQ, AQ, EAQ, EAQPR, ICREATe...; default EAQPR)"
    )
    parser.add_argument("--seed", type=int, default=0, help="agent seed (environments get child seeds; default 0)")
    parser.add_argument("--minutes", type=positive_number, help="session length (default: until Escape)")
    parser.add_argument("--participant", default="demo", help="participant id to file the session under (default demo)")
    parser.add_argument(
        "--store",
        type=Path,
        default=Path("studies/play.sqlite"),
        help="store, created if missing; its folder must exist (default studies/play.sqlite)",
    )
    parser.add_argument("--decision-rate", type=positive_number, help="decisions per second (default: the task's)")
    parser.add_argument(
        "--update-interval",
        type=seconds_interval,
        metavar="SECONDS",
        help="session seconds between the agent's updates within an episode (default: at episode ends only)",
    )
    add_profile(parser, default_config().learner_profile, "the study's")
    add_app_options(parser)


def run_play(args: argparse.Namespace) -> int:
    from app.play import PlayRequest
    from app.runner import run_play as run_app_play

    if args.seed < 0:
        raise ValueError(f"--seed: expected a number >= 0, got {args.seed}")
    settings = app_settings(args, decision_rate=args.decision_rate)
    request = PlayRequest(
        args.condition,
        args.seed,
        args.minutes,
        args.participant,
        args.store,
        update_interval_s=args.update_interval,
        learner_profile=args.profile,
    )
    run = run_app_play(settings, request, args.task)
    _finish_app_run(run, args)
    print(f"icreate play: {run.reason}; session stored in {run.store_path}")
    return run.exit_status


def add_screenshots_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--out", type=Path, default=Path("docs/screenshots"), help="folder of the PNGs (default docs/screenshots)"
    )
    parser.add_argument(
        "--config", type=Path, help="study configuration whose texts and forms are shown (default: the defaults)"
    )


def run_screenshots(args: argparse.Namespace) -> int:
    from app.locations import read_config
    from app.screenshots import render_form_screens
    from study_protocol import check_config, default_config

    config = read_config(args.config) if args.config else check_config(default_config())
    for name, path in render_form_screens(args.out, config).items():
        print(f"{name}: {path}")
    return 0
