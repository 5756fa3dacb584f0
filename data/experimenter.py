"""The experimenter's commands on a study store: ``icreate participants`` and ``icreate export``.

``icreate participants STORE`` lists every participant (``data.roster``); one of
``--withdraw ID --reason TEXT``, ``--exclude ID --reason TEXT``, ``--erase ID
--reason TEXT`` or ``--note ID TEXT`` changes one, through the ledger, with an
event that keeps the time and the reason. Erasing deletes the person's data
(``StudyStore.erase_participant``): it asks to type the id to confirm, or takes
``--yes`` (scripts); without a terminal and without ``--yes`` it refuses.
``icreate export STORE --out DIR`` writes every record as CSV and Parquet
(``data.export_records``). A store another program writes is refused for the
changes (its lock), never for the list or the export (read-only).

Importing this module is cheap (argparse and pathlib); the store is imported when a command runs.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path

PARTICIPANTS_HELP = "the experimenter's list of a study's participants; withdraw, exclude, erase, note"
EXPORT_HELP = "every record of a study store as long-format CSV and Parquet tables"


def add_participants_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``icreate participants``."""
    parser.add_argument("store", type=Path, metavar="STORE", help="the study store (SQLite file)")
    action = parser.add_mutually_exclusive_group()
    action.add_argument("--withdraw", metavar="ID", help="withdraw a participant (nothing more is recorded for them)")
    action.add_argument("--exclude", metavar="ID", help="exclude a participant from 'icreate analyze' (data kept)")
    action.add_argument(
        "--erase",
        metavar="ID",
        help="erase a participant's answers, sessions, steps and free text on request; their order slot and an "
        "audit event stay (asks for confirmation)",
    )
    action.add_argument("--note", nargs=2, metavar=("ID", "TEXT"), help="keep an experimenter's note about a participant")
    parser.add_argument("--reason", metavar="TEXT", help="why (required with --withdraw, --exclude and --erase)")
    parser.add_argument("--yes", action="store_true", help="erase without asking (for scripts)")


def add_export_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``icreate export``."""
    parser.add_argument("store", type=Path, metavar="STORE", help="the study store (SQLite file)")
    parser.add_argument(
        "--out", type=Path, required=True, metavar="DIR", help="a new folder for the tables (never overwritten)"
    )


def _ask(prompt: str) -> str | None:
    """The experimenter's typed answer, or None without a terminal to ask at."""
    if not sys.stdin.isatty():
        return None
    try:
        return input(prompt)
    except EOFError:
        return None


def _confirm_erase(participant_id: str, counts: dict[str, int], ask: Callable[[str], str | None]) -> None:
    """Ask to type the id; ``ValueError`` (nothing erased) unless it is typed exactly."""
    what = ", ".join(f"{n} {name}" for name, n in counts.items())
    answer = ask(
        f"Erase every answer, session, step and note of {participant_id} ({what})? This cannot be undone.\n"
        f"Type {participant_id} to erase, anything else to keep: "
    )
    if answer is None:
        raise ValueError(f"--erase {participant_id}: asks for confirmation at a terminal; add --yes to erase without")
    if answer.strip() != participant_id:
        raise ValueError(f"--erase {participant_id}: not confirmed (typed {answer.strip()!r}); nothing was erased")


def run_participants(args: argparse.Namespace, *, ask: Callable[[str], str | None] = _ask) -> int:
    """List the participants, or make the one change asked for; 0 when done."""
    from data.ledger import StudyLedger
    from data.roster import format_roster, roster
    from data.store import StudyStore
    from data.timing import flagged_sessions, format_flagged

    change = next((flag for flag in ("withdraw", "exclude", "erase") if getattr(args, flag)), None)
    if change is None and args.note is None:
        if args.reason or args.yes:
            raise ValueError("--reason and --yes go with --withdraw, --exclude or --erase")
        with StudyStore.open(args.store, read_only=True) as store:
            print(format_roster(roster(store)))
            flagged = format_flagged(flagged_sessions(store))
        if flagged:
            print(flagged)
        return 0
    if change is not None and not (args.reason and args.reason.strip()):
        raise ValueError(f"--{change}: expected --reason TEXT (it is kept with the change)")
    if change is None and args.reason:
        raise ValueError("--note: the note is its own text; --reason goes with --withdraw, --exclude or --erase")
    if args.yes and change != "erase":
        raise ValueError("--yes goes with --erase only")
    asked = args.note[0] if args.note is not None else getattr(args, change)
    with StudyStore.open(args.store, read_only=True) as reader:  # refusals before the store is opened for writing
        participant_id = reader.participant(asked).participant_id
        StudyLedger(reader).check_change(participant_id, change or "note")
        if change == "erase" and not args.yes:
            _confirm_erase(participant_id, StudyLedger(reader).erase_counts(participant_id), ask)
    with StudyStore.open(args.store) as store:
        ledger = StudyLedger(store)
        if args.note is not None:
            event = ledger.note(participant_id, args.note[1])
            print(f"note {event.event_id} kept about {event.participant_id}")
            return 0
        if change == "withdraw":
            ledger.withdraw(participant_id, reason=args.reason)
            print(f"{participant_id} withdrawn ({args.reason}); nothing more is recorded for them")
        elif change == "exclude":
            ledger.exclude(participant_id, reason=args.reason)
            print(f"{participant_id} excluded from the analysis ({args.reason}); their data are kept")
        else:
            deleted = ledger.erase(participant_id, reason=args.reason)
            busy = deleted.pop("wal_checkpoint_busy")
            summary = ", ".join(f"{n} {table}" for table, n in deleted.items())
            print(f"{participant_id} erased ({summary} deleted); the order slot and an audit event are kept")
            if busy:
                print(
                    "note: another program was reading the store, so its write-ahead log still holds the erased "
                    "pages until the next checkpoint (close the readers and run any command on the store)",
                    file=sys.stderr,
                )
    return 0


def run_export(args: argparse.Namespace) -> int:
    """Write every table of the store into ``--out``; 0 when written."""
    from data.export_records import write_record_tables
    from data.store import StudyStore

    with StudyStore.open(args.store, read_only=True) as store:
        paths = write_record_tables(store, args.out)
    print(f"export: {len(paths) - 1} files (CSV and Parquet) and {paths['manifest'].name} in {args.out}")
    return 0
