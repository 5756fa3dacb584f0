"""Record types, the SQLite study store and its exports.

``data.exports`` (pandas) is imported on demand, so that writing processes do
not pay for pandas: ``from data.exports import scores_table, write_exports``.
"""

from data.errors import (
    DataError,
    NotAStoreError,
    RecordError,
    StoreExistsError,
    StoreLocationError,
    StoreLockedError,
    StoreNotFoundError,
    StoreStateError,
    UnknownRecordError,
)
from data.records import (
    EVENT_KINDS,
    FEEDBACK_KINDS,
    QUERY_CAUSES,
    AnswerRecord,
    EpisodeRecord,
    EventRecord,
    ObservationBlob,
    ParticipantRecord,
    PhaseAttempt,
    SessionRecord,
    StepRecord,
    decode_observation,
    encode_observation,
    summarize_episode,
)
from data.schema import SCHEMA_VERSION
from data.store import StudyStore, lock_path_for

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
    "StepRecord",
    "StoreExistsError",
    "StoreLocationError",
    "StoreLockedError",
    "StoreNotFoundError",
    "StoreStateError",
    "StudyStore",
    "UnknownRecordError",
    "decode_observation",
    "encode_observation",
    "lock_path_for",
    "summarize_episode",
]
