"""The store's participants and their phase attempts: registered, moved on, withdrawn, finished, erased.

The records are stored as given: choosing a participant's id, index and order,
and which phase attempt begins, is the ledger's (``data.ledger.StudyLedger``).
The record families (this one, ``participants``, ``sessions``, ``forms``, ``events``) are
parts of the one ``StudyStore`` (``data.store.study_store``) and call each other
through it.
"""

from __future__ import annotations

import sqlite3
from collections.abc import Iterable

import data.errors as errors
from data.records import EventRecord, ParticipantRecord, PhaseAttempt
from data.store.core import StoreCore
from data.store.rows import INSERT_PARTICIPANT, PARTICIPANT_COLUMNS, SELECT_PARTICIPANTS, record_row
from study_protocol import ParticipantSchedule


class ParticipantRecords(StoreCore):
    """Participants (with a person's schedule) and phase attempts."""

    def append_participant(
        self, record: ParticipantRecord, schedule: ParticipantSchedule | None = None
    ) -> ParticipantRecord:
        """Commit a new participant, with a person's ``schedule`` (order, positions, seeds) fixed now.

        The record is stored as given: choosing the id, the index and the order is
        the ledger's (``StudyLedger.add_participant``).
        """
        self._require_writable()
        if (record.kind != "simulated") != (schedule is not None):
            raise errors.RecordError(
                f"participant {record.participant_id!r}: expected a schedule for a person, a pilot or a scripted "
                "participant and none "
                f"for a simulated one, got kind {record.kind!r} and {'a' if schedule else 'no'} schedule"
            )
        fixed = (record.participant_index, record.order_id, record.practice_seed)
        if schedule is not None and (schedule.participant_index, schedule.order_id, schedule.practice_seed) != fixed:
            raise errors.RecordError(
                f"participant {record.participant_id!r}: expected a schedule with (index, order id, practice seed) "
                f"{fixed}, got {(schedule.participant_index, schedule.order_id, schedule.practice_seed)}"
            )
        with self._transaction(f"storing participant {record.participant_id!r}") as connection:
            try:
                connection.execute(INSERT_PARTICIPANT, record_row(record, PARTICIPANT_COLUMNS))
                if schedule is not None:
                    connection.executemany(
                        "INSERT INTO assignments (participant_id, position, condition, seed) VALUES (?, ?, ?, ?)",
                        [
                            (record.participant_id, p, c, s)
                            for p, (c, s) in enumerate(zip(schedule.conditions, schedule.seeds, strict=True), start=1)
                        ],
                    )
            except sqlite3.IntegrityError as error:
                raise errors.RecordError(f"participant {record.participant_id!r} cannot be stored: {error}") from error
        return record

    def set_participant_status(self, participant_id: str, status: str, *, event: EventRecord | None = None) -> None:
        """Commit a participant's new status ('withdrawn', 'finished'), with ``event`` in the same transaction."""
        self._require_writable()
        pid = self.participant(participant_id).participant_id
        with self._transaction(f"storing the status {status!r} of participant {pid!r}"):
            self._update_participant_status(pid, status)
            if event is not None:
                self._insert_event(event)

    def erase_participant(self, participant_id: str, *, event: EventRecord) -> dict[str, int]:
        """Delete what a participant did, keep their row as 'erased' and commit ``event`` (the audit record) with it.

        The one deletion the store makes (a person's right to erasure): their answers
        (free text and rankings included) and forms, sessions with their steps (and step audits) and episodes,
        phase attempts and events
        (experimenter notes and reasons included) go, in one transaction; the
        participant row (index, order, seeds) and their assignments stay, so the next
        person still gets the next order and the balance of the Latin square is kept.
        Deleted content is overwritten (``secure_delete``) and the write-ahead log is
        truncated after the commit, so the data do not linger in free pages of the
        file. Returns the rows deleted per table, and ``wal_checkpoint_busy`` = 1 when
        a reader kept the log from being truncated (it is at its next checkpoint).
        """
        self._require_writable()
        pid = self.participant(participant_id).participant_id
        sessions = "SELECT session_id FROM sessions WHERE participant_id = :pid"
        own_forms = "SELECT form_id FROM forms WHERE participant_id = :pid"
        statements = {
            "answers": f"DELETE FROM answers WHERE form_id IN ({own_forms})",
            "text_answers": f"DELETE FROM text_answers WHERE form_id IN ({own_forms})",
            "forms": "DELETE FROM forms WHERE participant_id = :pid",
            "events": f"DELETE FROM events WHERE participant_id = :pid OR session_id IN ({sessions})",
            "step_audits": f"DELETE FROM step_audits WHERE session_id IN ({sessions})",
            "steps": f"DELETE FROM steps WHERE session_id IN ({sessions})",
            "episodes": f"DELETE FROM episodes WHERE session_id IN ({sessions})",
            "sessions": "DELETE FROM sessions WHERE participant_id = :pid",
            "phases": "DELETE FROM phases WHERE participant_id = :pid",
        }
        deleted: dict[str, int] = {}
        own = {row[0] for row in self._connection.execute(sessions, {"pid": pid})}
        self._connection.execute("PRAGMA secure_delete = ON")
        try:
            with self._transaction(f"erasing the data of participant {pid!r}") as connection:
                for table, sql in statements.items():
                    deleted[table] = connection.execute(sql, {"pid": pid}).rowcount
                self._update_participant_status(pid, "erased")
                self._insert_event(event)
        finally:
            self._connection.execute("PRAGMA secure_delete = OFF")
        try:
            busy = self._connection.execute("PRAGMA wal_checkpoint(TRUNCATE)").fetchone()[0]
        except sqlite3.Error as error:
            self._raise(error, f"truncating the write-ahead log after erasing participant {pid!r}")
        self._running -= own
        return deleted | {"wal_checkpoint_busy": int(busy)}

    def _update_participant_status(self, participant_id: str, status: str) -> None:
        try:
            self._connection.execute(
                "UPDATE participants SET status = ? WHERE participant_id = ?", (status, participant_id)
            )
        except sqlite3.IntegrityError as error:
            raise errors.RecordError(
                f"participant {participant_id!r}: status {status!r} cannot be stored: {error}"
            ) from error

    def participant(self, participant_id: str) -> ParticipantRecord:
        """The participant with this id (ignoring case)."""
        self._require_open()
        row = self._connection.execute(f"{SELECT_PARTICIPANTS} WHERE participant_id = ?", (participant_id,)).fetchone()
        if row is None:
            raise errors.UnknownRecordError(f"no participant {participant_id!r} in {self.path}")
        return ParticipantRecord(*row)

    def participants(self) -> tuple[ParticipantRecord, ...]:
        """Every participant: people in index order, then pilots, then scripted participants, then simulated ones."""
        self._require_open()
        rows = self._connection.execute(
            f"{SELECT_PARTICIPANTS} ORDER BY CASE kind WHEN 'human' THEN 0 WHEN 'pilot' THEN 1 "
            "WHEN 'scripted' THEN 2 ELSE 3 END, participant_index, created_wall"
        )
        return tuple(ParticipantRecord(*row) for row in rows)

    def schedule(self, participant_id: str) -> ParticipantSchedule:
        """The order, positions and seeds recorded for a person, a pilot or a scripted participant at registration."""
        participant = self.participant(participant_id)
        if participant.kind == "simulated":
            raise errors.StoreStateError(f"participant {participant.participant_id!r} is simulated and has no schedule")
        rows = self._connection.execute(
            "SELECT condition, seed FROM assignments WHERE participant_id = ? ORDER BY position",
            (participant.participant_id,),
        ).fetchall()
        return ParticipantSchedule(
            participant_index=participant.participant_index,
            order_id=participant.order_id,
            conditions=tuple(c for c, _ in rows),
            seeds=tuple(s for _, s in rows),
            practice_seed=participant.practice_seed,
        )

    # ------------------------------------------------------------------ phase attempts

    def start_phase_attempt(
        self, attempt: PhaseAttempt, *, interrupted_sessions: Iterable[int] = (), event: EventRecord | None = None
    ) -> None:
        """Commit a phase attempt that begins now; close ``interrupted_sessions`` and log ``event`` with it.

        Which attempt this is, and whether it redoes an earlier one, is the ledger's
        to say (``StudyLedger.begin_phase``).
        """
        self._require_writable()
        if attempt.status != "started":
            raise errors.RecordError(
                f"PhaseAttempt.status: expected 'started' for a phase attempt that begins, got {attempt.status!r}"
            )
        interrupted = tuple(int(s) for s in interrupted_sessions)
        for session_id in interrupted:
            self._require_running(session_id)
        with self._transaction(
            f"beginning attempt {attempt.attempt} at phase {attempt.phase_id!r} of participant {attempt.participant_id!r}"
        ) as connection:
            try:
                connection.execute(
                    "INSERT INTO phases (participant_id, phase_id, attempt, kind, status, started_wall) "
                    "VALUES (?, ?, ?, ?, 'started', ?)",
                    (attempt.participant_id, attempt.phase_id, attempt.attempt, attempt.kind, attempt.started_wall),
                )
            except sqlite3.IntegrityError as error:
                raise errors.RecordError(
                    f"attempt {attempt.attempt} at phase {attempt.phase_id!r} of participant "
                    f"{attempt.participant_id!r} cannot be stored: {error}"
                ) from error
            for session_id in interrupted:
                self._mark_interrupted(session_id)
            if event is not None:
                self._insert_event(event)
        self._running.difference_update(interrupted)

    def complete_phase_attempt(
        self,
        participant_id: str,
        phase_id: str,
        attempt: int,
        *,
        wall_time: float | None = None,
        participant_status: str | None = None,
    ) -> None:
        """Commit that a begun phase attempt is completed; with ``participant_status`` set in the same transaction."""
        self._require_writable()
        with self._transaction(
            f"completing attempt {attempt} at phase {phase_id!r} of participant {participant_id!r}"
        ) as connection:
            cursor = connection.execute(
                "UPDATE phases SET status = 'completed', ended_wall = ? WHERE participant_id = ? AND phase_id = ? "
                "AND attempt = ? AND status = 'started'",
                (self.now(wall_time), participant_id, phase_id, attempt),
            )
            if cursor.rowcount != 1:
                raise errors.StoreStateError(
                    f"participant {participant_id!r} has no begun attempt {attempt} at phase {phase_id!r} to complete"
                )
            if participant_status is not None:
                self._update_participant_status(participant_id, participant_status)

    def phase_history(self, participant_id: str) -> tuple[PhaseAttempt, ...]:
        """Every phase attempt of the participant, in the order they were begun."""
        pid = self.participant(participant_id).participant_id
        rows = self._connection.execute(
            "SELECT phase_id, attempt, kind, started_wall, status, ended_wall FROM phases "
            "WHERE participant_id = ? ORDER BY rowid",
            (pid,),
        )
        return tuple(
            PhaseAttempt(pid, phase_id, attempt, kind, started, status, ended)
            for phase_id, attempt, kind, started, status, ended in rows
        )
