"""The store's events: what happened, when, to whom, with a JSON payload (consent, pause, window close...).

An event is committed at once, or in the transaction of the record it goes with
(a participant's new status, an interrupted session, an erasure's audit record).
The record families (this one, ``participants``, ``sessions``, ``forms``, ``events``) are
parts of the one ``StudyStore`` (``data.store.study_store``) and call each other
through it.
"""

from __future__ import annotations

import json
import sqlite3

import data.errors as errors
from data.records import EventRecord, to_json
from data.store.core import StoreCore
from data.store.rows import optional_float, optional_int


class EventRecords(StoreCore):
    """Events, in the order they were stored."""

    def _insert_event(self, event: EventRecord) -> int:
        cursor = self._connection.execute(
            "INSERT INTO events (kind, wall_time, monotonic_time, participant_id, session_id, payload) "
            "VALUES (?, ?, ?, ?, ?, ?)",
            (
                event.kind,
                float(event.wall_time),
                optional_float(event.monotonic_time),
                event.participant_id,
                optional_int(event.session_id),
                to_json(event.payload),
            ),
        )
        return int(cursor.lastrowid)

    def log_event(self, event: EventRecord) -> int:
        """Commit an event now (consent, pause, resume, window close...); returns its id."""
        self._require_writable()
        with self._transaction(f"storing the event {event.kind!r}"):
            try:
                return self._insert_event(event)
            except sqlite3.IntegrityError as error:
                raise errors.RecordError(f"event {event.kind!r} cannot be stored: {error}") from error

    def events(self, participant_id: str | None = None, kind: str | None = None) -> tuple[EventRecord, ...]:
        """Stored events in order, filtered by participant and/or kind."""
        self._require_open()
        clauses, params = [], []
        if participant_id is not None:
            clauses.append("participant_id = ?")
            params.append(self.participant(participant_id).participant_id)
        if kind is not None:
            clauses.append("kind = ?")
            params.append(kind)
        where = f" WHERE {' AND '.join(clauses)}" if clauses else ""
        rows = self._connection.execute(
            "SELECT kind, wall_time, participant_id, session_id, monotonic_time, payload, event_id FROM events"
            f"{where} ORDER BY event_id",
            params,
        )
        return tuple(EventRecord(k, w, p, s, m, json.loads(payload), e) for k, w, p, s, m, payload, e in rows)
