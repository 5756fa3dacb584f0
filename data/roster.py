"""The experimenter's list of a study's participants: kind, status, order, progress, exclusion and notes.

``roster`` reads a store (read-only is enough) into one ``RosterLine`` per
participant; ``format_roster`` lays the lines out as the text table that
``icreate participants STORE`` prints. Progress comes from the ledger (the phase
plan rebuilt from the recorded attempts), exclusions and notes from the
experimenter's events (``StudyLedger.exclude`` and ``note``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from data.ledger import STUDY_KINDS, StudyLedger
from data.store import StudyStore


@dataclass(frozen=True, slots=True)
class RosterLine:
    """One participant as the experimenter's list shows them."""

    participant_id: str
    kind: str
    """'human', 'pilot', 'scripted' or 'simulated'."""
    status: str
    """'active', 'withdrawn', 'finished' or 'erased'."""
    order_id: int | None
    """Row of the Latin square (None for a simulated participant)."""
    completed: int
    """Phases of the plan completed (0 for a simulated participant)."""
    phases: int
    """Phases in the plan (0 for a simulated participant)."""
    current: str
    """The phase they continue at ("-" when none is left, withdrawn or erased)."""
    excluded: str
    """The reason of their exclusion from the analysis ("" when not excluded)."""
    withdraw_reason: str
    """The reason of their withdrawal ("" when not withdrawn)."""
    notes: int
    """Experimenter's notes kept about them."""

    @property
    def progress(self) -> str:
        """"completed/phases" of the plan ("-" for a simulated participant)."""
        return f"{self.completed}/{self.phases}" if self.phases else "-"


def roster(store: StudyStore) -> tuple[RosterLine, ...]:
    """Every participant of ``store``, people first (the store's order)."""
    ledger = StudyLedger(store)
    exclusions = ledger.exclusions()
    reasons = {e.participant_id: str(e.payload.get("reason", "")) for e in store.events(kind="withdrawn")}
    notes: dict[str, int] = {}
    for event in store.events(kind="experimenter_note"):
        notes[event.participant_id] = notes.get(event.participant_id, 0) + 1
    lines = []
    for participant in store.participants():
        pid = participant.participant_id
        completed, phases, current = 0, 0, "-"
        if participant.kind in STUDY_KINDS and store.config is not None:
            progress = ledger.progress(pid)
            completed, phases = progress.completed, len(progress.plan)
            if progress.current is not None:
                current = progress.current.id + (" (started)" if progress.redoing else "")  # under way, or to be redone
        lines.append(
            RosterLine(
                pid,
                participant.kind,
                participant.status,
                participant.order_id,
                completed,
                phases,
                current,
                exclusions.get(pid, ""),
                reasons.get(pid, "") if participant.status == "withdrawn" else "",
                notes.get(pid, 0),
            )
        )
    return tuple(lines)


ROSTER_HEADER = ("id", "kind", "status", "order", "progress", "next phase", "notes", "excluded / withdrawn because")


def format_roster(lines: Sequence[RosterLine]) -> str:
    """The lines as an aligned text table with a header ("no participants yet" for none)."""
    if not lines:
        return "no participants yet"
    rows = [ROSTER_HEADER]
    for line in lines:
        why = "; ".join(
            part
            for part in (
                f"excluded: {line.excluded}" if line.excluded else "",
                f"withdrawn: {line.withdraw_reason}" if line.withdraw_reason else "",
            )
            if part
        )
        order = "-" if line.order_id is None else f"#{line.order_id}"
        rows.append(
            (line.participant_id, line.kind, line.status, order, line.progress, line.current, str(line.notes), why)
        )
    widths = [max(len(row[i]) for row in rows) for i in range(len(ROSTER_HEADER) - 1)]
    return "\n".join(
        "  ".join([*(cell.ljust(width) for cell, width in zip(row[:-1], widths, strict=True)), row[-1]]).rstrip()
        for row in rows
    )
