"""How the records become rows of the store's tables and come back: columns, statements and conversions.

A record's fields are bound as SQLite stores them (numpy numbers as Python ones,
flags as 0 / 1, settings and payloads as canonical JSON text); read back, the
rows become the same records again (flags as bools, observations as
``ObservationBlob``, settings as read-only JSON). The study's configuration and
condition orders are read back from the rows written at creation.
"""

from __future__ import annotations

import dataclasses
import json
import sqlite3
import tomllib
from numbers import Integral, Real
from typing import Any

import numpy as np

import data.errors as errors
from data.observations import ObservationBlob
from data.records import EPISODE_COLUMNS, EpisodeRecord, ParticipantRecord, SessionRecord, StepAuditRecord, StepRecord
from questionnaires import Instrument, RankingResponse
from study_protocol import AllocationTable, StudyConfig, config_from_mapping


def insert_sql(table: str, columns: tuple[str, ...]) -> str:
    """The statement that inserts one row of ``columns`` into ``table``."""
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
INSERT_STEP = insert_sql("steps", STEP_COLUMNS)
STEP_AUDIT_COLUMNS = tuple(f.name for f in dataclasses.fields(StepAuditRecord))
"""The columns of a stored step audit (``data.schema.STEP_AUDITS``)."""
INSERT_STEP_AUDIT = insert_sql("step_audits", STEP_AUDIT_COLUMNS)
PARTICIPANT_COLUMNS = tuple(f.name for f in dataclasses.fields(ParticipantRecord))
INSERT_PARTICIPANT = insert_sql("participants", PARTICIPANT_COLUMNS)
SELECT_PARTICIPANTS = f"SELECT {', '.join(PARTICIPANT_COLUMNS)} FROM participants"
SESSION_COLUMNS = tuple(f.name for f in dataclasses.fields(SessionRecord))
SELECT_SESSIONS = f"SELECT {', '.join(SESSION_COLUMNS)} FROM sessions"
INSERT_EPISODE = insert_sql("episodes", EPISODE_COLUMNS)


def stored_config(text: str) -> StudyConfig:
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


def stored_allocation(connection: sqlite3.Connection) -> AllocationTable:
    rows = connection.execute("SELECT order_id, condition FROM condition_orders ORDER BY order_id, position")
    orders: dict[int, list[str]] = {}
    for order_id, condition in rows:
        orders.setdefault(order_id, []).append(condition)
    return AllocationTable(tuple(tuple(orders[k]) for k in sorted(orders)))


def session_from_row(row: tuple[Any, ...]) -> SessionRecord:
    values = dict(zip(SESSION_COLUMNS, row, strict=True))
    return SessionRecord(**{**values, "settings": json.loads(values["settings"])})


def optional_int(value: Any) -> int | None:
    return None if value is None else int(value)


def optional_float(value: Any) -> float | None:
    return None if value is None else float(value)


def sql_value(value: Any) -> Any:
    """A checked record's field as SQLite binds it (numpy numbers as Python ones, flags as 0 / 1)."""
    if value is None or isinstance(value, str):
        return value
    if isinstance(value, Integral | np.bool_):
        return int(value)  # bool included
    if isinstance(value, Real):
        return float(value)
    raise errors.RecordError(f"expected a number, a string or None for a column, got {value!r}")


def record_row(record: Any, columns: tuple[str, ...]) -> tuple[Any, ...]:
    return tuple(sql_value(getattr(record, column)) for column in columns)


def text_answer(instrument: Instrument, item_id: str, value: Any) -> tuple[str, str | None]:
    """(kind, text) of a checked free-text or ranking answer as ``text_answers`` stores it (``data.schema``)."""
    response = instrument.item(item_id).response
    if isinstance(response, RankingResponse):
        entries = [{"option": option, "label": response.label(option)} for option in value]
        return "ranking", json.dumps(entries, ensure_ascii=False)
    return "free_text", value


def step_row(step: StepRecord) -> tuple[Any, ...]:
    """A step as the row of ``STEP_COLUMNS`` (the observation as its bytes, dtype, shape text and codec)."""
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
        optional_int(step.feedback_label),
        int(bool(step.passive)),
        optional_float(step.epistemic_uncertainty),
        optional_float(step.aleatoric_uncertainty),
        int(bool(step.query)),
        step.query_cause,
        int(bool(step.updated)),
    )


def step_from_row(row: tuple[Any, ...]) -> StepRecord:
    """The step a row of ``STEP_COLUMNS`` holds."""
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
    return StepRecord(observation=blob, **values)


def _optional_flag(value: Any) -> int | None:
    return None if value is None else int(bool(value))


def audit_row(audit: StepAuditRecord) -> tuple[Any, ...]:
    """A step audit as the row of ``STEP_AUDIT_COLUMNS``."""
    return (
        int(audit.session_id),
        int(audit.step_index),
        optional_int(audit.oracle_action),
        _optional_flag(audit.label_right),
        _optional_flag(audit.in_region),
    )


def audit_from_row(row: tuple[Any, ...]) -> StepAuditRecord:
    """The step audit a row of ``STEP_AUDIT_COLUMNS`` holds."""
    session, step, oracle, right, region = row
    return StepAuditRecord(
        session, step, oracle, None if right is None else bool(right), None if region is None else bool(region)
    )


def episode_from_row(row: tuple[Any, ...]) -> EpisodeRecord:
    """The episode a row of ``EPISODE_COLUMNS`` holds."""
    values = dict(zip(EPISODE_COLUMNS, row, strict=True))
    values["evaluation"] = bool(values["evaluation"])
    return EpisodeRecord(**values)
