"""The store's sessions and what happens in them: steps (with a simulated run's step audits) and episodes.

A session starts 'running' and takes records only while it runs; it ends as
'completed' or 'interrupted' (also when a crash left it running, at the next
opening for writing). A step and its audit are committed on their own as they
come and synced within the interval, an episode is synced at once (an episode end
often precedes a pause). A completed teaching session may still take its
evaluation episodes (evaluated in the background after its end).
The record families (this one, ``participants``, ``sessions``, ``forms``, ``events``) are
parts of the one ``StudyStore`` (``data.store.study_store``) and call each other
through it.
"""

from __future__ import annotations

import sqlite3
from collections.abc import Iterable

import data.errors as errors
from data.records import EPISODE_COLUMNS, EpisodeRecord, SessionRecord, StepAuditRecord, StepRecord, to_json
from data.store.core import StoreCore
from data.store.rows import (
    INSERT_EPISODE,
    INSERT_STEP,
    INSERT_STEP_AUDIT,
    SELECT_SESSIONS,
    STEP_AUDIT_COLUMNS,
    STEP_COLUMNS,
    audit_from_row,
    audit_row,
    episode_from_row,
    optional_int,
    record_row,
    session_from_row,
    step_from_row,
    step_row,
)


class SessionRecords(StoreCore):
    """Sessions, their steps and step audits, and their episodes."""

    def start_session(self, record: SessionRecord) -> int:
        """Record a session that starts now (a simulated run, or any session built by the caller); its id."""
        self._require_writable()
        participant = self.participant(record.participant_id)
        if record.status != "running":
            raise errors.RecordError(
                f"SessionRecord.status: expected 'running' for a new session, got {record.status!r}"
            )
        with self._transaction(f"starting a session of participant {participant.participant_id!r}") as connection:
            cursor = connection.execute(
                "INSERT INTO sessions (participant_id, kind, task, condition, seed, position, order_id, phase_id, "
                "attempt, settings, status, started_wall) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, 'running', ?)",
                (
                    participant.participant_id,
                    record.kind,
                    record.task,
                    record.condition,
                    optional_int(record.seed),
                    optional_int(record.position),
                    optional_int(record.order_id),
                    record.phase_id,
                    record.attempt,
                    to_json(record.settings),
                    record.started_wall,
                ),
            )
        session_id = int(cursor.lastrowid)
        self._running.add(session_id)
        return session_id

    def end_session(self, session_id: int, *, status: str = "completed", wall_time: float | None = None) -> None:
        """Close a running session as 'completed' or 'interrupted'."""
        self._require_writable()
        if status not in ("completed", "interrupted"):
            raise errors.RecordError(f"end_session: expected status 'completed' or 'interrupted', got {status!r}")
        self._require_running(session_id)
        with self._transaction(f"ending session {session_id}") as connection:
            connection.execute(
                "UPDATE sessions SET status = ?, ended_wall = ? WHERE session_id = ?",
                (status, self.now(wall_time), session_id),
            )
        self._running.discard(session_id)

    def _mark_interrupted(self, session_id: int) -> None:
        self._connection.execute("UPDATE sessions SET status = 'interrupted' WHERE session_id = ?", (session_id,))

    def _require_running(self, session_id: int) -> None:
        if session_id not in self._running:
            row = self._connection.execute(
                "SELECT status FROM sessions WHERE session_id = ?", (int(session_id),)
            ).fetchone()
            state = "does not exist" if row is None else f"is {row[0]}"
            raise errors.StoreStateError(f"session {session_id} {state}; records go to running sessions only")

    def session(self, session_id: int) -> SessionRecord:
        """The session with this id."""
        self._require_open()
        row = self._connection.execute(f"{SELECT_SESSIONS} WHERE session_id = ?", (int(session_id),)).fetchone()
        if row is None:
            raise errors.UnknownRecordError(f"no session {session_id} in {self.path}")
        return session_from_row(row)

    def sessions(self, participant_id: str | None = None) -> tuple[SessionRecord, ...]:
        """Every session (of one participant when given), in the order they started."""
        self._require_open()
        sql, params = SELECT_SESSIONS, ()
        if participant_id is not None:
            sql, params = sql + " WHERE participant_id = ?", (self.participant(participant_id).participant_id,)
        return tuple(session_from_row(row) for row in self._connection.execute(sql + " ORDER BY session_id", params))

    # ------------------------------------------------------------------ steps and episodes

    def append_step(self, step: StepRecord) -> None:
        """Commit one decision record now (durable against a crash of the program when this returns)."""
        self._require_writable()
        self._require_running(step.session_id)
        what = f"step {step.step_index} of session {step.session_id}"
        self._append_row(INSERT_STEP, step_row(step), what, durable=False)

    def append_steps(self, steps: Iterable[StepRecord]) -> None:
        """Commit several decision records in one transaction (all or none)."""
        steps = tuple(steps)
        for session_id in {s.session_id for s in steps}:
            self._require_running(session_id)
        with self._transaction(f"storing {len(steps)} steps", durable=False) as connection:
            try:
                connection.executemany(INSERT_STEP, [step_row(s) for s in steps])
            except sqlite3.IntegrityError as error:
                raise errors.RecordError(f"steps cannot be stored: {error}") from error

    def append_step_audit(self, audit: StepAuditRecord) -> None:
        """Commit the audit of a stored step of a running session now (as ``append_step``, not synced at once)."""
        self._require_writable()
        self._require_running(audit.session_id)
        what = f"the audit of step {audit.step_index} of session {audit.session_id}"
        refused = " (expected a stored step without an audit)"
        self._append_row(INSERT_STEP_AUDIT, audit_row(audit), what, durable=False, refused=refused)

    def step_audits(self, session_id: int) -> tuple[StepAuditRecord, ...]:
        """The step audits of a session in step order (none for a person's session or a store made before them)."""
        self._require_open()
        if not self.has_step_audits_table():  # a store made before them, read-only
            return ()
        cursor = self._connection.execute(
            f"SELECT {', '.join(STEP_AUDIT_COLUMNS)} FROM step_audits WHERE session_id = ? ORDER BY step_index",
            (int(session_id),),
        )
        return tuple(audit_from_row(row) for row in cursor)

    def append_episode(self, episode: EpisodeRecord) -> None:
        """Commit one episode's summary now and sync it (with the steps before it)."""
        self._require_writable()
        self._require_running(episode.session_id)
        what = f"episode {episode.episode_index} of session {episode.session_id}"
        # durable: an episode end often precedes a pause (training, a break)
        self._append_row(INSERT_EPISODE, record_row(episode, EPISODE_COLUMNS), what, durable=True)

    def append_evaluation_episodes(self, episodes: Iterable[EpisodeRecord]) -> None:
        """Commit the evaluation episodes of one session in one transaction (all or none), running or completed.

        A teaching session closes as completed when its teaching time is over; its final
        policy may be evaluated afterwards (in the background), so its evaluation episodes
        may follow the session's end. An interrupted session takes none.
        """
        self._require_writable()
        episodes = tuple(episodes)
        sessions = {e.session_id for e in episodes}
        if len(sessions) != 1 or not all(e.evaluation for e in episodes):
            raise errors.RecordError(
                f"append_evaluation_episodes: expected evaluation episodes of one session, got {len(episodes)} "
                f"episode(s) of sessions {sorted(sessions)}, {sum(not e.evaluation for e in episodes)} not evaluation"
            )
        (session_id,) = sessions
        if session_id not in self._running:
            status = self.session(session_id).status
            if status != "completed":
                raise errors.StoreStateError(
                    f"session {session_id} is {status}; evaluation episodes go to running or completed sessions only"
                )
        with self._transaction(f"storing {len(episodes)} evaluation episodes of session {session_id}") as connection:
            try:
                connection.executemany(INSERT_EPISODE, [record_row(e, EPISODE_COLUMNS) for e in episodes])
            except sqlite3.IntegrityError as error:
                raise errors.RecordError(
                    f"evaluation episodes of session {session_id} cannot be stored: {error}"
                ) from error

    def steps(self, session_id: int) -> tuple[StepRecord, ...]:
        """The decisions of a session in order (observations as ``ObservationBlob``; see ``decode_observation``)."""
        self._require_open()
        cursor = self._connection.execute(
            f"SELECT {', '.join(STEP_COLUMNS)} FROM steps WHERE session_id = ? ORDER BY step_index",
            (int(session_id),),
        )
        return tuple(step_from_row(row) for row in cursor)

    def episodes(self, session_id: int | None = None) -> tuple[EpisodeRecord, ...]:
        """Episode summaries (of one session when given), in order."""
        self._require_open()
        sql, params = f"SELECT {', '.join(EPISODE_COLUMNS)} FROM episodes", ()
        if session_id is not None:
            sql, params = sql + " WHERE session_id = ?", (int(session_id),)
        rows = self._connection.execute(sql + " ORDER BY session_id, episode_index", params)
        return tuple(episode_from_row(row) for row in rows)
