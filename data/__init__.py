"""Record types, the SQLite study store, the study ledger and the exports.

``StudyStore`` keeps the records (durably, under a lock); ``StudyLedger`` registers
participants and moves them through the phase plan by the rules of
``study_protocol.progress``, writing through the store.

``data.exports`` (pandas) is imported on demand, so that writing processes do
not pay for pandas: ``from data.exports import scores_table, write_exports``; so
are ``data.export_records`` (every record as long tables, ``icreate export``),
``data.roster`` (the experimenter's list of participants) and
``data.experimenter`` (the ``icreate participants`` and ``icreate export`` commands).
"""

from data.errors import (
    DataError,
    NotAStoreError,
    RecordError,
    StoreExistsError,
    StoreFaultError,
    StoreFullError,
    StoreIOError,
    StoreLocationError,
    StoreLockedError,
    StoreNotFoundError,
    StoreReadOnlyError,
    StoreStateError,
    UnknownRecordError,
)
from data.ledger import StudyLedger
from data.observations import ObservationBlob, decode_observation, encode_observation
from data.records import (
    EVENT_KINDS,
    FEEDBACK_KINDS,
    QUERY_CAUSES,
    AnswerRecord,
    EpisodeRecord,
    EventRecord,
    ParticipantRecord,
    PhaseAttempt,
    SessionRecord,
    StepAuditRecord,
    StepRecord,
    TextAnswerRecord,
    summarize_episode,
)
from data.schema import SCHEMA_VERSION
from data.store import StudyStore, identity_lock_path_for, lock_path_for

__all__ = [
    "EVENT_KINDS",
    "FEEDBACK_KINDS",
    "QUERY_CAUSES",
    "SCHEMA_VERSION",
    "AnswerRecord",
    "DataError",
    "EpisodeRecord",
    "EventRecord",
    "NotAStoreError",
    "ObservationBlob",
    "ParticipantRecord",
    "PhaseAttempt",
    "RecordError",
    "SessionRecord",
    "TextAnswerRecord",
    "StepAuditRecord",
    "StepRecord",
    "StoreExistsError",
    "StoreFaultError",
    "StoreFullError",
    "StoreIOError",
    "StoreLocationError",
    "StoreLockedError",
    "StoreNotFoundError",
    "StoreReadOnlyError",
    "StoreStateError",
    "StudyLedger",
    "StudyStore",
    "UnknownRecordError",
    "decode_observation",
    "encode_observation",
    "identity_lock_path_for",
    "lock_path_for",
    "summarize_episode",
]
