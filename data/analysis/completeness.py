"""Who did what: the completeness report that opens the analysis, and the data left out of it.

Pure functions over the frames ``data.analysis.study.load_study`` reads:

- ``condition_status``: per participant x condition, the session analysed, the
  questionnaires answered and whether every phase of that condition was completed;
- ``participant_summary``: per participant, the conditions finished and not;
- ``redone_phases``: phases begun more than once (an interruption, Sect. "Protocol" of ``data.ledger``);
- ``exclusions`` and ``apply_exclusions``: what is not analysed and why (simulated
  runs, practice, superseded sessions and forms, the counts of sessions that were
  not completed), and the measures table with those values removed.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd

from common.vocabulary import ParticipantKind, SessionKind, SessionStatus
from data.analysis.measures import OBJECTIVE_COLUMNS

NOT_STARTED = "not started"
EXCLUSION_COLUMNS = ("participant_id", "condition", "item", "reason")
INCOMPLETE_REASONS = {
    "interrupted": "the session was interrupted and not redone: the counts of a shortened session are not comparable",
    "running": "the session is still running (or its program never closed it): its counts are not final",
}
LEFT_OUT_KINDS = {
    ParticipantKind.SIMULATED: "simulated-teacher runs are not part of the user study",
    ParticipantKind.PILOT: "a pilot: not analysed unless asked for (icreate analyze --include pilot)",
    ParticipantKind.SCRIPTED: "a scripted participant (a dry run): not analysed unless asked for "
    "(icreate analyze --include scripted)",
}
"""Why participants of a kind that was not analysed are left out."""
SESSION_COUNT_COLUMNS = (*OBJECTIVE_COLUMNS, "holds", "unsure", "queries_epistemic", "queries_aleatoric", "steps")


def _instruments_answered(forms: pd.DataFrame) -> pd.Series:
    used = forms[forms["used_in_scores"].astype(bool)]
    if used.empty:
        return pd.Series(dtype=object)
    return used.groupby(["participant_id", "condition"])["instrument"].agg(lambda s: tuple(sorted(set(s))))


def _finished(phases: pd.DataFrame) -> pd.Series:
    of_conditions = phases[phases["condition"].notna()]
    if of_conditions.empty:
        return pd.Series(dtype=bool)
    return of_conditions.groupby(["participant_id", "condition"])["completed"].all()


def condition_status(
    scores: pd.DataFrame, phases: pd.DataFrame, forms: pd.DataFrame, questionnaires: Sequence[str]
) -> pd.DataFrame:
    """One row per participant x condition of their order.

    Columns: participant_id, condition, position, session_id, session_status
    ('completed', 'interrupted', 'running' or 'not started'), session_attempts,
    questionnaires (the instruments answered, ", "-joined), questionnaires_missing,
    finished (the session phase and every questionnaire phase of the condition completed).
    """
    columns = [
        "participant_id",
        "condition",
        "position",
        "session_id",
        "session_status",
        "session_attempts",
        "questionnaires",
        "questionnaires_missing",
        "finished",
    ]
    if scores.empty:
        return pd.DataFrame(columns=columns)
    table = scores[["participant_id", "condition", "position", "session_id", "session_status", "session_attempts"]]
    table = table.copy()
    table["session_status"] = table["session_status"].fillna(NOT_STARTED)
    table["session_attempts"] = table["session_attempts"].fillna(0).astype(int)
    answered = _instruments_answered(forms)
    finished = _finished(phases)
    keys = list(zip(table["participant_id"], table["condition"], strict=True))
    got = [answered.get(key, ()) for key in keys]
    table["questionnaires"] = [", ".join(g) for g in got]
    table["questionnaires_missing"] = [", ".join(q for q in questionnaires if q not in g) for g in got]
    table["finished"] = [bool(finished.get(key, False)) for key in keys]
    return table[columns].reset_index(drop=True)


def analysed(participants: pd.DataFrame) -> pd.Series:
    """Which participants the analysis takes: the ``analysed`` column of ``load_study`` (people unless pilots or
    scripted runs were included, none excluded by the experimenter), else the people."""
    if "analysed" in participants:
        return participants["analysed"].astype(bool)
    return participants["kind"] == ParticipantKind.HUMAN


def participant_summary(participants: pd.DataFrame, status: pd.DataFrame, conditions: Sequence[str]) -> pd.DataFrame:
    """One row per human participant: index, order, status, conditions finished and the others' state.

    Conditions are listed in the participant's order (position 1 first).
    ``not_finished`` reads e.g. "AQ (session interrupted), EAQ (session not started)".
    """
    columns = [
        "participant_id",
        "participant_index",
        "order_id",
        "status",
        "withdraw_reason",
        "finished_conditions",
        "n_finished",
        "not_finished",
        "complete",
    ]
    humans = participants[analysed(participants)]
    rows = []
    for person in humans.itertuples(index=False):
        mine = status[status["participant_id"] == person.participant_id].sort_values("position")
        mine = mine.set_index("condition")
        in_order = [*mine.index, *(c for c in conditions if c not in mine.index)]
        done = [c for c in in_order if c in mine.index and bool(mine.loc[c, "finished"])]
        others = []
        for condition in in_order:
            if condition in done:
                continue
            if condition not in mine.index:
                others.append(f"{condition} (not assigned)")
                continue
            row = mine.loc[condition]
            if row["session_status"] != SessionStatus.COMPLETED:
                others.append(f"{condition} (session {row['session_status']})")
            elif row["questionnaires_missing"]:
                others.append(f"{condition} (questionnaires missing: {row['questionnaires_missing']})")
            else:
                others.append(f"{condition} (phases not completed)")
        rows.append(
            {
                "participant_id": person.participant_id,
                "participant_index": person.participant_index,
                "order_id": person.order_id,
                "status": person.status,
                "withdraw_reason": person.withdraw_reason,
                "finished_conditions": ", ".join(done),
                "n_finished": len(done),
                "not_finished": ", ".join(others),
                "complete": len(done) == len(conditions),
            }
        )
    return pd.DataFrame(rows, columns=columns)


def redone_phases(phases: pd.DataFrame) -> pd.DataFrame:
    """Phases begun more than once: participant_id, phase_id, condition, attempts, completed (by any attempt)."""
    columns = ["participant_id", "phase_id", "condition", "attempts", "completed"]
    redone = phases[phases["attempts"] > 1]
    return redone[columns].reset_index(drop=True)


def exclusions(
    participants: pd.DataFrame, sessions: pd.DataFrame, scores: pd.DataFrame, forms: pd.DataFrame
) -> pd.DataFrame:
    """Everything stored that the analysis does not use, with the reason (columns ``EXCLUSION_COLUMNS``)."""
    rows: list[dict[str, object]] = []
    kinds = dict(zip(participants["participant_id"], participants["kind"], strict=True))
    taken = dict(zip(participants["participant_id"], analysed(participants), strict=True))
    excluded_because = (
        dict(zip(participants["participant_id"], participants["exclusion_reason"], strict=True))
        if "exclusion_reason" in participants
        else {}
    )
    for pid, kind in kinds.items():
        if taken[pid]:
            continue
        n = int((sessions["participant_id"] == pid).sum())
        if excluded_because.get(pid):
            reason = f"excluded by the experimenter: {excluded_because[pid]}"
        else:
            reason = LEFT_OUT_KINDS.get(kind, f"a participant of kind {kind!r}: not analysed")
        rows.append(
            {"participant_id": pid, "condition": "", "item": f"participant and its {n} session(s)", "reason": reason}
        )
    human_sessions = sessions[sessions["participant_id"].map(taken).fillna(False).astype(bool)]
    practice = human_sessions[human_sessions["kind"] == "practice"]
    if not practice.empty:
        rows.append(
            {
                "participant_id": "(all)",
                "condition": "",
                "item": f"{len(practice)} practice session(s)",
                "reason": "free play before the first condition (Sect. 4.1.2); not a condition",
            }
        )
    chosen = scores.dropna(subset=["session_id"]).set_index(["participant_id", "condition"])
    chosen_ids = set(int(s) for s in chosen["session_id"])
    for session in human_sessions[human_sessions["kind"] == SessionKind.TEACHING].itertuples(index=False):
        if int(session.session_id) in chosen_ids:
            continue
        key = (session.participant_id, session.condition)
        used = int(chosen.loc[key, "session_id"]) if key in chosen.index else None
        rows.append(
            {
                "participant_id": session.participant_id,
                "condition": session.condition,
                "item": f"session {session.session_id} (attempt {session.attempt}, {session.status})",
                "reason": f"superseded: session {used} of this condition is analysed"
                if used is not None
                else "the condition is not part of the participant's order",
            }
        )
    for row in chosen.reset_index().itertuples(index=False):
        if row.session_status != SessionStatus.COMPLETED:
            rows.append(
                {
                    "participant_id": row.participant_id,
                    "condition": row.condition,
                    "item": f"session {int(row.session_id)}: performance and feedback counts",
                    "reason": INCOMPLETE_REASONS.get(row.session_status, f"the session is {row.session_status}"),
                }
            )
        elif pd.isna(row.episodes) or int(row.episodes) == 0:
            rows.append(
                {
                    "participant_id": row.participant_id,
                    "condition": row.condition,
                    "item": f"session {int(row.session_id)}: performance",
                    "reason": "no episodes were recorded in the session",
                }
            )
    if not forms.empty:
        stale = forms[~forms["used_in_scores"].astype(bool)]
        for form in stale.itertuples(index=False):
            rows.append(
                {
                    "participant_id": form.participant_id,
                    "condition": form.condition,
                    "item": f"{form.instrument} form {form.form_id} (attempt {form.attempt})",
                    "reason": "superseded: the questionnaire was answered again and the latest form is scored",
                }
            )
    return pd.DataFrame(rows, columns=list(EXCLUSION_COLUMNS))


def apply_exclusions(scores: pd.DataFrame) -> pd.DataFrame:
    """The measures table: the scores table with the counts and performance of sessions not completed removed.

    Count columns become floats (NaN marks a missing value).
    """
    table = scores.copy()
    incomplete = table["session_status"].notna() & (table["session_status"] != SessionStatus.COMPLETED)
    for column in SESSION_COUNT_COLUMNS:
        if column in table.columns:
            values = pd.to_numeric(table[column], errors="coerce").astype(float)
            table[column] = np.where(incomplete, np.nan, values)
    if "performance_source" in table.columns:
        table.loc[incomplete, "performance_source"] = None
    return table


def analysed_sessions(measures: pd.DataFrame) -> pd.DataFrame:
    """The completed teaching sessions behind the measures: session_id, participant_id, condition, position."""
    used = measures[measures["session_status"] == SessionStatus.COMPLETED].dropna(subset=["session_id"])
    frame = used[["session_id", "participant_id", "condition", "position"]].copy()
    frame["session_id"] = frame["session_id"].astype(int)
    return frame.reset_index(drop=True)
