"""The data package's exception hierarchy: every error says what was expected and what came.

All are ``ValueError`` subclasses through ``DataError``. Errors of the study
protocol itself (a duplicate participant id, a phase out of order) are raised as
``study_protocol``'s own types; answers that do not fit a form as
``questionnaires.AnswerError``.
"""

from __future__ import annotations


class DataError(ValueError):
    """Base class of the data package's errors."""


class RecordError(DataError):
    """A record with a field out of its domain (an unknown feedback kind, a negative count...)."""


class StoreExistsError(DataError):
    """Creating a store at a path that exists: a study file is never overwritten."""


class StoreNotFoundError(DataError):
    """Opening a store that does not exist."""


class StoreLocationError(DataError):
    """The store cannot be created or opened there (no such directory, not writable...)."""


class StoreFaultError(StoreLocationError):
    """The file system refused to read or write the store (read-only, full, failing disk...).

    The message says what happened, what to do and that what was stored before is
    kept; a store that had a fault takes no more records (reopen it once fixed).
    """


class StoreReadOnlyError(StoreFaultError):
    """The store file or its folder cannot be written (read-only file, folder or file system)."""


class StoreFullError(StoreFaultError):
    """The disk (or quota) holding the store is full."""


class StoreIOError(StoreFaultError):
    """Reading or writing the store failed (a disk I/O error, a damaged file)."""


class StoreLockedError(DataError):
    """Another process has the store open for writing; ``pid`` names it when known."""

    def __init__(self, message: str, pid: int | None) -> None:
        self.pid = pid
        super().__init__(message)


class NotAStoreError(DataError):
    """The file is not a study store of this package (or of an unknown schema version)."""


class StoreStateError(DataError):
    """An operation that the store's state does not allow (closed, read-only, session not running...)."""


class UnknownRecordError(DataError, LookupError):
    """A participant or session id that the store does not hold."""
