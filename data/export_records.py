"""Every record of a study store as long-format tables, for analysis in any tool (``icreate export``).

``record_tables`` reads a store (read-only is enough) into one pandas frame per
kind of record, one row per record:

- ``participants``: id, kind, status, index, order, the exclusion and its reason;
- ``answers``: one row per item answer, with the participant's kind, the
  condition and its position, the instrument's id and version, the item's number
  and text (a bipolar item's text is its two anchors), the raw value, when it was
  given and whether the scores use its form (``data.exports.answers_table``);
- ``text_answers``: one row per free-text answer, verbatim ('' left empty;
  ``declined`` for "prefer not to say"), and ``rankings``: one row per ranked
  condition of a ranking form (rank 1 = best, ``latest`` marks the form that
  counts) (``data.form_answers``);
- ``forms``: one row per submitted form (instrument, version, phase, attempt,
  condition, session, time, items answered);
- ``sessions`` (settings as JSON text), ``episodes``, ``events`` (payload as JSON
  text; a simulated run's ``informativeness`` event holds its
  ``session.InformativenessReport``) and ``steps`` (every decision; the observation
  itself is left out, its dtype, shape and codec stay, with ``has_observation``;
  a simulated run's steps carry their audit: ``oracle_action``, ``agent_right``
  (the policy's action is the oracle's), ``label_right`` and ``in_region``, empty
  where not known and for every person's step).

``write_record_tables`` writes each frame as CSV and Parquet, with a
``manifest.json`` (the store, its schema version and configuration hash, the
time, the rows per table). Exports are derived data: they never change the
store, and an existing file is never overwritten (a new folder each time).
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from pathlib import Path

import pandas as pd

from common.vocabulary import ParticipantKind
from data.errors import DataError
from data.exports import answers_table
from data.form_answers import ranking_table, text_answers_table
from data.ledger import StudyLedger
from data.store import STEP_COLUMNS, StudyStore

TABLE_NAMES = ("participants", "answers", "text_answers", "rankings", "forms", "sessions", "episodes", "events", "steps")
"""The tables written, in this order."""
_STEP_COLUMNS = tuple(c for c in STEP_COLUMNS if c != "observation")
"""The stored step's columns but the observation itself (its dtype, shape and codec stay)."""


def _read(store: StudyStore, sql: str) -> pd.DataFrame:
    return pd.read_sql_query(sql, store.connection)


def _participants(store: StudyStore) -> pd.DataFrame:
    exclusions = StudyLedger(store).exclusions()
    frame = _read(
        store,
        "SELECT participant_id, kind, status, participant_index, order_id, practice_seed, created_wall FROM participants",
    )
    frame["excluded"] = frame["participant_id"].isin(exclusions)
    frame["exclusion_reason"] = [exclusions.get(pid, "") for pid in frame["participant_id"]]
    return frame.astype({"participant_index": "Int64", "order_id": "Int64", "practice_seed": "Int64"})


def _item_text(item) -> str:
    """An item's question; a bipolar item (no text of its own) reads as its anchors."""
    return item.text or f"{item.left_anchor} - {item.right_anchor}"


def _answers(store: StudyStore) -> pd.DataFrame:
    table = answers_table(store, kinds=tuple(k.value for k in ParticipantKind))
    texts = {
        (i.id, i.version, item.id): _item_text(item) for i in store.stored_instruments().instruments for item in i.items
    }
    kinds = dict(store.connection.execute("SELECT participant_id, kind FROM participants"))
    table.insert(1, "participant_kind", table["participant_id"].map(kinds))
    keys = zip(table["instrument"], table["version"], table["item"], strict=True)
    table.insert(table.columns.get_loc("item_number") + 1, "item_text", [texts[key] for key in keys])
    return table


def _forms(store: StudyStore) -> pd.DataFrame:
    has_texts = store.has_text_answers_table()
    texts = "(SELECT COUNT(*) FROM text_answers t WHERE t.form_id = f.form_id)" if has_texts else "0"
    frame = _read(
        store,
        f"""
        SELECT f.form_id, f.participant_id, p.kind AS participant_kind, f.instrument, f.version, f.phase_id,
               f.attempt, f.condition, f.session_id, f.wall_time,
               (SELECT COUNT(*) FROM answers a WHERE a.form_id = f.form_id) + {texts} AS items
        FROM forms f JOIN participants p USING (participant_id) ORDER BY f.form_id""",
    )
    return frame.astype({"session_id": "Int64"})


def _sessions(store: StudyStore) -> pd.DataFrame:
    frame = _read(store, "SELECT * FROM sessions ORDER BY session_id")
    return frame.astype({"seed": "Int64", "position": "Int64", "order_id": "Int64"})


def _episodes(store: StudyStore) -> pd.DataFrame:
    frame = _read(store, "SELECT * FROM episodes ORDER BY session_id, episode_index")
    frame["evaluation"] = frame["evaluation"].astype(bool)
    return frame


def _events(store: StudyStore) -> pd.DataFrame:
    frame = _read(
        store,
        "SELECT event_id, kind, wall_time, monotonic_time, participant_id, session_id, payload FROM events "
        "ORDER BY event_id",
    )
    return frame.astype({"session_id": "Int64"})


_AUDIT_COLUMNS = {
    "oracle_action": "a.oracle_action",
    "agent_right": "CASE WHEN a.oracle_action IS NULL THEN NULL ELSE s.policy_action = a.oracle_action END",
    "label_right": "a.label_right",
    "in_region": "a.in_region",
}
"""A step's audit (``data.schema.STEP_AUDITS``) as export columns; agent_right: the policy's action is the oracle's."""


def _steps(store: StudyStore) -> pd.DataFrame:
    audited = store.has_step_audits_table()  # a store made before audits, read-only: the columns stay empty
    expressions = _AUDIT_COLUMNS if audited else dict.fromkeys(_AUDIT_COLUMNS, "NULL")
    audits = ", ".join(f"{sql} AS {name}" for name, sql in expressions.items())
    joined = "LEFT JOIN step_audits a USING (session_id, step_index)" if audited else ""
    frame = _read(
        store,
        f"SELECT {', '.join(f's.{c}' for c in _STEP_COLUMNS)}, s.observation IS NOT NULL AS has_observation, "
        f"{audits} FROM steps s {joined} ORDER BY s.session_id, s.step_index",
    )
    for column in ("passive", "query", "updated", "has_observation"):
        frame[column] = frame[column].astype(bool)
    flags = dict.fromkeys(("agent_right", "label_right", "in_region"), "boolean")
    return frame.astype({"feedback_label": "Int64", "oracle_action": "Int64", **flags})


_READERS: dict[str, Callable[[StudyStore], pd.DataFrame]] = {
    "participants": _participants,
    "answers": _answers,
    "text_answers": text_answers_table,
    "rankings": ranking_table,
    "forms": _forms,
    "sessions": _sessions,
    "episodes": _episodes,
    "events": _events,
    "steps": _steps,
}


def record_tables(store: StudyStore) -> dict[str, pd.DataFrame]:
    """Every record of ``store`` as one frame per table (``TABLE_NAMES``; see the module docstring)."""
    return {name: _READERS[name](store) for name in TABLE_NAMES}


def export_paths(directory: Path) -> dict[str, Path]:
    """The files ``write_record_tables`` writes into ``directory``: '<table>_csv', '<table>_parquet', 'manifest'."""
    paths = {}
    for name in TABLE_NAMES:
        paths[f"{name}_csv"] = directory / f"{name}.csv"
        paths[f"{name}_parquet"] = directory / f"{name}.parquet"
    paths["manifest"] = directory / "manifest.json"
    return paths


def write_record_tables(
    store: StudyStore, directory: str | Path, *, wall_time: Callable[[], float] = time.time
) -> dict[str, Path]:
    """Write every table as CSV and Parquet into ``directory`` (created if missing), with ``manifest.json``.

    Refuses (``DataError``, nothing written) when any of the files exists already.
    """
    directory = Path(directory)
    paths = export_paths(directory)
    present = [path.name for path in paths.values() if path.exists()]
    if present:
        raise DataError(
            f"{directory} holds an export already ({', '.join(present[:3])}{', ...' if len(present) > 3 else ''}); "
            "an export never overwrites files: give a new --out folder"
        )
    tables = record_tables(store)
    directory.mkdir(parents=True, exist_ok=True)
    for name, table in tables.items():
        table.to_csv(paths[f"{name}_csv"], index=False)
        table.to_parquet(paths[f"{name}_parquet"], index=False)
    metadata = store.metadata()
    manifest = {
        "store": str(store.path),
        "schema_version": metadata.get("schema_version"),
        "config_hash": metadata.get("config_hash"),
        "exported_wall": wall_time(),
        "rows": {name: len(table) for name, table in tables.items()},
        "note": "steps leave the observations out (has_observation says which had one); "
        "sessions.settings and events.payload are JSON text",
    }
    paths["manifest"].write_text(json.dumps(manifest, indent=1) + "\n", encoding="utf-8")
    return paths
