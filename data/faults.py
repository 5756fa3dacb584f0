"""SQLite and file-system faults of a study store as one clear line each.

``store_fault`` turns what SQLite or the OS raised (a read-only file or folder,
a full disk, an I/O error, a damaged file...) into a ``data.errors`` type whose
message says what happened, what to do and what of the study is safe. It is a
pure function of the error; the store decides when to call it (``is_fault``
tells a fault from a bug: a constraint violation or a misuse of the connection
is not a fault of the disk).
"""

from __future__ import annotations

import errno
import sqlite3
from pathlib import Path

import data.errors as errors

# SQLite's primary result codes (the low byte of an extended code such as SQLITE_IOERR_WRITE).
_PERM, _BUSY, _LOCKED, _READONLY, _IOERR, _CORRUPT, _FULL, _CANTOPEN, _NOTADB = 3, 5, 6, 8, 10, 11, 13, 14, 26
_FULL_ERRNOS = {errno.ENOSPC, errno.EDQUOT}
_READ_ONLY_ERRNOS = {errno.EROFS, errno.EACCES, errno.EPERM}


def is_fault(error: BaseException) -> bool:
    """True for an error of the disk or the file (``store_fault`` describes it), False for a bug or a bad record."""
    if isinstance(error, OSError):
        return error.errno is not None
    # IntegrityError (a bad record) and ProgrammingError (a misuse) are DatabaseErrors too, but not faults.
    return isinstance(error, sqlite3.OperationalError) or type(error) is sqlite3.DatabaseError


def fault_kind(error: BaseException | None) -> str:
    """What kind of fault ``error`` is: full, read-only, io, damaged, not a database, cannot open, busy or other."""
    if error is None:
        return "other"
    if isinstance(error, OSError):
        if error.errno in _FULL_ERRNOS:
            return "full"
        if error.errno in _READ_ONLY_ERRNOS:
            return "read-only"
        return "io" if error.errno == errno.EIO else "other"
    code = (getattr(error, "sqlite_errorcode", None) or 0) & 0xFF
    return {
        _FULL: "full",
        _READONLY: "read-only",
        _PERM: "read-only",
        _IOERR: "io",
        _CORRUPT: "damaged",
        _NOTADB: "not a database",
        _CANTOPEN: "cannot open",
        _BUSY: "busy",
        _LOCKED: "busy",
    }.get(code, "other")


def _detail(error: BaseException) -> str:
    if isinstance(error, OSError):
        return f"{error.strerror or error}" + (f": {error.filename}" if error.filename else "")
    name = getattr(error, "sqlite_errorname", None)
    return f"{error}" + (f", {name}" if name else "")


def store_fault(error: BaseException, path: Path | str, doing: str, *, new: bool = False) -> errors.StoreFaultError:
    """The ``StoreFaultError`` subclass and one-line message for ``error``, raised while ``doing`` (e.g. "storing step 17").

    ``new`` for a store being created (nothing of a study is in it yet, so there is nothing to copy).
    """
    kept = "nothing was stored" if new else f"everything stored before is safe in {path}"
    copy = f"with the program closed, copy {path} and {path}-wal (if there is one)"
    kind = fault_kind(error)
    detail = _detail(error)
    if kind == "full":
        then = "create the store on another disk" if new else f"{copy} to a disk with room and go on from the copy"
        return errors.StoreFullError(
            f"the disk holding {path} is full ({detail}) while {doing}; {kept}. Free some space, or {then}"
        )
    if kind == "read-only":
        then = "create the store elsewhere" if new else f"{copy} to a writable folder and go on from the copy"
        return errors.StoreReadOnlyError(
            f"{path} cannot be written: the file or its folder is read-only ({detail}) while {doing}; {kept}. "
            f"Make the file and its folder writable, or {then}"
        )
    if kind == "io":
        then = "create the store on another disk" if new else f"{copy} to a healthy disk and go on from the copy"
        return errors.StoreIOError(
            f"reading or writing {path} failed ({detail}) while {doing}: the disk may be failing or was removed; "
            f"{kept}. Check the disk, then {then}"
        )
    if kind in ("damaged", "not a database"):
        return errors.StoreIOError(
            f"{path} is damaged ({detail}) while {doing}. Do not delete it: {copy} before anything else, then open "
            "the copy read-only to export what it holds"
        )
    if kind == "cannot open":
        return errors.StoreFaultError(
            f"cannot open {path} or the {path}-wal / -shm files next to it ({detail}) while {doing}; {kept}. "
            "Check that its folder exists and can be written and that those names are regular files"
        )
    if kind == "busy":
        return errors.StoreFaultError(
            f"{path} is busy ({detail}) while {doing}: another program (such as the sqlite3 tool) holds it; "
            f"{kept}. Close that program and try again"
        )
    return errors.StoreFaultError(f"{doing} in {path} failed ({detail}); {kept}")
