"""The ``icreate`` command line: one subcommand per job, each package's commands beside its code.

``COMMANDS`` registers each subcommand: a name, a help line, a function that adds its
arguments to a parser and one that runs it. The experiments' commands are in
``experiments.command`` (simulate, reproduce), the app's in ``app.commands`` (study,
play, screenshots), the study store's in ``data.experimenter`` (participants,
export) and ``data.analysis.command`` (analyze). Errors a user can fix (an unknown
task, method or table, a bad number) are printed as one clear message with exit
status 2, never as a traceback; so are faults of the study store
(``data.StoreFaultError``: a read-only or full disk...) and files the system refuses
(an ``OSError``).
"""

from __future__ import annotations

import argparse
import errno
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from app import check
from app import commands as app_commands
from data import experimenter
from data.analysis import command as analysis
from experiments import command as experiments


@dataclass(frozen=True)
class Command:
    """A subcommand of ``icreate``."""

    name: str
    help: str
    add_arguments: Callable[[argparse.ArgumentParser], None]
    run: Callable[[argparse.Namespace], int]


COMMANDS: list[Command] = [
    Command("simulate", experiments.SIMULATE_HELP, experiments.add_simulate_arguments, experiments.run_simulate),
    Command("reproduce", experiments.REPRODUCE_HELP, experiments.add_reproduce_arguments, experiments.run_reproduce),
    Command("study", app_commands.STUDY_HELP, app_commands.add_study_arguments, app_commands.run_study),
    Command("play", app_commands.PLAY_HELP, app_commands.add_play_arguments, app_commands.run_play),
    Command(
        "participants",
        experimenter.PARTICIPANTS_HELP,
        experimenter.add_participants_arguments,
        experimenter.run_participants,
    ),
    Command("export", experimenter.EXPORT_HELP, experimenter.add_export_arguments, experimenter.run_export),
    Command(
        "screenshots",
        app_commands.SCREENSHOTS_HELP,
        app_commands.add_screenshots_arguments,
        app_commands.run_screenshots,
    ),
    Command("analyze", analysis.HELP, analysis.add_arguments, analysis.run),
    Command("check", check.CHECK_HELP, check.add_check_arguments, check.run_check),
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
