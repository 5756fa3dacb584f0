"""Reading a study store once, read-only, into the frames the analysis works on (``StudyData``).

This is the only module of ``data.analysis`` that touches the store; everything
after it is pure. Scores, feedback counts and performance come from
``data.exports.scores_table`` (one row per participant x condition, the latest
completed teaching session, evaluation episodes else the last ones), so the
analysis and the exports never disagree. Steps (without observations) and episodes
are read for the completed teaching sessions that are analysed.
"""

from __future__ import annotations

from collections.abc import Collection, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import pandas as pd

from data.analysis.completeness import analysed, analysed_sessions, apply_exclusions, exclusions
from data.exports import ANALYSED_KINDS, DEFAULT_LAST_EPISODES, answers_table, scores_table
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
    problems: tuple[str, ...] = ()
    """Why parts of the analysis cannot be made (no configuration, no participants...)."""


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


def _forms(store: StudyStore) -> pd.DataFrame:
    answers = answers_table(store)
    return answers[list(FORM_COLUMNS)].drop_duplicates("form_id").reset_index(drop=True)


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
    forms = _forms(store)
    scores = scores_table(store, last_episodes=last_episodes, kinds=kinds)
    scores = scores[scores["participant_id"].isin(participants.loc[participants["analysed"], "participant_id"])]
    scores = scores.reset_index(drop=True)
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
        problems=_problems(store, participants),
    )
