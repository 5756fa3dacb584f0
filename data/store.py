"""The study store: one SQLite file per study (WAL journal), written as things happen.

Who does what. The store only stores: it keeps the records (the SQL), makes
them durable, holds the writer's lock, recovers after a crash and reads the
records back. It decides nothing about the study: registering participants
(their index, condition order and seeds), the phase plan, which phase may be
begun or completed, and which questionnaire belongs where are the study
ledger's (``data.ledger.StudyLedger``), which applies the rules of
``study_protocol.progress`` and writes through the record-level methods here.
Questionnaire answers arrive checked (``questionnaires.CheckedAnswers``); the
store checks them no further. Int answers (scales, choices, numbers) go to
``answers``, free text and rankings to ``text_answers`` (``data.schema.TEXT_ANSWERS``
says how), both in the form's one transaction.

Records are append-only: rows are inserted and never deleted; the only updates
are status changes (a session ends or is interrupted, a phase attempt is
completed, a participant withdraws or finishes). The one exception is a
person's erasure on request (``erase_participant``): their records are deleted,
their row and an audit event stay. ``atomic`` makes several
writes one transaction (the app stores a form with its phase's completion so);
a phase attempt holds at most one form (a unique index, which a store made
before it gets when first opened for writing).

Durability. Every record is committed on its own as it is appended (WAL,
``synchronous=NORMAL``), so a crash of the program (even SIGKILL) loses nothing
that an append returned from. To bound what an OS crash or power cut can lose,
a worker thread fsyncs the WAL file every ``sync_interval_s`` (0.5 s) when
something was committed since its last fsync, and at once after every record
that is not a step (episodes, participants, phases, sessions, answers, events),
so the steps before a pause or an episode end are synced too: an OS crash loses
at most the last 0.5 s of records (plus an fsync under way), ``flush`` and
``close`` sync in the caller. The fsync used to run in the writing call path,
i.e. in the app's frame loop: ``bench/frame_pacing.py`` found frames with an
fsync missing their deadline 4.6% of the time against 0.6% for the others
(CartPole, loaded 2-core VM; one fsync took 261 ms), because the main thread
waited for the disk and then for the interpreter held by background training.
A failed background fsync is the store's fault (see Faults), raised by its next
call; ``sync_interval_s=None`` syncs only in ``flush`` and ``close``.

Safety. ``create`` refuses an existing path (a study file is never
overwritten); ``open`` requires the file to exist. A read-only store takes no
lock and can export a study that is running (from a read-only folder too, as an
immutable file, when no ``-wal`` file holds records). Opening for writing marks
the sessions a crash left running as interrupted.

One writer per store file, whatever the path. A writing store holds, for its
lifetime, two exclusive ``fcntl.flock``s, each on a small lock file that holds
the holder's pid (the kernel drops them when the holder dies):

- ``<real path>.lock`` (``lock_path_for``), next to the file's real path with
  every symlink resolved, so the same file reached through a symlink (to it or
  to a folder above it) meets the same lock; it is taken first, before a new
  store's file exists;
- ``.icreate-writer-<st_dev>-<st_ino>.lock`` (``identity_lock_path_for``), in the
  real path's folder and named by the file's identity, so another name of the
  same file in that folder (a hard link) meets the same lock.

A second writer (another process, or a second store object) through any of
these names gets ``StoreLockedError`` naming the holder's pid; so does a reader
through a hard link in the same folder while a writer writes through another
name (that name's ``-wal`` lacks the writer's records; the app's read-only start
check meets this first). A file with more than one name (``st_nlink`` > 1, e.g.
a hard link in another folder) is not opened for writing at all: SQLite keeps a
``-wal`` next to each name, so writes through two names (even one after the
other, after a crash) corrupt the study.
The identity is locked through a lock file rather than by a ``flock`` on the
database file itself: the store keeps no descriptor of its own on that file,
since closing one would drop the POSIX locks SQLite holds on it in this process.
Local file systems only, as SQLite's WAL.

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
import dataclasses
import fcntl
import json
import math
import os
import sqlite3
import threading
import time
import tomllib
import urllib.parse
from collections.abc import Callable, Iterable, Iterator, Mapping
from numbers import Integral, Real
from pathlib import Path
from typing import Any, NoReturn

import numpy as np

import data.errors as errors
from data.faults import fault_kind, is_fault, store_fault
from data.observations import ObservationBlob
from data.provenance import git_commit, package_version, store_metadata
from data.records import (
    EPISODE_COLUMNS,
    AnswerRecord,
    EpisodeRecord,
    EventRecord,
    ParticipantRecord,
    PhaseAttempt,
    SessionRecord,
    StepAuditRecord,
    StepRecord,
    TextAnswerRecord,
    to_json,
)
from data.schema import (
    APPLICATION_ID,
    FORMS_INDEX,
    FORMS_INDEX_NAME,
    PARTICIPANTS,
    READABLE_SCHEMA_VERSIONS,
    SCHEMA_VERSION,
    STEP_AUDITS,
    STEP_AUDITS_NAME,
    TABLES,
    TEXT_ANSWERS,
    TEXT_ANSWERS_NAME,
)
from questionnaires import CheckedAnswers, Instrument, InstrumentLibrary, RankingResponse, parse_instrument
from questionnaires.instrument import INTEGER_KINDS
from study_protocol import (
    AllocationTable,
    ParticipantSchedule,
    StudyConfig,
    config_from_mapping,
    config_hash,
    config_to_toml,
)

Clock = Callable[[], float]

# An indirection so that tests and benchmarks can count and time fsyncs without patching the os module.
_fsync = os.fsync


def _insert_sql(table: str, columns: tuple[str, ...]) -> str:
    return f"INSERT INTO {table} ({', '.join(columns)}) VALUES ({', '.join('?' * len(columns))})"


STEP_COLUMNS = (
    "session_id",
    "step_index",
    "episode_index",
    "episode_step",
    "monotonic_time",
    "wall_time",
    "observation",
    "observation_dtype",
    "observation_shape",
    "observation_codec",
    "policy_action",
    "executed_action",
    "env_reward",
    "feedback_kind",
    "feedback_label",
    "passive",
    "epistemic_uncertainty",
    "aleatoric_uncertainty",
    "query",
    "query_cause",
    "updated",
)
"""The columns of a stored step, in the table's order (``data.export_records`` leaves ``observation`` out)."""
_INSERT_STEP = _insert_sql("steps", STEP_COLUMNS)
STEP_AUDIT_COLUMNS = tuple(f.name for f in dataclasses.fields(StepAuditRecord))
"""The columns of a stored step audit (``data.schema.STEP_AUDITS``)."""
_INSERT_STEP_AUDIT = _insert_sql("step_audits", STEP_AUDIT_COLUMNS)
_EPISODE_COLUMNS = EPISODE_COLUMNS
_PARTICIPANT_COLUMNS = tuple(f.name for f in dataclasses.fields(ParticipantRecord))
_INSERT_PARTICIPANT = _insert_sql("participants", _PARTICIPANT_COLUMNS)
_SELECT_PARTICIPANTS = f"SELECT {', '.join(_PARTICIPANT_COLUMNS)} FROM participants"
_SESSION_COLUMNS = tuple(f.name for f in dataclasses.fields(SessionRecord))
_SELECT_SESSIONS = f"SELECT {', '.join(_SESSION_COLUMNS)} FROM sessions"
_INSERT_EPISODE = _insert_sql("episodes", _EPISODE_COLUMNS)


def lock_path_for(path: Path) -> Path:
    """The lock file that guards a store: ``<store file>.lock`` next to its real path (symlinks resolved)."""
    real = Path(path).resolve()
    return real.with_name(real.name + ".lock")


def identity_lock_path_for(path: Path) -> Path:
    """The lock file of the store file's identity (device and inode), in the folder of its real path.

    Every name of the file in that folder (a hard link) leads to the same lock.
    """
    real = Path(path).resolve(strict=True)
    info = os.stat(real)
    return real.with_name(f".icreate-writer-{info.st_dev}-{info.st_ino}.lock")


def _lock_file_error(lock: Path, store_path: Path, error: OSError) -> errors.StoreLocationError:
    message = f"cannot create the lock file {lock}: {error.strerror or error}"
    if fault_kind(error) in ("full", "io"):
        return store_fault(error, store_path, f"writing the lock file {lock}", new=not store_path.exists())
    if fault_kind(error) == "read-only":
        return errors.StoreReadOnlyError(
            f"{message}; the folder {lock.parent} is read-only, so {store_path} cannot be written there (it was not "
            f"changed). Make the folder writable, or copy {store_path} and {store_path}-wal (if there is one) to a "
            "writable folder and open the copy"
        )
    return errors.StoreLocationError(f"{message} (is the directory writable?)")


class _WriterLock:
    """Exclusive ``flock``s held while a store is open for writing: on its real path's lock file, then on its identity.

    The first lock (``lock_path_for``) is taken before a new store's file exists;
    ``hold_identity`` adds the second (``identity_lock_path_for``) once it does. Each
    lock file holds the pid of the process that has it, for the refusal's message.
    """

    def __init__(self, store_path: Path) -> None:
        self.store_path = store_path
        self.path = lock_path_for(store_path)
        self._fds: list[int] = []
        self._take(self.path, "")

    def _take(self, lock: Path, how: str) -> None:
        try:
            fd = os.open(lock, os.O_RDWR | os.O_CREAT, 0o644)
        except OSError as error:
            self.release()
            raise _lock_file_error(lock, self.store_path, error) from error
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = _holder_pid(fd)
            os.close(fd)
            self.release()
            who = f"process {holder}" if holder is not None else "another process"
            raise errors.StoreLockedError(
                f"{self.store_path} is open for writing by {who}{how} (lock file {lock}); "
                "close that program first, or open the store read-only",
                holder,
            ) from None
        self._fds.append(fd)
        try:
            os.ftruncate(fd, 0)
            os.write(fd, f"{os.getpid()}\n".encode())
        except OSError as error:
            self.release()
            raise _lock_file_error(lock, self.store_path, error) from error

    def hold_identity(self) -> None:
        """Lock the store file's identity too, and refuse a file with several names (call once the file exists)."""
        try:
            lock = identity_lock_path_for(self.store_path)
            links = os.stat(self.store_path).st_nlink
        except OSError as error:
            self.release()
            raise errors.StoreLocationError(f"cannot examine {self.store_path}: {error.strerror or error}") from error
        self._take(lock, " through another name of the same file (a hard link)")
        if links > 1:
            self.release()
            raise errors.StoreLocationError(
                f"{self.store_path} has {links} names (hard links to one file): SQLite keeps a write-ahead log next to "
                "each name, so writing through more than one corrupts the study. Keep one name (find the others with "
                f"'find / -samefile {Path(self.store_path).resolve()}') or open the store read-only"
            )

    def release(self) -> None:
        # The files stay: unlinking a lock file races with a process about to lock it.
        while self._fds:
            fd = self._fds.pop()
            fcntl.flock(fd, fcntl.LOCK_UN)
            os.close(fd)


def _holder_pid(fd: int) -> int | None:
    try:
        text = os.pread(fd, 32, 0).decode().strip()
        return int(text) if text else None
    except (OSError, ValueError):
        return None


def _lock_held(lock: Path) -> tuple[bool, int | None]:
    """Whether a writer holds ``lock`` now, and its pid (the lock is tested, never kept; a missing file is not held)."""
    try:
        fd = os.open(lock, os.O_RDONLY)
    except OSError:
        return False, None
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
        except BlockingIOError:
            return True, _holder_pid(fd)
        fcntl.flock(fd, fcntl.LOCK_UN)
        return False, None
    finally:
        os.close(fd)


def _refuse_reading_through_another_name(path: Path) -> None:
    """Refuse to read a file with several names while a writer writes it through another one (a hard link beside it).

    SQLite keeps a ``-wal`` next to each name, so this name would show the file
    without the writer's newest records (or none at all). Only files with more
    than one name are tested: the test's momentary lock can only meet a writer
    that refuses such a file anyway.
    """
    try:
        if os.stat(path).st_nlink < 2:
            return
        identity = identity_lock_path_for(path)
    except OSError:
        return  # SQLite says what is wrong with the file
    held, pid = _lock_held(identity)
    if not held or _lock_held(lock_path_for(path))[0]:  # no writer, or one writing through this very name
        return
    who = f"process {pid}" if pid is not None else "another process"
    raise errors.StoreLockedError(
        f"{path} is open for writing by {who} through another name of the same file (a hard link; lock file "
        f"{identity}): this name's write-ahead log lacks its newest records, so it is not opened. Close that "
        "program first, or read the store through the name it uses",
        pid,
    )


def _check_directory(path: Path) -> None:
    parent = path.parent
    if not parent.is_dir():
        raise errors.StoreLocationError(f"cannot create the store {path}: the directory {parent} does not exist")
    # os.access is advisory only (root passes it everywhere); a failing create is reported as well.
    if not os.access(parent, os.W_OK | os.X_OK):
        raise errors.StoreReadOnlyError(
            f"cannot create the store {path}: the directory {parent} is not writable (nothing was created)"
        )


def _connect(path: Path, mode: str, *, immutable: bool = False) -> sqlite3.Connection:
    uri = f"file:{urllib.parse.quote(str(path.resolve()))}?mode={mode}" + ("&immutable=1" if immutable else "")
    connection = sqlite3.connect(uri, uri=True, isolation_level=None)
    connection.execute("PRAGMA busy_timeout = 5000")
    connection.execute("PRAGMA foreign_keys = ON")
    return connection


def _configure_writer(connection: sqlite3.Connection, path: Path) -> None:
    mode = connection.execute("PRAGMA journal_mode = WAL").fetchone()[0]
    if mode != "wal":
        raise errors.StoreLocationError(f"cannot use write-ahead logging for {path} (journal mode {mode!r})")
    connection.execute("PRAGMA synchronous = NORMAL")


def _check_schema(connection: sqlite3.Connection, path: Path, doing: str) -> int:
    """The store's schema version, one this package reads; ``NotAStoreError`` for any other file."""
    try:
        application_id = connection.execute("PRAGMA application_id").fetchone()[0]
        rows = dict(connection.execute("SELECT key, value FROM metadata WHERE key = 'schema_version'").fetchall())
    except sqlite3.DatabaseError as error:
        if fault_kind(error) in _DISK_FAULTS:  # the disk or the file failed, not a file of another kind
            raise store_fault(error, path, doing) from error
        raise errors.NotAStoreError(f"{path} is not a study store: {error}") from error
    if application_id != APPLICATION_ID or "schema_version" not in rows:
        raise errors.NotAStoreError(f"{path} is not a study store of this package")
    readable = {str(v): v for v in READABLE_SCHEMA_VERSIONS}
    if rows["schema_version"] not in readable:
        shown = " and ".join(map(str, READABLE_SCHEMA_VERSIONS))
        raise errors.NotAStoreError(
            f"{path} has schema version {rows['schema_version']}, this package reads versions {shown}"
        )
    return readable[rows["schema_version"]]


_DISK_FAULTS = ("full", "read-only", "io", "damaged", "cannot open", "busy")


def _connect_reader(path: Path) -> sqlite3.Connection:
    """A read-only connection whose schema was checked; on a read-only folder or medium the file is read as immutable."""
    doing = "opening it read-only"
    try:
        connection = _connect(path, "ro")
    except sqlite3.OperationalError as error:
        raise store_fault(error, path, doing) from error
    try:
        _check_schema(connection, path, doing)
        return connection
    except errors.StoreFaultError as fault:
        connection.close()
        cause = fault.__cause__
        if fault_kind(cause) != "cannot open" or os.access(path.parent, os.W_OK):
            raise
    except BaseException:
        # Closed now, not by the garbage collector (a connection and its statement cache form a cycle): an open
        # reader keeps the writer's -wal from being checkpointed and removed when the writer closes.
        connection.close()
        raise
    # SQLite cannot create the -shm file a reader of a WAL store needs in a read-only folder. Reading the file
    # as immutable is exact when no -wal file holds records beyond the main file (a store closed cleanly).
    wal = Path(f"{path}-wal")
    if wal.exists() and wal.stat().st_size > 0:
        raise errors.StoreReadOnlyError(
            f"cannot read {path}: its folder is read-only and {wal} holds records not yet in the main file; "
            "copy both files to a writable folder and open the copy (nothing was changed)"
        ) from cause
    try:
        connection = _connect(path, "ro", immutable=True)
    except sqlite3.OperationalError as error:
        raise store_fault(error, path, doing) from error
    try:
        _check_schema(connection, path, doing)
    except BaseException:
        connection.close()
        raise
    return connection


def _stored_config(text: str) -> StudyConfig:
    """The configuration saved at creation; its names were checked then, so they are trusted now."""
    data = tomllib.loads(text)
    study = data.get("study", {})
    return config_from_mapping(
        data,
        "<stored configuration>",
        known_conditions=study.get("conditions", ()),
        known_tasks={study.get("task", "")},
        known_questionnaires=study.get("questionnaires", ()),
        known_forms=[name for names in dict(study.get("forms", {})).values() for name in names],
        known_profiles={study.get("learner_profile", "")},
    )


def _stored_allocation(connection: sqlite3.Connection) -> AllocationTable:
    rows = connection.execute("SELECT order_id, condition FROM condition_orders ORDER BY order_id, position")
    orders: dict[int, list[str]] = {}
    for order_id, condition in rows:
        orders.setdefault(order_id, []).append(condition)
    return AllocationTable(tuple(tuple(orders[k]) for k in sorted(orders)))


def _session_from_row(row: tuple[Any, ...]) -> SessionRecord:
    values = dict(zip(_SESSION_COLUMNS, row, strict=True))
    return SessionRecord(**{**values, "settings": json.loads(values["settings"])})


def _int(value: Any) -> int | None:
    return None if value is None else int(value)


def _float(value: Any) -> float | None:
    return None if value is None else float(value)


def _sql_value(value: Any) -> Any:
    """A checked record's field as SQLite binds it (numpy numbers as Python ones, flags as 0 / 1)."""
    if value is None or isinstance(value, str):
        return value
    if isinstance(value, Integral | np.bool_):
        return int(value)  # bool included
    if isinstance(value, Real):
        return float(value)
    raise errors.RecordError(f"expected a number, a string or None for a column, got {value!r}")


def _record_row(record: Any, columns: tuple[str, ...]) -> tuple[Any, ...]:
    return tuple(_sql_value(getattr(record, column)) for column in columns)


def _unix_time(what: str, value: Any) -> float:
    """A time in Unix seconds, checked: a finite number >= 0 (not a flag, not text)."""
    if isinstance(value, bool | np.bool_) or not isinstance(value, Real):
        raise errors.RecordError(f"{what}: expected a finite number of seconds >= 0 (a Unix time), got {value!r}")
    seconds = float(value)
    if not math.isfinite(seconds) or seconds < 0:
        raise errors.RecordError(f"{what}: expected a finite number of seconds >= 0 (a Unix time), got {value!r}")
    return seconds


def _item_times(form: str, items: tuple[str, ...], given: Mapping[str, Any], default: float) -> dict[str, float]:
    """The time each item of a form was answered: the ones given (checked), ``default`` for the others."""
    unknown = [item for item in given if item not in items]
    if unknown:
        raise errors.RecordError(
            f"item_times: expected times of items of the {form} form ({', '.join(items)}), got {unknown}"
        )
    return {item: _unix_time(f"item_times[{item!r}]", given[item]) if item in given else default for item in items}


def _text_answer(instrument: Instrument, item_id: str, value: Any) -> tuple[str, str | None]:
    """(kind, text) of a checked free-text or ranking answer as ``text_answers`` stores it (``data.schema``)."""
    response = instrument.item(item_id).response
    if isinstance(response, RankingResponse):
        entries = [{"option": option, "label": response.label(option)} for option in value]
        return "ranking", json.dumps(entries, ensure_ascii=False)
    return "free_text", value


class _WalSyncer:
    """Fsyncs a writing store's ``-wal`` file: from a worker thread every ``interval_s`` and when asked, or now.

    The writer counts its commits (``committed``); the worker wakes every
    ``interval_s`` and fsyncs if something was committed since its last fsync, at
    once for a commit marked ``at_once``. So the frame loop never waits for the
    disk (one fsync took 261 ms on a loaded machine, and while the main thread
    waits in it the training thread takes the interpreter). A failed fsync stops
    the worker and is kept in ``error`` for the store to raise at its next call.
    Without ``interval_s`` there is no worker: only ``sync`` (flush, close) syncs.
    """

    def __init__(self, wal_path: str, interval_s: float | None) -> None:
        self._wal_path = wal_path
        self._interval_s = interval_s
        self._fd: int | None = None
        self._lock = threading.Lock()  # one fsync at a time, and the descriptor with it
        self._wake = threading.Event()
        self._stopping = False
        self._committed = 0
        self._synced = 0
        self.error: OSError | None = None
        """The error of a failed fsync in the worker (the worker has stopped)."""
        self._worker: threading.Thread | None = None
        if interval_s is not None:
            self._worker = threading.Thread(target=self._run, name="icreate-store-fsync", daemon=True)
            self._worker.start()

    @property
    def pending(self) -> bool:
        """Something was committed since the last fsync."""
        return self._synced < self._committed

    def committed(self, *, at_once: bool) -> None:
        """The writer committed a transaction; ``at_once`` asks the worker to sync it now rather than within the interval."""
        self._committed += 1
        if at_once and self._worker is not None:
            self._wake.set()

    def sync(self) -> None:
        """Fsync the ``-wal`` now, in the caller (raises the ``OSError``)."""
        with self._lock:
            covered = self._committed
            try:
                if self._fd is None or os.fstat(self._fd).st_ino != os.stat(self._wal_path).st_ino:
                    if self._fd is not None:
                        os.close(self._fd)
                        self._fd = None
                    self._fd = os.open(self._wal_path, os.O_RDONLY)
                _fsync(self._fd)
            except FileNotFoundError:
                pass  # nothing written since the last checkpoint removed it
            self._synced = max(self._synced, covered)

    def _run(self) -> None:
        while True:
            self._wake.wait(self._interval_s)
            self._wake.clear()
            if self._stopping:
                return
            if self.pending:
                try:
                    self.sync()
                except OSError as error:
                    self.error = error
                    return

    def close(self) -> None:
        """Stop the worker (after the fsync under way) and close the descriptor; nothing more is synced."""
        self._stopping = True
        self._wake.set()
        if self._worker is not None and self._worker is not threading.current_thread():
            self._worker.join()
        with self._lock:
            if self._fd is not None:
                os.close(self._fd)
                self._fd = None


class StudyStore:
    """One study's records. Create it with ``StudyStore.create``, reopen it with ``StudyStore.open``.

    Use from one thread (the app's main loop); close it (or use ``with``) to release the lock.
    Participants and their phases are registered and moved on through ``data.ledger.StudyLedger``.
    """

    def __init__(
        self,
        connection: sqlite3.Connection,
        path: Path,
        *,
        lock: _WriterLock | None,
        clock: Clock,
        sync_interval_s: float | None,
    ) -> None:
        self._connection = connection
        self.path = path
        self._lock = lock
        self._clock = clock
        self._syncer: _WalSyncer | None = None
        self._closed = False
        self._fault: errors.StoreFaultError | None = None
        self._atomic_depth = 0
        row = connection.execute("SELECT config_toml FROM study WHERE study_id = 1").fetchone()
        self.config: StudyConfig | None = _stored_config(row[0]) if row and row[0] else None
        """The study configuration fixed at creation; None for a simulated-teacher store."""
        self.allocation: AllocationTable | None = _stored_allocation(connection) if self.config else None
        """The condition orders recorded at creation (participant index mod the number of orders)."""
        self._running = {r[0] for r in connection.execute("SELECT session_id FROM sessions WHERE status = 'running'")}
        if lock is not None:  # last: a store that failed to come up leaves no worker behind
            self._syncer = _WalSyncer(f"{path}-wal", sync_interval_s)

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
        _check_directory(path)
        lock = _WriterLock(path)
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
            connection = _connect(path, "rw")
            store = None
            try:
                _configure_writer(connection, path)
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
            _refuse_reading_through_another_name(path)
            connection = _connect_reader(path)
            try:
                return cls(connection, path, lock=None, clock=clock, sync_interval_s=None)
            except BaseException as error:
                connection.close()
                if is_fault(error):
                    raise store_fault(error, path, "opening it read-only") from error
                raise
        doing = "opening it for writing"
        lock = _WriterLock(path)
        try:
            lock.hold_identity()
            try:
                connection = _connect(path, "rw")
            except sqlite3.OperationalError as error:
                raise store_fault(error, path, doing) from error
            store = None
            try:
                version = _check_schema(connection, path, doing)
                _configure_writer(connection, path)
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
        upgraded = self._upgrade_schema(version)
        stored_twice = self._add_form_index()
        self._add_missing_table(TEXT_ANSWERS_NAME, TEXT_ANSWERS, "free-text and ranking answers")
        self._add_missing_table(STEP_AUDITS_NAME, STEP_AUDITS, "step audits")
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

    def _upgrade_schema(self, version: int) -> bool:
        """Bring a version-1 store to version 2 (participant kinds and statuses, indices per kind); True if it did.

        SQLite cannot change a table's CHECK constraints, so the participants table is
        rebuilt (SQLite's documented procedure: foreign keys off, copy, drop, rename,
        check) in one transaction: every row is kept as it was, and a failure leaves
        the store at version 1.
        """
        if version >= SCHEMA_VERSION:
            return False
        connection = self._connection
        connection.execute("PRAGMA foreign_keys = OFF")  # only outside a transaction; the rename needs it off
        try:
            with self._transaction(f"upgrading the schema from version {version} to {SCHEMA_VERSION}"):
                columns = ", ".join(_PARTICIPANT_COLUMNS)
                connection.execute(PARTICIPANTS.replace("CREATE TABLE participants", "CREATE TABLE participants_v2", 1))
                connection.execute(f"INSERT INTO participants_v2 ({columns}) SELECT {columns} FROM participants")
                connection.execute("DROP TABLE participants")
                connection.execute("ALTER TABLE participants_v2 RENAME TO participants")
                broken = connection.execute("PRAGMA foreign_key_check").fetchall()
                if broken:
                    raise errors.StoreStateError(
                        f"upgrading {self.path} to schema version {SCHEMA_VERSION}: expected every record's "
                        f"participant to exist, got {len(broken)} without (first: {broken[0]}); nothing was changed"
                    )
                connection.execute(
                    "UPDATE metadata SET value = ? WHERE key = 'schema_version'", (str(SCHEMA_VERSION),)
                )
        finally:
            connection.execute("PRAGMA foreign_keys = ON")
        return True

    def _add_form_index(self) -> list[int]:
        """Give a store made before the one-form-per-phase-attempt index that index; [] or the forms that prevent it.

        A store whose forms already break the rule (an earlier version stored a form
        twice) keeps them (records are never deleted): the ids of the later copies go
        into the ``store_opened`` event, and ``append_form`` still refuses new copies.
        """
        present = self._connection.execute(
            "SELECT 1 FROM sqlite_master WHERE type = 'index' AND name = ?", (FORMS_INDEX_NAME,)
        ).fetchone()
        if present:
            return []
        try:
            with self._transaction("adding the index of one form per phase attempt"):
                self._connection.execute(FORMS_INDEX)
        except sqlite3.IntegrityError:
            rows = self._connection.execute(
                "SELECT f.form_id FROM forms f WHERE f.phase_id IS NOT NULL AND EXISTS (SELECT 1 FROM forms g "
                "WHERE g.participant_id = f.participant_id AND g.phase_id = f.phase_id AND g.attempt = f.attempt "
                "AND g.form_id < f.form_id) ORDER BY f.form_id"
            )
            return [r[0] for r in rows]
        return []

    def has_text_answers_table(self) -> bool:
        """The store has the ``text_answers`` table (a store made before it gets it when opened for writing)."""
        return self._has_table(TEXT_ANSWERS_NAME)

    def has_step_audits_table(self) -> bool:
        """The store has the ``step_audits`` table (a store made before it gets it when opened for writing)."""
        return self._has_table(STEP_AUDITS_NAME)

    def _has_table(self, name: str) -> bool:
        row = self._connection.execute("SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = ?", (name,))
        return row.fetchone() is not None

    def _add_missing_table(self, name: str, sql: str, what: str) -> None:
        """Give a store made before the table ``name`` existed that table (every other record stays as it is)."""
        if not self._has_table(name):
            with self._transaction(f"adding the table of {what}"):
                self._connection.execute(sql)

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

    def __enter__(self) -> StudyStore:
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

    # ------------------------------------------------------------------ metadata

    def metadata(self) -> dict[str, str]:
        """Provenance rows: schema and package version, git commit, configuration hash, platform..."""
        self._require_open()
        return dict(self._connection.execute("SELECT key, value FROM metadata ORDER BY key"))

    # ------------------------------------------------------------------ participants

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
                connection.execute(_INSERT_PARTICIPANT, _record_row(record, _PARTICIPANT_COLUMNS))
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
        row = self._connection.execute(f"{_SELECT_PARTICIPANTS} WHERE participant_id = ?", (participant_id,)).fetchone()
        if row is None:
            raise errors.UnknownRecordError(f"no participant {participant_id!r} in {self.path}")
        return ParticipantRecord(*row)

    def participants(self) -> tuple[ParticipantRecord, ...]:
        """Every participant: people in index order, then pilots, then scripted participants, then simulated ones."""
        self._require_open()
        rows = self._connection.execute(
            f"{_SELECT_PARTICIPANTS} ORDER BY CASE kind WHEN 'human' THEN 0 WHEN 'pilot' THEN 1 "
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

    # ------------------------------------------------------------------ sessions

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
                    _int(record.seed),
                    _int(record.position),
                    _int(record.order_id),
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
        row = self._connection.execute(f"{_SELECT_SESSIONS} WHERE session_id = ?", (int(session_id),)).fetchone()
        if row is None:
            raise errors.UnknownRecordError(f"no session {session_id} in {self.path}")
        return _session_from_row(row)

    def sessions(self, participant_id: str | None = None) -> tuple[SessionRecord, ...]:
        """Every session (of one participant when given), in the order they started."""
        self._require_open()
        sql, params = _SELECT_SESSIONS, ()
        if participant_id is not None:
            sql, params = sql + " WHERE participant_id = ?", (self.participant(participant_id).participant_id,)
        return tuple(_session_from_row(row) for row in self._connection.execute(sql + " ORDER BY session_id", params))

    # ------------------------------------------------------------------ steps and episodes

    @staticmethod
    def _step_row(step: StepRecord) -> tuple[Any, ...]:
        blob = step.observation
        return (
            int(step.session_id),
            int(step.step_index),
            int(step.episode_index),
            int(step.episode_step),
            float(step.monotonic_time),
            float(step.wall_time),
            blob.data if blob else None,
            blob.dtype if blob else None,
            ",".join(map(str, blob.shape)) if blob else None,
            blob.codec if blob else None,
            int(step.policy_action),
            int(step.executed_action),
            float(step.env_reward),
            step.feedback_kind,
            _int(step.feedback_label),
            int(bool(step.passive)),
            _float(step.epistemic_uncertainty),
            _float(step.aleatoric_uncertainty),
            int(bool(step.query)),
            step.query_cause,
            int(bool(step.updated)),
        )

    def append_step(self, step: StepRecord) -> None:
        """Commit one decision record now (durable against a crash of the program when this returns)."""
        self._require_writable()
        self._require_running(step.session_id)
        try:
            self._connection.execute(_INSERT_STEP, self._step_row(step))
        except sqlite3.IntegrityError as error:
            raise errors.RecordError(
                f"step {step.step_index} of session {step.session_id} cannot be stored: {error}"
            ) from error
        except (sqlite3.Error, OSError) as error:
            self._raise(error, f"storing step {step.step_index} of session {step.session_id}")
        self._after_commit(durable=False)

    def append_steps(self, steps: Iterable[StepRecord]) -> None:
        """Commit several decision records in one transaction (all or none)."""
        steps = tuple(steps)
        for session_id in {s.session_id for s in steps}:
            self._require_running(session_id)
        with self._transaction(f"storing {len(steps)} steps", durable=False) as connection:
            try:
                connection.executemany(_INSERT_STEP, [self._step_row(s) for s in steps])
            except sqlite3.IntegrityError as error:
                raise errors.RecordError(f"steps cannot be stored: {error}") from error

    def append_step_audit(self, audit: StepAuditRecord) -> None:
        """Commit the audit of a stored step of a running session now (as ``append_step``, not synced at once)."""
        self._require_writable()
        self._require_running(audit.session_id)
        row = (
            int(audit.session_id),
            int(audit.step_index),
            _int(audit.oracle_action),
            None if audit.label_right is None else int(bool(audit.label_right)),
            None if audit.in_region is None else int(bool(audit.in_region)),
        )
        try:
            self._connection.execute(_INSERT_STEP_AUDIT, row)
        except sqlite3.IntegrityError as error:
            raise errors.RecordError(
                f"the audit of step {audit.step_index} of session {audit.session_id} cannot be stored "
                f"(expected a stored step without an audit): {error}"
            ) from error
        except (sqlite3.Error, OSError) as error:
            self._raise(error, f"storing the audit of step {audit.step_index} of session {audit.session_id}")
        self._after_commit(durable=False)

    def step_audits(self, session_id: int) -> tuple[StepAuditRecord, ...]:
        """The step audits of a session in step order (none for a person's session or a store made before them)."""
        self._require_open()
        if not self.has_step_audits_table():  # a store made before them, read-only
            return ()
        cursor = self._connection.execute(
            f"SELECT {', '.join(STEP_AUDIT_COLUMNS)} FROM step_audits WHERE session_id = ? ORDER BY step_index",
            (int(session_id),),
        )
        return tuple(
            StepAuditRecord(
                session, step, oracle, None if right is None else bool(right), None if region is None else bool(region)
            )
            for session, step, oracle, right, region in cursor
        )

    def append_episode(self, episode: EpisodeRecord) -> None:
        """Commit one episode's summary now and sync it (with the steps before it)."""
        self._require_writable()
        self._require_running(episode.session_id)
        row = _record_row(episode, _EPISODE_COLUMNS)
        try:
            self._connection.execute(_INSERT_EPISODE, row)
        except sqlite3.IntegrityError as error:
            raise errors.RecordError(
                f"episode {episode.episode_index} of session {episode.session_id} cannot be stored: {error}"
            ) from error
        except (sqlite3.Error, OSError) as error:
            self._raise(error, f"storing episode {episode.episode_index} of session {episode.session_id}")
        self._after_commit(durable=True)  # an episode end often precedes a pause (training, a break)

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
                connection.executemany(_INSERT_EPISODE, [_record_row(e, _EPISODE_COLUMNS) for e in episodes])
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
        records = []
        for row in cursor:
            values = dict(zip(STEP_COLUMNS, row, strict=True))
            data, dtype, shape, codec = (
                values.pop(k) for k in ("observation", "observation_dtype", "observation_shape", "observation_codec")
            )
            blob = None
            if data is not None:
                dims = tuple(int(n) for n in shape.split(",")) if shape else ()
                blob = ObservationBlob(bytes(data), dtype, dims, codec)
            for key in ("passive", "query", "updated"):
                values[key] = bool(values[key])
            records.append(StepRecord(observation=blob, **values))
        return tuple(records)

    def episodes(self, session_id: int | None = None) -> tuple[EpisodeRecord, ...]:
        """Episode summaries (of one session when given), in order."""
        self._require_open()
        sql, params = f"SELECT {', '.join(_EPISODE_COLUMNS)} FROM episodes", ()
        if session_id is not None:
            sql, params = sql + " WHERE session_id = ?", (int(session_id),)
        rows = self._connection.execute(sql + " ORDER BY session_id, episode_index", params)
        records = []
        for row in rows:
            values = dict(zip(_EPISODE_COLUMNS, row, strict=True))
            values["evaluation"] = bool(values["evaluation"])
            records.append(EpisodeRecord(**values))
        return tuple(records)

    # ------------------------------------------------------------------ questionnaires

    def _store_instrument(self, instrument: Instrument) -> None:
        row = self._connection.execute(
            "SELECT source_text FROM instruments WHERE instrument = ? AND version = ?",
            (instrument.id, instrument.version),
        ).fetchone()
        if row is None:
            if not instrument.source_text:
                raise errors.RecordError(
                    f"{instrument.key}: expected an instrument read from a data file (no source text)"
                )
            self._connection.execute(
                "INSERT INTO instruments (instrument, version, source_format, source_text) VALUES (?, ?, ?, ?)",
                (instrument.id, instrument.version, instrument.source_format, instrument.source_text),
            )
        elif row[0] != instrument.source_text:
            raise errors.RecordError(
                f"{instrument.key}: this store administered a different form under the same id and version; "
                "a changed form needs a new version"
            )

    def stored_instruments(self) -> InstrumentLibrary:
        """The exact forms this store administered (saved with the first answers to each)."""
        self._require_open()
        rows = self._connection.execute(
            "SELECT instrument, version, source_format, source_text FROM instruments ORDER BY instrument, version"
        )
        return InstrumentLibrary(
            tuple(parse_instrument(text, f"{self.path}:instruments/{i}-{v}", fmt) for i, v, fmt, text in rows)
        )

    def append_form(
        self,
        answers: CheckedAnswers,
        *,
        participant_id: str,
        wall_time: float | None = None,
        item_times: Mapping[str, float] | None = None,
        condition: str | None = None,
        phase_id: str | None = None,
        attempt: int = 1,
        session_id: int | None = None,
    ) -> tuple[AnswerRecord | TextAnswerRecord, ...]:
        """Store a completed form, every raw answer with its time, in one transaction.

        ``answers`` were checked by ``questionnaires.check_answers`` and are trusted;
        the form itself is saved with the first answers to it. Which phase, condition
        and session the form belongs to is the ledger's (``StudyLedger.record_questionnaire``).
        ``item_times`` may give the time each item was answered (default: ``wall_time``).
        Int answers go to ``answers``, free text and rankings to ``text_answers``
        (their representation: ``data.schema.TEXT_ANSWERS``); the records come back in form order.
        """
        self._require_writable()
        if not isinstance(answers, CheckedAnswers):
            raise errors.RecordError(
                "append_form: expected questionnaires.CheckedAnswers (see questionnaires.check_answers), "
                f"got {type(answers).__name__}"
            )
        instrument = answers.instrument
        pid = self.participant(participant_id).participant_id
        now = self._clock() if wall_time is None else _unix_time("append_form: wall_time", wall_time)
        times = _item_times(instrument.key, tuple(answers), item_times or {}, now)
        with self._transaction(f"storing the {instrument.key} form of participant {pid!r}") as connection:
            self._store_instrument(instrument)
            if phase_id is not None:
                self._require_no_form(pid, phase_id, attempt, instrument.key)
            try:
                cursor = connection.execute(
                    "INSERT INTO forms (participant_id, session_id, phase_id, attempt, condition, instrument, "
                    "version, wall_time) VALUES (?, ?, ?, ?, ?, ?, ?, ?)",
                    (pid, session_id, phase_id, attempt, condition, instrument.id, instrument.version, now),
                )
            except sqlite3.IntegrityError as error:
                raise errors.RecordError(
                    f"the {instrument.key} form of participant {pid!r} cannot be stored: {error}"
                ) from error
            form_id = int(cursor.lastrowid)
            integers = {item: value for item, value in answers.items() if instrument.item(item).kind in INTEGER_KINDS}
            texts = {
                item: _text_answer(instrument, item, value) for item, value in answers.items() if item not in integers
            }
            connection.executemany(
                "INSERT INTO answers (form_id, item, value, wall_time) VALUES (?, ?, ?, ?)",
                [(form_id, item, value, times[item]) for item, value in integers.items()],
            )
            connection.executemany(
                "INSERT INTO text_answers (form_id, item, kind, text, wall_time) VALUES (?, ?, ?, ?, ?)",
                [(form_id, item, kind, text, times[item]) for item, (kind, text) in texts.items()],
            )
        where = (condition, phase_id, attempt, session_id, form_id)
        return tuple(
            AnswerRecord(pid, instrument.id, instrument.version, item, value, times[item], *where)
            if item in integers
            else TextAnswerRecord(pid, instrument.id, instrument.version, item, *texts[item], times[item], *where)
            for item, value in answers.items()
        )

    def _require_no_form(self, participant_id: str, phase_id: str, attempt: int, key: str) -> None:
        row = self._connection.execute(
            "SELECT form_id FROM forms WHERE participant_id = ? AND phase_id = ? AND attempt = ?",
            (participant_id, phase_id, attempt),
        ).fetchone()
        if row is not None:
            raise errors.StoreStateError(
                f"participant {participant_id!r} has a form for attempt {attempt} at phase {phase_id!r} already "
                f"(form {row[0]}); a phase attempt stores one form, so this {key} form is not stored"
            )

    def _form_rows(self, sql: str, participant_id: str | None) -> list[tuple[Any, ...]]:
        """Rows of ``sql`` (columns participant, instrument, version, item, ..., form_id last; forms aliased ``f``),
        of one participant when given, by form then the item order of the form's instrument."""
        params: tuple[Any, ...] = ()
        if participant_id is not None:
            sql, params = sql + " WHERE f.participant_id = ?", (self.participant(participant_id).participant_id,)
        rows = self._connection.execute(sql, params).fetchall()
        item_order = {
            (instrument.id, instrument.version): {item: n for n, item in enumerate(instrument.item_ids)}
            for instrument in self.stored_instruments().instruments
        }
        rows.sort(key=lambda r: (r[-1], item_order[(r[1], r[2])][r[3]]))
        return rows

    def answers(self, participant_id: str | None = None) -> tuple[AnswerRecord, ...]:
        """Every stored answer (of one participant when given), by form then form order of items."""
        self._require_open()
        sql = (
            "SELECT f.participant_id, f.instrument, f.version, a.item, a.value, a.wall_time, f.condition, "
            "f.phase_id, f.attempt, f.session_id, f.form_id FROM answers a JOIN forms f USING (form_id)"
        )
        return tuple(AnswerRecord(*row) for row in self._form_rows(sql, participant_id))

    def text_answers(self, participant_id: str | None = None) -> tuple[TextAnswerRecord, ...]:
        """Every stored free-text and ranking answer (of one participant when given), by form then form order."""
        self._require_open()
        if not self.has_text_answers_table():  # a store made before them, read-only
            return ()
        sql = (
            "SELECT f.participant_id, f.instrument, f.version, t.item, t.kind, t.text, t.wall_time, f.condition, "
            "f.phase_id, f.attempt, f.session_id, f.form_id FROM text_answers t JOIN forms f USING (form_id)"
        )
        return tuple(TextAnswerRecord(*row) for row in self._form_rows(sql, participant_id))

    # ------------------------------------------------------------------ events

    def _insert_event(self, event: EventRecord) -> int:
        cursor = self._connection.execute(
            "INSERT INTO events (kind, wall_time, monotonic_time, participant_id, session_id, payload) "
            "VALUES (?, ?, ?, ?, ?, ?)",
            (
                event.kind,
                float(event.wall_time),
                _float(event.monotonic_time),
                event.participant_id,
                _int(event.session_id),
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
