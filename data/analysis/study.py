"""Reading a study store once, read-only, into the frames the analysis works on (``StudyData``).

This is the only module of ``data.analysis`` that touches the store; everything
after it is pure. Scores, feedback counts and performance come from
``data.exports.scores_table`` (one row per participant x condition, the latest
completed teaching session, evaluation episodes else the last ones), so the
analysis and the exports never disagree. Steps (without observations) and episodes
are read for the completed teaching sessions that are analysed.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import pandas as pd

from data.analysis.completeness import analysed_sessions, apply_exclusions, exclusions
from data.analysis.demographics import DEMOGRAPHICS_INSTRUMENT
from data.analysis.rankings import RANKING_INSTRUMENT
from data.exports import DEFAULT_LAST_EPISODES, answers_table, scores_table
from data.ledger import StudyLedger
from data.store import StudyStore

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
    """Every participant: participant_id, kind, participant_index, order_id, status, withdraw_reason."""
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
    """The human participants' final rankings: participant_id, condition (the item), rank (empty without any)."""
    problems: tuple[str, ...] = ()
    """Why parts of the analysis cannot be made (no configuration, no participants...)."""


def _participants(store: StudyStore) -> pd.DataFrame:
    reasons = {e.participant_id: str(e.payload.get("reason", "")) for e in store.events(kind="withdrawn")}
    rows = [
        {
            "participant_id": p.participant_id,
            "kind": p.kind,
            "participant_index": p.participant_index,
            "order_id": p.order_id,
            "status": p.status,
            "withdraw_reason": reasons.get(p.participant_id, "") if p.status == "withdrawn" else "",
        }
        for p in store.participants()
    ]
    columns = ["participant_id", "kind", "participant_index", "order_id", "status", "withdraw_reason"]
    frame = pd.DataFrame(rows, columns=columns)
    return frame.astype({"participant_index": "Int64", "order_id": "Int64"})


def _sessions(store: StudyStore) -> pd.DataFrame:
    columns = ["session_id", "participant_id", "kind", "condition", "position", "attempt", "status"]
    rows = [{c: getattr(s, c) for c in columns} for s in store.sessions()]
    return pd.DataFrame(rows, columns=columns)


def _phases(store: StudyStore, participants: pd.DataFrame) -> pd.DataFrame:
    ledger = StudyLedger(store)
    rows = []
    for pid in participants.loc[participants["kind"] == "human", "participant_id"]:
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


def form_answers(answers: pd.DataFrame, participants: pd.DataFrame, instrument: str) -> pd.DataFrame:
    """participant_id, item, answer of the human participants' forms of ``instrument``, in the order stored.

    The answer is the stored text where the answers table has one (free text, a choice's label), else the value.
    """
    humans = set(participants.loc[participants["kind"] == "human", "participant_id"])
    mine = answers[(answers["instrument"] == instrument) & answers["participant_id"].isin(humans)]
    mine = mine.sort_values(["form_id", "item_number"], kind="stable")
    answer = mine["value"].astype(object)
    if "text" in mine.columns:
        answer = mine["text"].where(mine["text"].notna(), answer)
    return pd.DataFrame(
        {"participant_id": mine["participant_id"], "item": mine["item"], "answer": answer}
    ).reset_index(drop=True)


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
    if not (participants["kind"] == "human").any():
        return ("the study has no participants yet",)
    return ()


def load_study(store: StudyStore, *, last_episodes: int = DEFAULT_LAST_EPISODES) -> StudyData:
    """Everything the analysis needs of ``store`` (open it with ``StudyStore.open(path, read_only=True)``)."""
    participants = _participants(store)
    sessions = _sessions(store)
    config = store.config
    phases = _phases(store, participants)  # human participants exist only in a store with a configuration
    answers = answers_table(store)
    forms = _forms(answers)
    ranking = form_answers(answers, participants, RANKING_INSTRUMENT).rename(
        columns={"item": "condition", "answer": "rank"}
    )
    scores = scores_table(store, last_episodes=last_episodes)
    measures = apply_exclusions(scores)
    used = analysed_sessions(measures)
    ids = [int(s) for s in used["session_id"]]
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
        demographics=form_answers(answers, participants, DEMOGRAPHICS_INSTRUMENT),
        rankings=ranking,
        problems=_problems(store, participants),
    )
