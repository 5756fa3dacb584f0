"""The store's core: its connection, lock and WAL syncer, its transactions and how it stops after a fault.

Every write goes through ``_transaction`` (one transaction, or a part of the
``atomic`` block around it) or is one statement committed on its own
(``_append_row``); the record families (``data.store.participants``,
``sessions``, ``forms``, ``events``) write through these.

Faults. A read-only file or folder, a full disk, an I/O error or a damaged file
raise a ``StoreFaultError`` subclass (``data.faults``) whose one-line message says
what happened, what to do and what is safe; the original SQLite or OS error is
its ``__cause__`` and is never masked (a transaction is rolled back only if
SQLite has not already done so). After a fault the store writes nothing more (a
gap in a session's records would be worse than a stop) and closes without the
final sync; what was committed before stays in the file and its ``-wal``.
"""

from __future__ import annotations

import contextlib
import sqlite3
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any, NoReturn, Self

import data.errors as errors
from data.faults import is_fault, store_fault
from data.schema import STEP_AUDITS_NAME, TEXT_ANSWERS_NAME
from data.store.connection import has_table
from data.store.durability import WalSyncer
from data.store.locking import WriterLock
from data.store.rows import stored_allocation, stored_config
from study_protocol import AllocationTable, StudyConfig

Clock = Callable[[], float]
"""Unix time for the records the store stamps itself (``time.time``, a fake one in tests)."""


class StoreCore:
    """A study store's connection, lock and syncing, and its transactions (``StudyStore`` is made of this and the
    record families)."""

    def __init__(
        self,
        connection: sqlite3.Connection,
        path: Path,
        *,
        lock: WriterLock | None,
        clock: Clock,
        sync_interval_s: float | None,
    ) -> None:
        self._connection = connection
        self.path = path
        self._lock = lock
        self._clock = clock
        self._syncer: WalSyncer | None = None
        self._closed = False
        self._fault: errors.StoreFaultError | None = None
        self._atomic_depth = 0
        row = connection.execute("SELECT config_toml FROM study WHERE study_id = 1").fetchone()
        self.config: StudyConfig | None = stored_config(row[0]) if row and row[0] else None
        """The study configuration fixed at creation; None for a simulated-teacher store."""
        self.allocation: AllocationTable | None = stored_allocation(connection) if self.config else None
        """The condition orders recorded at creation (participant index mod the number of orders)."""
        self._running = {r[0] for r in connection.execute("SELECT session_id FROM sessions WHERE status = 'running'")}
        if lock is not None:  # last: a store that failed to come up leaves no worker behind
            self._syncer = WalSyncer(f"{path}-wal", sync_interval_s)

    # ------------------------------------------------------------------ life cycle

    @property
    def read_only(self) -> bool:
        """True for a store opened with ``read_only=True`` (no lock, no writes)."""
        return self._lock is None

    @property
    def closed(self) -> bool:
        """True once ``close`` ran."""
        return self._closed

    @property
    def connection(self) -> sqlite3.Connection:
        """The SQLite connection, for reading (exports, analysis). Write only through the store's methods."""
        self._require_open()
        return self._connection

    def close(self) -> None:
        """Sync, close the database and release the lock (idempotent; a store that had a fault closes unsynced)."""
        if self._closed:
            return
        try:
            if not self.read_only and self.fault is None:
                self.flush()
        finally:
            self._abandon()
            if self._lock is not None:
                self._lock.release()

    def _abandon(self) -> None:
        """Stop the syncing, close the connection without syncing; the lock is the caller's."""
        self._closed = True
        if self._syncer is not None:
            self._syncer.close()
        self._connection.close()

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()

    def flush(self) -> None:
        """Make every committed record durable against an OS crash now (fsync the WAL in the caller)."""
        self._require_writable()
        if self._syncer.pending:
            self._sync_wal()

    @property
    def unsynced(self) -> bool:
        """Some committed records are not yet fsynced (the worker syncs them within ``sync_interval_s``)."""
        return self._syncer is not None and self._syncer.pending

    @property
    def fault(self) -> errors.StoreFaultError | None:
        """The file-system fault that stopped this store's writing, a failed background fsync included (None while it writes)."""
        self._take_sync_error()
        return self._fault

    def _take_sync_error(self) -> bool:
        """Make a failed background fsync the store's fault; True if that happened now."""
        error = self._syncer.error if self._syncer is not None else None
        if error is None or self._fault is not None:
            return False
        self._fault = store_fault(error, self.path, "syncing the records to the disk")
        self._fault.__cause__ = error
        return True

    # ------------------------------------------------------------------ writing helpers

    def _require_open(self) -> None:
        if self._closed:
            raise errors.StoreStateError(f"the store {self.path} is closed")

    def _require_writable(self) -> None:
        self._require_open()
        if self.read_only:
            raise errors.StoreStateError(f"the store {self.path} is open read-only")
        if self._take_sync_error():
            raise self._fault
        if self._fault is not None:
            # A record missing in the middle of a session is worse than a stop: nothing more is written.
            raise type(self._fault)(f"nothing more is written to {self.path} after a fault: {self._fault}")

    def _raise(self, error: BaseException, doing: str) -> NoReturn:
        """Raise ``error``, or for a fault the store's ``StoreFaultError`` (after which it writes nothing more)."""
        if not is_fault(error):
            raise error
        self._fault = store_fault(error, self.path, doing)
        raise self._fault from error

    def _sync_wal(self) -> None:
        """Fsync the WAL in the caller; a failure is the store's fault."""
        try:
            self._syncer.sync()
        except OSError as error:
            self._raise(error, "syncing the records to the disk")

    def _after_commit(self, durable: bool) -> None:
        self._syncer.committed(at_once=durable)

    @contextlib.contextmanager
    def _transaction(self, doing: str, durable: bool = True) -> Iterator[sqlite3.Connection]:
        """One transaction (or a part of the ``atomic`` block around it); faults become ``StoreFaultError``."""
        self._require_writable()
        if self._atomic_depth:
            yield self._connection  # committed (or rolled back) with the enclosing atomic block
            return
        try:
            self._connection.execute("BEGIN IMMEDIATE")
            yield self._connection
            self._connection.execute("COMMIT")
        except BaseException as error:
            # SQLite rolls back by itself after some faults (a full disk, an I/O error); a second ROLLBACK
            # would raise "no transaction is active" in place of the real error.
            if self._connection.in_transaction:
                try:
                    self._connection.execute("ROLLBACK")
                except sqlite3.Error as rollback_error:
                    error.add_note(f"the rollback after it failed too: {rollback_error}")
            self._raise(error, doing)
        self._after_commit(durable)

    @contextlib.contextmanager
    def atomic(self, doing: str) -> Iterator[None]:
        """Several writes as one transaction: all of them are stored or none (also when the program is killed).

        ``doing`` says what the block does, for the message of a fault. Blocks nest:
        an inner one is part of the outermost.
        """
        with self._transaction(doing):
            running = set(self._running)
            self._atomic_depth += 1
            try:
                yield
            except BaseException:
                self._running = running  # the sessions this block started or ended are rolled back
                raise
            finally:
                self._atomic_depth -= 1

    def now(self, wall_time: float | None = None) -> float:
        """Unix time: ``wall_time`` when given, else a reading of the store's clock (a fake one in tests)."""
        return self._clock() if wall_time is None else float(wall_time)

    def check_writable(self) -> None:
        """Raise ``StoreStateError`` unless the store is open for writing (for callers that check before they work)."""
        self._require_writable()

    def _append_row(self, sql: str, row: tuple[Any, ...], what: str, *, durable: bool, refused: str = "") -> None:
        """Commit one row of ``what`` on its own (``refused`` adds to the message of a row the schema refuses)."""
        try:
            self._connection.execute(sql, row)
        except sqlite3.IntegrityError as error:
            raise errors.RecordError(f"{what} cannot be stored{refused}: {error}") from error
        except (sqlite3.Error, OSError) as error:
            self._raise(error, f"storing {what}")
        self._after_commit(durable=durable)

    # ------------------------------------------------------------------ metadata and tables

    def metadata(self) -> dict[str, str]:
        """Provenance rows: schema and package version, git commit, configuration hash, platform..."""
        self._require_open()
        return dict(self._connection.execute("SELECT key, value FROM metadata ORDER BY key"))

    def has_text_answers_table(self) -> bool:
        """The store has the ``text_answers`` table (a store made before it gets it when opened for writing)."""
        return has_table(self._connection, TEXT_ANSWERS_NAME)

    def has_step_audits_table(self) -> bool:
        """The store has the ``step_audits`` table (a store made before it gets it when opened for writing)."""
        return has_table(self._connection, STEP_AUDITS_NAME)
