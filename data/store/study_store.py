"""``StudyStore``: one study's records in one SQLite file, created once, reopened for writing or read-only.

Safety. ``create`` refuses an existing path (a study file is never
overwritten); ``open`` requires the file to exist. A read-only store takes no
lock and can export a study that is running (from a read-only folder too, as an
immutable file, when no ``-wal`` file holds records). Opening for writing
upgrades an older schema and marks the sessions a crash left running as
interrupted.

The store is made of its core (``data.store.core``: connection, lock, syncing,
transactions) and one part per family of records: participants and phase
attempts, sessions with their steps and episodes, questionnaire forms, events.
"""

from __future__ import annotations

import os
import sqlite3
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import data.errors as errors
from data.faults import is_fault, store_fault
from data.provenance import git_commit, package_version, store_metadata
from data.records import EventRecord
from data.schema import (
    APPLICATION_ID,
    SCHEMA_VERSION,
    STEP_AUDITS,
    STEP_AUDITS_NAME,
    TABLES,
    TEXT_ANSWERS,
    TEXT_ANSWERS_NAME,
)
from data.store.connection import (
    add_form_index,
    add_missing_table,
    check_directory,
    connect_new_writer,
    connect_reader,
    connect_writer,
    upgrade_schema,
)
from data.store.core import Clock
from data.store.events import EventRecords
from data.store.forms import FormRecords
from data.store.locking import WriterLock, refuse_reading_through_another_name
from data.store.participants import ParticipantRecords
from data.store.sessions import SessionRecords
from study_protocol import AllocationTable, StudyConfig, config_hash, config_to_toml


class StudyStore(ParticipantRecords, SessionRecords, FormRecords, EventRecords):
    """One study's records. Create it with ``StudyStore.create``, reopen it with ``StudyStore.open``.

    Use from one thread (the app's main loop); close it (or use ``with``) to release the lock.
    Participants and their phases are registered and moved on through ``data.ledger.StudyLedger``.
    """

    # ------------------------------------------------------------------ life cycle

    @classmethod
    def create(
        cls,
        path: str | Path,
        config: StudyConfig | None = None,
        *,
        metadata: Mapping[str, str] | None = None,
        clock: Clock = time.time,
        sync_interval_s: float | None = 0.5,
    ) -> StudyStore:
        """A new store at ``path`` (which must not exist) for the study ``config``.

        ``config`` None makes a store for simulated-teacher runs only. ``metadata``
        adds rows (e.g. the app's version) to the provenance written here.
        """
        path = Path(path)
        if path.exists():
            raise errors.StoreExistsError(
                f"{path} exists already; a study file is never overwritten (open it with StudyStore.open)"
            )
        check_directory(path)
        lock = WriterLock(path)
        created = False
        try:
            try:
                os.close(os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644))
            except FileExistsError:
                raise errors.StoreExistsError(f"{path} exists already; a study file is never overwritten") from None
            except OSError as error:
                raise errors.StoreLocationError(f"cannot create the store {path}: {error.strerror or error}") from error
            created = True
            lock.hold_identity()
            connection = connect_new_writer(path)
            store = None
            try:
                cls._initialise(connection, config, metadata or {}, clock())
                store = cls(connection, path, lock=lock, clock=clock, sync_interval_s=sync_interval_s)
                store._sync_wal()
            except BaseException:
                if store is not None:
                    store._abandon()
                else:
                    connection.close()
                raise
        except BaseException as error:
            if created:
                for leftover in (path, Path(f"{path}-wal"), Path(f"{path}-shm")):
                    leftover.unlink(missing_ok=True)  # only files this call created: nothing of a study is lost
            lock.release()
            if is_fault(error):
                raise store_fault(error, path, "creating it", new=True) from error
            raise
        return store

    @staticmethod
    def _initialise(
        connection: sqlite3.Connection, config: StudyConfig | None, extra: Mapping[str, str], now: float
    ) -> None:
        connection.execute("BEGIN IMMEDIATE")
        # Statement by statement: executescript would commit outside this transaction.
        for statement in TABLES.split(";"):
            if statement.strip():
                connection.execute(statement)
        connection.execute(f"PRAGMA application_id = {APPLICATION_ID}")
        rows = {"schema_version": str(SCHEMA_VERSION), "created_wall": repr(now), **store_metadata(config)}
        for key, value in extra.items():
            if key in rows:
                raise errors.RecordError(f"metadata: key {key!r} is written by the store itself")
            rows[key] = str(value)
        connection.executemany("INSERT INTO metadata (key, value) VALUES (?, ?)", sorted(rows.items()))
        connection.execute(
            "INSERT INTO study (study_id, name, seed, config_toml, config_hash, created_wall) VALUES (1, ?, ?, ?, ?, ?)",
            (
                config.name if config else None,
                config.seed if config else None,
                config_to_toml(config) if config else None,
                config_hash(config) if config else None,
                now,
            ),
        )
        if config is not None:
            table = AllocationTable.for_conditions(config.conditions)
            connection.executemany(
                "INSERT INTO condition_orders (order_id, position, condition) VALUES (?, ?, ?)",
                [(o, p, c) for o, order in enumerate(table.orders) for p, c in enumerate(order, start=1)],
            )
        connection.execute("COMMIT")

    @classmethod
    def open(
        cls,
        path: str | Path,
        *,
        read_only: bool = False,
        clock: Clock = time.time,
        sync_interval_s: float | None = 0.5,
    ) -> StudyStore:
        """An existing store. Writable by default (takes the lock); ``read_only`` for exports and analysis.

        Opening for writing marks the sessions left 'running' by a crash as
        'interrupted' (with a ``session_interrupted`` event each).
        """
        path = Path(path)
        if not path.is_file():
            raise errors.StoreNotFoundError(f"no study store at {path} (create one with StudyStore.create)")
        if read_only:
            refuse_reading_through_another_name(path)
            connection = connect_reader(path)
            try:
                return cls(connection, path, lock=None, clock=clock, sync_interval_s=None)
            except BaseException as error:
                connection.close()
                if is_fault(error):
                    raise store_fault(error, path, "opening it read-only") from error
                raise
        doing = "opening it for writing"
        lock = WriterLock(path)
        try:
            lock.hold_identity()
            connection, version = connect_writer(path, doing)
            store = None
            try:
                store = cls(connection, path, lock=lock, clock=clock, sync_interval_s=sync_interval_s)
                store._recover(version)
            except BaseException as error:
                if store is not None:
                    store._abandon()
                else:
                    connection.close()
                if is_fault(error):
                    raise store_fault(error, path, doing) from error
                raise
        except BaseException:
            lock.release()
            raise
        return store

    def _recover(self, version: int = SCHEMA_VERSION) -> None:
        """What opening for writing does: upgrade an older schema, mark the sessions a crash left running as
        interrupted, log the opening."""
        now = self._clock()
        connection, transaction = self._connection, self._transaction
        upgraded = upgrade_schema(connection, transaction, self.path, version)
        stored_twice = add_form_index(connection, transaction)
        add_missing_table(connection, transaction, TEXT_ANSWERS_NAME, TEXT_ANSWERS, "free-text and ranking answers")
        add_missing_table(connection, transaction, STEP_AUDITS_NAME, STEP_AUDITS, "step audits")
        for session_id in sorted(self._running):
            with self._transaction(f"marking session {session_id} interrupted"):
                self._mark_interrupted(session_id)
                self._insert_event(
                    EventRecord(
                        "session_interrupted",
                        now,
                        session_id=session_id,
                        participant_id=self.session(session_id).participant_id,
                        payload={"reason": "the store was not closed while the session ran"},
                    )
                )
        self._running.clear()
        payload: dict[str, Any] = {"pid": os.getpid(), "package_version": package_version(), "git_commit": git_commit()}
        if stored_twice:
            payload["forms_stored_twice"] = stored_twice
        if upgraded:
            payload["schema_upgraded"] = [version, SCHEMA_VERSION]
        self.log_event(EventRecord("store_opened", now, payload=payload))
