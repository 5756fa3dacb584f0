"""The study store: one SQLite file per study (WAL journal), written as things happen.

Who does what. The store only stores: it keeps the records (the SQL), makes
them durable, holds the writer's lock, recovers after a crash and reads the
records back. It decides nothing about the study: registering participants
(their index, condition order and seeds), the phase plan, which phase may be
begun or completed, and which questionnaire belongs where are the study
ledger's (``data.ledger.StudyLedger``), which applies the rules of
``study_protocol.progress`` and writes through the record-level methods here.

Records are append-only: rows are inserted and never deleted; the only updates
are status changes (a session ends or is interrupted, a phase attempt is
completed, a participant withdraws or finishes). The one exception is a
person's erasure on request (``erase_participant``): their records are deleted,
their row and an audit event stay. ``atomic`` makes several
writes one transaction (the app stores a form with its phase's completion so).

The modules, one job each:

- ``study_store``: ``StudyStore``, created or opened (safety, recovery);
- ``core``: its connection, transactions and faults;
- ``participants``, ``sessions``, ``forms``, ``events``: the families of records;
- ``rows``: how records become rows and back;
- ``connection``: SQLite connections, the schema check and upgrade;
- ``durability``: the WAL's fsync off the frame loop;
- ``locking``: one writer per store file.
"""

from data.store.locking import identity_lock_path_for, lock_path_for
from data.store.rows import STEP_AUDIT_COLUMNS, STEP_COLUMNS
from data.store.study_store import StudyStore

__all__ = ["STEP_AUDIT_COLUMNS", "STEP_COLUMNS", "StudyStore", "identity_lock_path_for", "lock_path_for"]
