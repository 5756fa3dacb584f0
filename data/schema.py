"""The SQLite schema of a study store (one file per study, WAL journal).

Raw data only: every decision, episode, answer and event as it happened. Scores
and summaries are computed by ``data.exports`` when needed, from these tables.
"""

from __future__ import annotations

SCHEMA_VERSION = 2
"""Version 2: participant kinds 'pilot' and 'scripted', the status 'erased', participant indices per kind
(``PARTICIPANTS``). A version-1 store is read as it is and upgraded when first opened for writing
(``data.store``); version 1 gained ``FORMS_INDEX`` later, which a store made before gets the same way."""
READABLE_SCHEMA_VERSIONS = (1, 2)
"""Versions this package opens: 1 (upgraded to 2 when opened for writing) and 2."""
APPLICATION_ID = 0x1C2EA7E0  # PRAGMA application_id: marks the file as an icreate study store

FORMS_INDEX_NAME = "forms_one_per_phase_attempt"
FORMS_INDEX = f"CREATE UNIQUE INDEX {FORMS_INDEX_NAME} ON forms (participant_id, phase_id, attempt)"
"""One form per phase attempt (forms outside a phase, with phase_id NULL, are not limited)."""

PARTICIPANTS = """CREATE TABLE participants (
    participant_id    TEXT PRIMARY KEY NOT NULL COLLATE NOCASE,
    kind              TEXT NOT NULL CHECK (kind IN ('human','pilot','scripted','simulated')),
    participant_index INTEGER,
    order_id          INTEGER,
    practice_seed     INTEGER,
    status            TEXT NOT NULL DEFAULT 'active' CHECK (status IN ('active','withdrawn','finished','erased')),
    created_wall      REAL NOT NULL,
    UNIQUE (kind, participant_index),
    CHECK ((kind = 'simulated') = (participant_index IS NULL))
)"""
"""Participants; people, pilots and scripted participants are each numbered from 0 (``participant_index``
selects the order and seeds), so a pilot or a scripted run takes no person's order slot."""
TEXT_ANSWERS_NAME = "text_answers"
TEXT_ANSWERS = """CREATE TABLE text_answers (
    form_id   INTEGER NOT NULL REFERENCES forms (form_id),
    item      TEXT NOT NULL,
    kind      TEXT NOT NULL CHECK (kind IN ('free_text','ranking')),
    text      TEXT CHECK (kind = 'free_text' OR (text IS NOT NULL AND json_valid(text))),
    wall_time REAL NOT NULL,
    PRIMARY KEY (form_id, item)
) WITHOUT ROWID"""
"""The answers that are not one integer, beside ``answers`` (which keeps the int answers of the same forms).

- ``kind = 'free_text'``: ``text`` is what the participant typed, verbatim (UTF-8,
  newlines kept); ``''`` for an optional item left empty; NULL for "prefer not to say".
- ``kind = 'ranking'``: ``text`` is a JSON array in rank order (rank 1 first) of
  ``{"option": <id>, "label": <shown>}``, e.g. ``[{"option": "EQ", "label": "Teaching session 2"}, ...]``:
  the id is the condition code, the label what the participant saw; every option once.

Added beside version 2's participant kinds; a store made before gets it when opened for writing
(readers of such a store see no text answers)."""

STEP_AUDITS_NAME = "step_audits"
STEP_AUDITS = """CREATE TABLE step_audits (
    session_id    INTEGER NOT NULL,
    step_index    INTEGER NOT NULL,
    oracle_action INTEGER,
    label_right   INTEGER CHECK (label_right IN (0, 1)),
    in_region     INTEGER CHECK (in_region IN (0, 1)),
    PRIMARY KEY (session_id, step_index),
    FOREIGN KEY (session_id, step_index) REFERENCES steps (session_id, step_index)
) WITHOUT ROWID"""
"""What the oracle said of a stored step of a simulated run (``data.records.StepAuditRecord``), beside ``steps``.

A table of its own rather than nullable columns of ``steps``: only simulated teachers know the
oracle, so a person's steps (the study's records, written in the frame loop) keep their row and
their cost, the steps table of an existing store is never altered (no schema version to bump:
every reader of version 2 reads the steps as before), and erasing or exporting a session takes
its audits with a join. NULL: not known
(``oracle_action``), no teacher label at the step (``label_right``), no region (``in_region``).
Added beside version 2's participant kinds, as ``TEXT_ANSWERS``: a store made before gets it when
opened for writing (readers of such a store see no audits)."""

_FEEDBACK = "'correction','reward','punishment','hold','unsure'"
_CAUSES = "'epistemic','aleatoric','both'"

TABLES = f"""
CREATE TABLE metadata (
    key   TEXT PRIMARY KEY NOT NULL,
    value TEXT NOT NULL
);

CREATE TABLE study (
    study_id     INTEGER PRIMARY KEY CHECK (study_id = 1),
    name         TEXT,
    seed         INTEGER,
    config_toml  TEXT,
    config_hash  TEXT,
    created_wall REAL NOT NULL
);

CREATE TABLE condition_orders (
    order_id  INTEGER NOT NULL,
    position  INTEGER NOT NULL CHECK (position >= 1),
    condition TEXT NOT NULL,
    PRIMARY KEY (order_id, position)
);

{PARTICIPANTS};

CREATE TABLE assignments (
    participant_id TEXT NOT NULL REFERENCES participants (participant_id),
    position       INTEGER NOT NULL CHECK (position >= 1),
    condition      TEXT NOT NULL,
    seed           INTEGER NOT NULL,
    PRIMARY KEY (participant_id, position),
    UNIQUE (participant_id, condition)
);

CREATE TABLE phases (
    participant_id TEXT NOT NULL REFERENCES participants (participant_id),
    phase_id       TEXT NOT NULL,
    attempt        INTEGER NOT NULL CHECK (attempt >= 1),
    kind           TEXT NOT NULL,
    status         TEXT NOT NULL CHECK (status IN ('started','completed')),
    started_wall   REAL NOT NULL,
    ended_wall     REAL,
    PRIMARY KEY (participant_id, phase_id, attempt)
);

CREATE TABLE sessions (
    session_id     INTEGER PRIMARY KEY,
    participant_id TEXT NOT NULL REFERENCES participants (participant_id),
    kind           TEXT NOT NULL CHECK (kind IN ('practice','teaching','simulated')),
    task           TEXT NOT NULL,
    condition      TEXT,
    seed           INTEGER,
    position       INTEGER,
    order_id       INTEGER,
    phase_id       TEXT,
    attempt        INTEGER NOT NULL DEFAULT 1 CHECK (attempt >= 1),
    settings       TEXT NOT NULL DEFAULT '{{}}' CHECK (json_valid(settings)),
    status         TEXT NOT NULL CHECK (status IN ('running','completed','interrupted')),
    started_wall   REAL NOT NULL,
    ended_wall     REAL
);
CREATE INDEX sessions_by_participant ON sessions (participant_id, condition);

CREATE TABLE steps (
    session_id            INTEGER NOT NULL REFERENCES sessions (session_id),
    step_index            INTEGER NOT NULL,
    episode_index         INTEGER NOT NULL,
    episode_step          INTEGER NOT NULL,
    monotonic_time        REAL NOT NULL,
    wall_time             REAL NOT NULL,
    observation           BLOB,
    observation_dtype     TEXT,
    observation_shape     TEXT,
    observation_codec     TEXT CHECK (observation_codec IN ('raw','zlib')),
    policy_action         INTEGER NOT NULL,
    executed_action       INTEGER NOT NULL,
    env_reward            REAL NOT NULL,
    feedback_kind         TEXT CHECK (feedback_kind IN ({_FEEDBACK})),
    feedback_label        INTEGER,
    passive               INTEGER NOT NULL CHECK (passive IN (0, 1)),
    epistemic_uncertainty REAL,
    aleatoric_uncertainty REAL,
    query                 INTEGER NOT NULL CHECK (query IN (0, 1)),
    query_cause           TEXT CHECK (query_cause IN ({_CAUSES})),
    updated               INTEGER NOT NULL CHECK (updated IN (0, 1)),
    PRIMARY KEY (session_id, step_index)
) WITHOUT ROWID;

{STEP_AUDITS};

CREATE TABLE episodes (
    session_id                INTEGER NOT NULL REFERENCES sessions (session_id),
    episode_index             INTEGER NOT NULL,
    episode_return            REAL NOT NULL,
    length                    INTEGER NOT NULL,
    corrections               INTEGER NOT NULL,
    rewards                   INTEGER NOT NULL,
    punishments               INTEGER NOT NULL,
    passive_rewards           INTEGER NOT NULL,
    queries_epistemic         INTEGER NOT NULL,
    queries_aleatoric         INTEGER NOT NULL,
    queries_total             INTEGER NOT NULL,
    uncertain_ratio_epistemic REAL NOT NULL,
    uncertain_ratio_aleatoric REAL NOT NULL,
    uncertain_ratio_any       REAL NOT NULL,
    evaluation                INTEGER NOT NULL CHECK (evaluation IN (0, 1)),
    wall_time                 REAL,
    PRIMARY KEY (session_id, episode_index)
);

CREATE TABLE instruments (
    instrument    TEXT NOT NULL,
    version       TEXT NOT NULL,
    source_format TEXT NOT NULL CHECK (source_format IN ('toml','json')),
    source_text   TEXT NOT NULL,
    PRIMARY KEY (instrument, version)
);

CREATE TABLE forms (
    form_id        INTEGER PRIMARY KEY,
    participant_id TEXT NOT NULL REFERENCES participants (participant_id),
    session_id     INTEGER REFERENCES sessions (session_id),
    phase_id       TEXT,
    attempt        INTEGER NOT NULL DEFAULT 1,
    condition      TEXT,
    instrument     TEXT NOT NULL,
    version        TEXT NOT NULL,
    wall_time      REAL NOT NULL,
    FOREIGN KEY (instrument, version) REFERENCES instruments (instrument, version)
);

{FORMS_INDEX};

CREATE TABLE answers (
    form_id   INTEGER NOT NULL REFERENCES forms (form_id),
    item      TEXT NOT NULL,
    value     INTEGER NOT NULL,
    wall_time REAL NOT NULL,
    PRIMARY KEY (form_id, item)
) WITHOUT ROWID;

{TEXT_ANSWERS};

CREATE TABLE events (
    event_id       INTEGER PRIMARY KEY,
    kind           TEXT NOT NULL,
    wall_time      REAL NOT NULL,
    monotonic_time REAL,
    participant_id TEXT REFERENCES participants (participant_id),
    session_id     INTEGER REFERENCES sessions (session_id),
    payload        TEXT NOT NULL DEFAULT '{{}}' CHECK (json_valid(payload))
);
"""
