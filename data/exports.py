"""Tables for the experimenters' analysis scripts, through pandas: scores per condition and answers per item.

``scores_table``: one row per human participant x condition of their order,
whether or not the session took place (missing data stay visible as NaN so the
Friedman test's complete-block rule can be applied explicitly). Columns:

- ids: participant_id, participant_index, status, condition, order_id, position;
- the session used: session_id, session_status, session_attempts (the latest
  completed teaching session of that condition, else the latest one);
- every score of every instrument answered, named ``<instrument>_<subscale>``:
  sus_score, tlx_mean and tlx_<scale> for the six scales, acceptance_usefulness,
  acceptance_satisfying (from the latest form of each instrument for that condition);
- feedback counts of the session's steps by kind: corrections, rewards,
  punishments, holds, unsure, feedback_instances (corrections + rewards +
  punishments, Table 5), passive_rewards, queries, queries_epistemic, queries_aleatoric, steps;
  every count is 0 when the session has no such step (or no step at all), <NA> only without a session;
- performance: the mean return of the session's evaluation episodes if it has
  any, else of its last ``last_episodes`` (default 3) episodes; performance_source
  says which ('evaluation' or 'last_episodes') and episodes counts them all.

``answers_table``: the long table, one row per stored item answer, with
``used_in_scores`` marking the forms the scores come from (a redone
questionnaire keeps its earlier, superseded form).
"""

from __future__ import annotations

from collections.abc import Collection
from pathlib import Path

import pandas as pd

from common.vocabulary import SessionStatus
from data.store import StudyStore
from questionnaires import UnknownInstrumentError, builtin_instrument, score

ID_COLUMNS = ("participant_id", "participant_index", "status", "condition", "order_id", "position")
COUNT_COLUMNS = (
    "corrections",
    "rewards",
    "punishments",
    "holds",
    "unsure",
    "feedback_instances",
    "passive_rewards",
    "queries",
    "queries_epistemic",
    "queries_aleatoric",
    "steps",
)
DEFAULT_LAST_EPISODES = 3


def _read(store: StudyStore, sql: str, params: tuple = ()) -> pd.DataFrame:
    return pd.read_sql_query(sql, store.connection, params=params)


ANALYSED_KINDS = ("human",)
"""The participant kinds analysed by default: people; pilots and scripted runs only when asked for."""


def _assignments(store: StudyStore, kinds: Collection[str] = ANALYSED_KINDS) -> pd.DataFrame:
    marks = ", ".join("?" * len(kinds))
    return _read(
        store,
        f"""
        SELECT p.participant_id, p.participant_index, p.status, a.condition, p.order_id, a.position
        FROM assignments a JOIN participants p USING (participant_id)
        WHERE p.kind IN ({marks}) ORDER BY CASE p.kind WHEN 'human' THEN 0 WHEN 'pilot' THEN 1 ELSE 2 END,
        p.participant_index, a.position""",
        tuple(kinds),
    )


def _chosen_sessions(store: StudyStore) -> pd.DataFrame:
    sessions = _read(
        store,
        """
        SELECT participant_id, condition, session_id, status AS session_status FROM sessions
        WHERE kind = 'teaching' ORDER BY session_id""",
    )
    if sessions.empty:
        return pd.DataFrame(columns=["participant_id", "condition", "session_id", "session_status", "session_attempts"])
    sessions["completed"] = sessions["session_status"] == SessionStatus.COMPLETED
    attempts = sessions.groupby(["participant_id", "condition"]).size().rename("session_attempts")
    chosen = (
        sessions.sort_values(["completed", "session_id"])
        .groupby(["participant_id", "condition"])
        .tail(1)
        .drop(columns="completed")
    )
    return chosen.merge(attempts.reset_index(), on=["participant_id", "condition"])


def _count(condition: str) -> str:
    """SQL for the number of a session's steps where ``condition`` holds: 0 (never NULL) when none does."""
    return f"COUNT(CASE WHEN {condition} THEN 1 END)"


def _feedback_counts(store: StudyStore) -> pd.DataFrame:
    # SUM over a session whose steps all have NULL there (no feedback, no query cause) would be NULL, not 0
    counts = _read(
        store,
        f"""
        SELECT session_id,
               {_count("feedback_kind = 'correction'")} AS corrections,
               {_count("feedback_kind = 'reward'")} AS rewards,
               {_count("feedback_kind = 'punishment'")} AS punishments,
               {_count("feedback_kind = 'hold'")} AS holds,
               {_count("feedback_kind = 'unsure'")} AS unsure,
               {_count("passive")} AS passive_rewards,
               {_count("query")} AS queries,
               {_count("query_cause IN ('epistemic', 'both')")} AS queries_epistemic,
               {_count("query_cause IN ('aleatoric', 'both')")} AS queries_aleatoric,
               COUNT(*) AS steps
        FROM steps GROUP BY session_id""",
    )
    counts["feedback_instances"] = counts["corrections"] + counts["rewards"] + counts["punishments"]
    return counts


def session_performance(returns: pd.DataFrame, last_episodes: int = DEFAULT_LAST_EPISODES) -> tuple[float, str | None]:
    """Mean return of the evaluation episodes if any, else of the last ``last_episodes`` episodes.

    ``returns`` has columns episode_index, episode_return, evaluation for one
    session; returns ``(performance, source)``, ``(nan, None)`` without episodes.
    """
    if returns.empty:
        return float("nan"), None
    evaluation = returns[returns["evaluation"].astype(bool)]
    if not evaluation.empty:
        return float(evaluation["episode_return"].mean()), "evaluation"
    last = returns.sort_values("episode_index").tail(last_episodes)
    return float(last["episode_return"].mean()), "last_episodes"


def _performance(store: StudyStore, last_episodes: int) -> pd.DataFrame:
    episodes = _read(store, "SELECT session_id, episode_index, episode_return, evaluation FROM episodes")
    rows = []
    for session_id, group in episodes.groupby("session_id"):
        value, source = session_performance(group, last_episodes)
        rows.append(
            {
                "session_id": session_id,
                "performance": value,
                "performance_source": source,
                "episodes": len(group),
                "evaluation_episodes": int(group["evaluation"].sum()),
            }
        )
    return pd.DataFrame(
        rows, columns=["session_id", "performance", "performance_source", "episodes", "evaluation_episodes"]
    )


def _forms(store: StudyStore) -> pd.DataFrame:
    return _read(
        store,
        """
        SELECT f.form_id, f.participant_id, f.condition, f.instrument, f.version, f.phase_id, f.attempt,
               f.session_id, f.wall_time AS submitted_wall, a.item, a.value, a.wall_time
        FROM answers a JOIN forms f USING (form_id) ORDER BY f.form_id""",
    )


def _latest_form_ids(forms: pd.DataFrame) -> set[int]:
    if forms.empty:
        return set()
    latest = forms.groupby(["participant_id", "condition", "instrument"], dropna=False)["form_id"].max()
    return set(int(i) for i in latest)


def _scores(store: StudyStore, forms: pd.DataFrame) -> pd.DataFrame:
    library = store.stored_instruments()
    rows = []
    latest = _latest_form_ids(forms)
    for form_id, form in forms[forms["form_id"].isin(latest)].groupby("form_id"):
        first = form.iloc[0]
        instrument = library.get(first["instrument"], first["version"])
        if not instrument.scored:  # demographics, comments, rankings: answers only, no score
            continue
        answers = dict(zip(form["item"], form["value"].astype(int), strict=True))
        for subscale, value in score(instrument, answers).items():
            rows.append(
                {
                    "participant_id": first["participant_id"],
                    "condition": first["condition"],
                    "column": f"{instrument.id}_{subscale}",
                    "value": value,
                    "form_id": form_id,
                }
            )
    if not rows:
        return pd.DataFrame(columns=["participant_id", "condition"])
    long = pd.DataFrame(rows)
    wide = long.pivot_table(index=["participant_id", "condition"], columns="column", values="value", aggfunc="first")
    order = list(dict.fromkeys(long["column"]))  # instruments and subscales in the order they were scored
    return wide[order].reset_index()


def _score_names(store: StudyStore, scored: pd.DataFrame) -> list[str]:
    """Score columns: those of the configured questionnaires (even before any answer), then any other scored."""
    stored = store.stored_instruments()
    names = []
    for instrument_id in store.config.questionnaires if store.config else ():
        if instrument_id in stored.ids():
            instrument = stored.get(instrument_id)
        else:
            try:
                instrument = builtin_instrument(instrument_id)
            except UnknownInstrumentError:
                continue
        names += [f"{instrument.id}_{subscale.id}" for subscale in instrument.subscales]
    others = [c for c in scored.columns if c not in ("participant_id", "condition", *names)]
    return names + others


def scores_table(
    store: StudyStore, *, last_episodes: int = DEFAULT_LAST_EPISODES, kinds: Collection[str] = ANALYSED_KINDS
) -> pd.DataFrame:
    """One row per participant of ``kinds`` (people by default) x condition (see the module docstring)."""
    table = _assignments(store, kinds)
    table = table.merge(_chosen_sessions(store), on=["participant_id", "condition"], how="left")
    scored = _scores(store, _forms(store))
    table = table.merge(scored, on=["participant_id", "condition"], how="left")
    table = table.merge(_feedback_counts(store), on="session_id", how="left")
    table = table.merge(_performance(store, last_episodes), on="session_id", how="left")
    for column in ("session_id", "session_attempts", *COUNT_COLUMNS, "episodes", "evaluation_episodes"):
        table[column] = table[column].astype("Int64")
    # a session without steps or episodes counts 0 of them; only a condition without a session stays <NA>
    held = table["session_id"].notna()
    for column in (*COUNT_COLUMNS, "episodes", "evaluation_episodes"):
        table.loc[held, column] = table.loc[held, column].fillna(0)
    names = _score_names(store, scored)
    for column in (*names, "performance"):
        table[column] = table[column].astype(float) if column in table else float("nan")
    ordered = [
        *ID_COLUMNS,
        "session_id",
        "session_status",
        "session_attempts",
        *names,
        *COUNT_COLUMNS,
        "performance",
        "performance_source",
        "episodes",
        "evaluation_episodes",
    ]
    return table[ordered].reset_index(drop=True)


def answers_table(store: StudyStore, kinds: Collection[str] = ANALYSED_KINDS) -> pd.DataFrame:
    """The long table: one row per stored item answer, with order id, position (of participants of ``kinds``)
    and ``used_in_scores``."""
    forms = _forms(store)
    library = store.stored_instruments()
    numbers = {(i.id, i.version, item.id): item.number for i in library.instruments for item in i.items}
    forms["item_number"] = [
        numbers[(i, v, item)] for i, v, item in zip(forms["instrument"], forms["version"], forms["item"], strict=True)
    ]
    forms["used_in_scores"] = forms["form_id"].isin(_latest_form_ids(forms))
    positions = _assignments(store, kinds)[["participant_id", "condition", "order_id", "position"]]
    table = forms.merge(positions, on=["participant_id", "condition"], how="left")
    for column in ("order_id", "position", "session_id"):
        table[column] = table[column].astype("Int64")
    columns = [
        "participant_id",
        "condition",
        "order_id",
        "position",
        "instrument",
        "version",
        "form_id",
        "phase_id",
        "attempt",
        "session_id",
        "item",
        "item_number",
        "value",
        "wall_time",
        "submitted_wall",
        "used_in_scores",
    ]
    return table[columns].sort_values(["form_id", "item_number"]).reset_index(drop=True)


def write_exports(
    store: StudyStore, directory: str | Path, *, last_episodes: int = DEFAULT_LAST_EPISODES
) -> dict[str, Path]:
    """Write scores and answers as CSV and Parquet into ``directory`` (created if needed; files replaced).

    Exports are derived data, rebuilt from the store at will; the store itself is never touched.
    """
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    tables = {"scores": scores_table(store, last_episodes=last_episodes), "answers": answers_table(store)}
    paths: dict[str, Path] = {}
    for name, table in tables.items():
        paths[f"{name}_csv"] = directory / f"{name}.csv"
        paths[f"{name}_parquet"] = directory / f"{name}.parquet"
        table.to_csv(paths[f"{name}_csv"], index=False)
        table.to_parquet(paths[f"{name}_parquet"], index=False)
    return paths
