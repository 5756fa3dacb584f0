"""Reading a study store once, read-only, into the frames the analysis works on (``StudyData``).

This is the only module of ``data.analysis`` that touches the store; everything
after it is pure. Scores, feedback counts and performance come from
``data.exports.scores_table`` (one row per participant x condition, the latest
completed teaching session, evaluation episodes else the last ones), so the
analysis and the exports never disagree. Steps (without observations) and episodes
are read for the completed teaching sessions that are analysed.
"""

from __future__ import annotations

import json
import math
import tomllib
from collections.abc import Collection, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import pandas as pd

from data.analysis.completeness import analysed, analysed_sessions, apply_exclusions, exclusions
from data.analysis.demographics import DEMOGRAPHICS_INSTRUMENT
from data.analysis.rankings import RANKING_INSTRUMENT
from data.exports import ANALYSED_KINDS, DEFAULT_LAST_EPISODES, answers_table, scores_table
from data.ledger import StudyLedger
from data.store import StudyStore
from data.timing import SessionTiming, flagged_sessions

STEP_COLUMNS = (
    "session_id",
    "step_index",
    "episode_index",
    "monotonic_time",
    "feedback_kind",
    "passive",
    "query",
    "query_cause",
)
EPISODE_COLUMNS = (
    "session_id",
    "episode_index",
    "episode_return",
    "length",
    "uncertain_ratio_epistemic",
    "uncertain_ratio_aleatoric",
    "uncertain_ratio_any",
    "evaluation",
)
FORM_COLUMNS = ("participant_id", "condition", "instrument", "form_id", "attempt", "used_in_scores")


@dataclass(frozen=True)
class StudyData:
    """What the analysis needs of one store; frames are copies, the store is closed afterwards."""

    store_path: str
    study_name: str | None
    conditions: tuple[str, ...]
    """The study's conditions in the configuration's order (empty without a study configuration)."""
    questionnaires: tuple[str, ...]
    session_minutes: float | None
    participants: pd.DataFrame
    """Every participant: participant_id, kind, participant_index, order_id, status, withdraw_reason,
    exclusion_reason (the experimenter's, "" if none) and analysed (of a kind analysed and not excluded)."""
    sessions: pd.DataFrame
    """Every session: session_id, participant_id, kind, condition, position, attempt, status."""
    phases: pd.DataFrame
    """Every phase of every human participant's plan: participant_id, phase_id, kind, condition, position,
    attempts (times begun), completed."""
    forms: pd.DataFrame
    """Every questionnaire form: ``FORM_COLUMNS``."""
    scores: pd.DataFrame
    """``data.exports.scores_table`` as it came."""
    measures: pd.DataFrame
    """The scores table after ``completeness.apply_exclusions``: what every statistic uses."""
    exclusions: pd.DataFrame
    steps: pd.DataFrame
    """Steps of the analysed sessions: ``STEP_COLUMNS``."""
    episodes: pd.DataFrame
    """Episodes of the analysed sessions: ``EPISODE_COLUMNS``."""
    analysed_sessions: pd.DataFrame
    """session_id, participant_id, condition, position of the completed teaching sessions analysed."""
    last_episodes: int = DEFAULT_LAST_EPISODES
    """Episodes averaged for the performance of a session without evaluation episodes."""
    metadata: Mapping[str, str] = field(default_factory=dict)
    demographics: pd.DataFrame = field(default_factory=lambda: pd.DataFrame(columns=["participant_id", "item", "answer"]))
    """Answers of the human participants' demographics forms: participant_id, item, answer (empty without any)."""
    rankings: pd.DataFrame = field(default_factory=lambda: pd.DataFrame(columns=["participant_id", "condition", "rank"]))
    """The human participants' final rankings: participant_id, condition, rank (1 = best; empty without any)."""
    abandoned_evaluations: tuple[int, ...] = ()
    """Analysed sessions whose final evaluation was abandoned (the app ended first; ``evaluation_abandoned``)."""
    problems: tuple[str, ...] = ()
    """Why parts of the analysis cannot be made (no configuration, no participants...)."""
    flagged_timing: tuple[SessionTiming, ...] = ()
    """Sessions of the analysed participants outside the frame budget or with trainer faults (``data.timing``)."""


def _participants(store: StudyStore, kinds: Collection[str] = ANALYSED_KINDS) -> pd.DataFrame:
    reasons = {e.participant_id: str(e.payload.get("reason", "")) for e in store.events(kind="withdrawn")}
    excluded = StudyLedger(store).exclusions()
    rows = [
        {
            "participant_id": p.participant_id,
            "kind": p.kind,
            "participant_index": p.participant_index,
            "order_id": p.order_id,
            "status": p.status,
            "withdraw_reason": reasons.get(p.participant_id, "") if p.status == "withdrawn" else "",
            "exclusion_reason": excluded.get(p.participant_id, ""),
            "analysed": p.kind in kinds and p.participant_id not in excluded,
        }
        for p in store.participants()
    ]
    columns = [
        "participant_id",
        "kind",
        "participant_index",
        "order_id",
        "status",
        "withdraw_reason",
        "exclusion_reason",
        "analysed",
    ]
    frame = pd.DataFrame(rows, columns=columns)
    return frame.astype({"participant_index": "Int64", "order_id": "Int64"})


def _sessions(store: StudyStore) -> pd.DataFrame:
    columns = ["session_id", "participant_id", "kind", "condition", "position", "attempt", "status"]
    rows = [{c: getattr(s, c) for c in columns} for s in store.sessions()]
    return pd.DataFrame(rows, columns=columns)


def _phases(store: StudyStore, participants: pd.DataFrame) -> pd.DataFrame:
    ledger = StudyLedger(store)
    rows = []
    for pid in participants.loc[analysed(participants), "participant_id"]:
        history = store.phase_history(pid)
        for phase in ledger.plan(pid):
            attempts = [a for a in history if a.phase_id == phase.id]
            rows.append(
                {
                    "participant_id": pid,
                    "phase_id": phase.id,
                    "kind": str(phase.kind),
                    "condition": phase.condition,
                    "position": phase.position,
                    "attempts": len(attempts),
                    "completed": any(a.status == "completed" for a in attempts),
                }
            )
    columns = ["participant_id", "phase_id", "kind", "condition", "position", "attempts", "completed"]
    return pd.DataFrame(rows, columns=columns)


def _forms(answers: pd.DataFrame) -> pd.DataFrame:
    return answers[list(FORM_COLUMNS)].drop_duplicates("form_id").reset_index(drop=True)


TEXT_COLUMNS = ("form_id", "participant_id", "instrument", "version", "item", "kind", "text")
DECLINED = "prefer not to say"
"""A free-text answer stored as NULL: the participant chose "Prefer not to say"."""


def _text_answers(store: StudyStore) -> pd.DataFrame:
    """The stored free-text and ranking answers (``StudyStore.text_answers``; none in a store made before them)."""
    rows = [
        (t.form_id, t.participant_id, t.instrument, t.version, t.item, t.kind, t.text) for t in store.text_answers()
    ]
    return pd.DataFrame(rows, columns=list(TEXT_COLUMNS))


def _instrument_items(store: StudyStore, instrument: str) -> dict[str, dict[str, tuple[str, ...]]]:
    """version -> item id -> its options (empty for items without), in the item order of each stored version."""
    rows = store.connection.execute(
        "SELECT version, source_format, source_text FROM instruments WHERE instrument = ?", (instrument,)
    ).fetchall()
    found: dict[str, dict[str, tuple[str, ...]]] = {}
    for version, source_format, source_text in rows:
        document = tomllib.loads(source_text) if source_format == "toml" else json.loads(source_text)
        found[version] = {
            str(item["id"]): tuple(str(o) for o in dict(item.get("response", {})).get("options", ()))
            for item in document.get("items", ())
        }
    return found


def _analysed_ids(participants: pd.DataFrame) -> set[str]:
    """The participants analysed (``analysed``: people, and pilots / scripted when included, not the excluded);
    the people where the frame has no such column."""
    chosen = participants["analysed"].astype(bool) if "analysed" in participants else participants["kind"] == "human"
    return set(participants.loc[chosen, "participant_id"])


def form_answers(
    answers: pd.DataFrame,
    texts: pd.DataFrame,
    participants: pd.DataFrame,
    instrument: str,
    items: dict[str, dict[str, tuple[str, ...]]] | None = None,
) -> pd.DataFrame:
    """participant_id, item, answer of the analysed participants' forms of ``instrument``, by form and item order.

    ``answers`` holds the int answers (``data.exports.answers_table``: a choice is its option's 1-based
    position, shown as the option's label where ``items`` names the options), ``texts`` the free-text
    answers (``text`` NULL: "prefer not to say"). ``items`` (version -> item -> options, as stored) gives
    the item order; without it the order stored.
    """
    items = items or {}
    humans = _analysed_ids(participants)
    records = []
    ints = answers[(answers["instrument"] == instrument) & answers["participant_id"].isin(humans)]
    for row in ints.itertuples(index=False):
        options = items.get(str(row.version), {}).get(row.item, ())
        value = int(row.value)
        answer = options[value - 1] if 1 <= value <= len(options) else value
        records.append((row.form_id, str(row.version), row.participant_id, row.item, answer))
    free = texts[
        (texts["instrument"] == instrument) & (texts["kind"] == "free_text") & texts["participant_id"].isin(humans)
    ]
    for row in free.itertuples(index=False):
        answer = DECLINED if row.text is None or (isinstance(row.text, float) and math.isnan(row.text)) else row.text
        records.append((row.form_id, str(row.version), row.participant_id, row.item, answer))
    order = {(v, item): n for v, version_items in items.items() for n, item in enumerate(version_items)}
    records.sort(key=lambda r: (r[0], order.get((r[1], r[3]), len(order))))
    return pd.DataFrame([r[2:] for r in records], columns=["participant_id", "item", "answer"])


def rankings_from_orders(texts: pd.DataFrame, participants: pd.DataFrame, instrument: str) -> pd.DataFrame:
    """participant_id, condition, rank from the stored rankings of ``instrument`` (the last form of each person).

    A ranking is stored as a JSON array in rank order (rank 1 first) of ``{"option": <condition>, "label":
    <what was shown>}`` (``data.schema.TEXT_ANSWERS``).
    """
    humans = _analysed_ids(participants)
    mine = texts[(texts["instrument"] == instrument) & (texts["kind"] == "ranking")]
    mine = mine[mine["participant_id"].isin(humans)].sort_values("form_id", kind="stable")
    mine = mine.drop_duplicates("participant_id", keep="last")
    records = []
    for row in mine.itertuples(index=False):
        for rank, entry in enumerate(json.loads(row.text), start=1):
            records.append((row.participant_id, str(entry["option"]), rank))
    return pd.DataFrame(records, columns=["participant_id", "condition", "rank"])


def _session_rows(store: StudyStore, table: str, columns: tuple[str, ...], session_ids: list[int]) -> pd.DataFrame:
    if not session_ids:
        return pd.DataFrame(columns=list(columns))
    marks = ", ".join("?" * len(session_ids))
    order = "session_id, step_index" if table == "steps" else "session_id, episode_index"
    sql = f"SELECT {', '.join(columns)} FROM {table} WHERE session_id IN ({marks}) ORDER BY {order}"
    return pd.read_sql_query(sql, store.connection, params=tuple(session_ids))


def _problems(store: StudyStore, participants: pd.DataFrame) -> tuple[str, ...]:
    if store.config is None:
        return (
            f"{store.path} holds no study configuration (a store of simulated-teacher runs): "
            "the analysis needs a user-study store created with a StudyConfig",
        )
    if not analysed(participants).any():
        left_out = participants[~analysed(participants) & (participants["kind"] != "simulated")]
        if not left_out.empty:
            return (f"the study has no participants to analyse ({len(left_out)} left out: see the exclusions)",)
        return ("the study has no participants yet",)
    return ()


def load_study(
    store: StudyStore, *, last_episodes: int = DEFAULT_LAST_EPISODES, include: Collection[str] = ()
) -> StudyData:
    """Everything the analysis needs of ``store`` (open it with ``StudyStore.open(path, read_only=True)``).

    People are analysed; ``include`` adds pilots and / or scripted participants
    ('pilot', 'scripted'). Participants the experimenter excluded are never
    analysed; everyone left out is listed in ``exclusions`` with the reason.
    """
    unknown = sorted(set(include) - {"pilot", "scripted"})
    if unknown:
        raise ValueError(f"--include: expected pilot and / or scripted, got {', '.join(unknown)}")
    kinds = (*ANALYSED_KINDS, *include)
    participants = _participants(store, kinds)
    sessions = _sessions(store)
    config = store.config
    phases = _phases(store, participants)  # human participants exist only in a store with a configuration
    answers = answers_table(store, kinds=kinds)
    texts = _text_answers(store)
    forms = _forms(answers)
    demographic_items = _instrument_items(store, DEMOGRAPHICS_INSTRUMENT)
    scores = scores_table(store, last_episodes=last_episodes, kinds=kinds)
    scores = scores[scores["participant_id"].isin(participants.loc[participants["analysed"], "participant_id"])]
    scores = scores.reset_index(drop=True)
    measures = apply_exclusions(scores)
    used = analysed_sessions(measures)
    ids = [int(s) for s in used["session_id"]]
    analysed_ids = set(participants.loc[participants["analysed"], "participant_id"])
    return StudyData(
        store_path=str(store.path),
        study_name=config.name if config else None,
        conditions=tuple(config.conditions) if config else (),
        questionnaires=tuple(config.questionnaires) if config else (),
        session_minutes=config.session_minutes if config else None,
        participants=participants,
        sessions=sessions,
        phases=phases,
        forms=forms,
        scores=scores,
        measures=measures,
        exclusions=exclusions(participants, sessions, scores, forms),
        steps=_session_rows(store, "steps", STEP_COLUMNS, ids),
        episodes=_session_rows(store, "episodes", EPISODE_COLUMNS, ids),
        analysed_sessions=used,
        last_episodes=last_episodes,
        metadata=MappingProxyType(store.metadata()),
        demographics=form_answers(answers, texts, participants, DEMOGRAPHICS_INSTRUMENT, demographic_items),
        rankings=rankings_from_orders(texts, participants, RANKING_INSTRUMENT),
        flagged_timing=tuple(t for t in flagged_sessions(store) if t.participant_id in analysed_ids),
        abandoned_evaluations=tuple(
            sorted({int(e.session_id) for e in store.events(kind="evaluation_abandoned") if e.session_id in ids})
        ),
        problems=_problems(store, participants),
    )
