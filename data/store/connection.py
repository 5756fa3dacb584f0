"""The store's SQLite connections: opened, configured for writing, their schema checked and brought up to date.

A writer's connection keeps a write-ahead log (WAL, ``synchronous=NORMAL``); a
reader's is read-only and takes no lock, and on a read-only folder or medium it
reads the file as immutable when no ``-wal`` file holds records beyond the main
file. Every connection is checked to be a study store of a schema version this
package reads (``data.schema``); opening for writing brings an older schema up
to date (``upgrade_schema``, ``add_form_index``, ``add_missing_table``), each in
one transaction of the store, so a failure leaves the store as it was.
"""

from __future__ import annotations

import contextlib
import os
import sqlite3
import urllib.parse
from collections.abc import Callable
from pathlib import Path

import data.errors as errors
from data.faults import fault_kind, is_fault, store_fault
from data.schema import (
    APPLICATION_ID,
    FORMS_INDEX,
    FORMS_INDEX_NAME,
    PARTICIPANTS,
    READABLE_SCHEMA_VERSIONS,
    SCHEMA_VERSION,
)
from data.store.rows import PARTICIPANT_COLUMNS

Transaction = Callable[[str], contextlib.AbstractContextManager[sqlite3.Connection]]
"""The store's transaction: ``with transaction(doing) as connection`` commits all of its writes or none."""


def check_directory(path: Path) -> None:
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


def check_schema(connection: sqlite3.Connection, path: Path, doing: str) -> int:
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


def connect_reader(path: Path) -> sqlite3.Connection:
    """A read-only connection whose schema was checked; on a read-only folder or medium the file is read as immutable."""
    doing = "opening it read-only"
    try:
        connection = _connect(path, "ro")
    except sqlite3.OperationalError as error:
        raise store_fault(error, path, doing) from error
    try:
        check_schema(connection, path, doing)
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
        check_schema(connection, path, doing)
    except BaseException:
        connection.close()
        raise
    return connection


def connect_new_writer(path: Path) -> sqlite3.Connection:
    """A writing connection to the file of a new store (just created, still empty)."""
    connection = _connect(path, "rw")
    try:
        _configure_writer(connection, path)
    except BaseException:
        connection.close()
        raise
    return connection


def connect_writer(path: Path, doing: str) -> tuple[sqlite3.Connection, int]:
    """A writing connection to an existing store whose schema was checked, and the schema's version."""
    try:
        connection = _connect(path, "rw")
    except sqlite3.OperationalError as error:
        raise store_fault(error, path, doing) from error
    try:
        version = check_schema(connection, path, doing)
        _configure_writer(connection, path)
    except BaseException as error:
        connection.close()
        if is_fault(error):
            raise store_fault(error, path, doing) from error
        raise
    return connection, version


def has_table(connection: sqlite3.Connection, name: str) -> bool:
    """The store has the table ``name``."""
    row = connection.execute("SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = ?", (name,))
    return row.fetchone() is not None


def add_missing_table(connection: sqlite3.Connection, transaction: Transaction, name: str, sql: str, what: str) -> None:
    """Give a store made before the table ``name`` existed that table (every other record stays as it is)."""
    if not has_table(connection, name):
        with transaction(f"adding the table of {what}"):
            connection.execute(sql)


def upgrade_schema(connection: sqlite3.Connection, transaction: Transaction, path: Path, version: int) -> bool:
    """Bring a version-1 store to version 2 (participant kinds and statuses, indices per kind); True if it did.

    SQLite cannot change a table's CHECK constraints, so the participants table is
    rebuilt (SQLite's documented procedure: foreign keys off, copy, drop, rename,
    check) in one transaction: every row is kept as it was, and a failure leaves
    the store at version 1.
    """
    if version >= SCHEMA_VERSION:
        return False
    connection.execute("PRAGMA foreign_keys = OFF")  # only outside a transaction; the rename needs it off
    try:
        with transaction(f"upgrading the schema from version {version} to {SCHEMA_VERSION}"):
            columns = ", ".join(PARTICIPANT_COLUMNS)
            connection.execute(PARTICIPANTS.replace("CREATE TABLE participants", "CREATE TABLE participants_v2", 1))
            connection.execute(f"INSERT INTO participants_v2 ({columns}) SELECT {columns} FROM participants")
            connection.execute("DROP TABLE participants")
            connection.execute("ALTER TABLE participants_v2 RENAME TO participants")
            broken = connection.execute("PRAGMA foreign_key_check").fetchall()
            if broken:
                raise errors.StoreStateError(
                    f"upgrading {path} to schema version {SCHEMA_VERSION}: expected every record's "
                    f"participant to exist, got {len(broken)} without (first: {broken[0]}); nothing was changed"
                )
            connection.execute("UPDATE metadata SET value = ? WHERE key = 'schema_version'", (str(SCHEMA_VERSION),))
    finally:
        connection.execute("PRAGMA foreign_keys = ON")
    return True


def add_form_index(connection: sqlite3.Connection, transaction: Transaction) -> list[int]:
    """Give a store made before the one-form-per-phase-attempt index that index; [] or the forms that prevent it.

    A store whose forms already break the rule (an earlier version stored a form
    twice) keeps them (records are never deleted): the ids of the later copies go
    into the ``store_opened`` event, and ``append_form`` still refuses new copies.
    """
    present = connection.execute(
        "SELECT 1 FROM sqlite_master WHERE type = 'index' AND name = ?", (FORMS_INDEX_NAME,)
    ).fetchone()
    if present:
        return []
    try:
        with transaction("adding the index of one form per phase attempt"):
            connection.execute(FORMS_INDEX)
    except sqlite3.IntegrityError:
        rows = connection.execute(
            "SELECT f.form_id FROM forms f WHERE f.phase_id IS NOT NULL AND EXISTS (SELECT 1 FROM forms g "
            "WHERE g.participant_id = f.participant_id AND g.phase_id = f.phase_id AND g.attempt = f.attempt "
            "AND g.form_id < f.form_id) ORDER BY f.form_id"
        )
        return [r[0] for r in rows]
    return []
