"""Exports: the tidy scores table (participant x condition) and the long per-item table, CSV and Parquet."""

import math

import pandas as pd
import pytest

from data import EpisodeRecord, StudyStore
from data.exports import answers_table, scores_table, session_performance, write_exports
from questionnaires import builtin_instrument
from study_protocol import PhaseKind

SUS_BEST = [5, 1] * 5
SUS_NEUTRAL = [3] * 10
TLX = [50, 10, 30, 20, 40, 60]
ACCEPTANCE_POSITIVE = [1, 1, 5, 1, 1, 5, 1, 5, 1]
ACCEPTANCE_NEUTRAL = [3] * 9

PL_FEEDBACK = [
    {"feedback_kind": "correction", "feedback_label": 0, "executed_action": 0},
    {"feedback_kind": "correction", "feedback_label": 2, "executed_action": 2},
    {
        "feedback_kind": "correction",
        "feedback_label": 2,
        "executed_action": 2,
        "query": True,
        "query_cause": "epistemic",
    },
    {"feedback_kind": "reward", "feedback_label": 1, "query": True, "query_cause": "aleatoric"},
    {"feedback_kind": "reward", "feedback_label": 1},
    {"feedback_kind": "punishment", "feedback_label": -1, "query": True, "query_cause": "both"},
    {"feedback_kind": "hold", "feedback_label": 1},
    {"feedback_kind": "unsure"},
    {"passive": True},
    {"passive": True},
    {},
]


def as_answers(store, instrument, values):
    return dict(zip(builtin_instrument(instrument).item_ids, values, strict=True))


def run_phase(ledger, pid, *, steps=(), returns=(), evaluation_returns=(), forms=None, make_step=None):
    """Do the current phase: sessions get the given steps and episodes, questionnaires the given answers."""
    store = ledger.store
    phase = ledger.progress(pid).current
    ledger.begin_phase(pid, phase.id)
    if phase.kind in (PhaseKind.SESSION, PhaseKind.PRACTICE):
        sid = ledger.start_phase_session(pid, phase.id)
        store.append_steps([make_step(sid, i, **fields) for i, fields in enumerate(steps)])
        episodes = [(r, False) for r in returns] + [(r, True) for r in evaluation_returns]
        for index, (value, evaluation) in enumerate(episodes):
            store.append_episode(EpisodeRecord(sid, index, value, 100, evaluation=evaluation))
        store.end_session(sid)
    elif phase.kind is PhaseKind.QUESTIONNAIRE:
        ledger.record_questionnaire(
            pid, phase.instrument, as_answers(store, phase.instrument, forms[phase.instrument]), phase_id=phase.id
        )
    ledger.complete_phase(pid, phase.id)
    return phase


def run_until(ledger, pid, kind, **kwargs):
    while (phase := ledger.progress(pid).current).kind is not kind:
        run_phase(ledger, pid, **kwargs)
    return phase


@pytest.fixture
def study(store, ledger, make_step):
    neutral = {"sus": SUS_NEUTRAL, "tlx": TLX, "acceptance": ACCEPTANCE_NEUTRAL}
    ledger.add_participant("P001")  # order 0: PL, EQ, EAQPR, AQ, EAQ
    run_until(ledger, "P001", PhaseKind.SESSION)
    run_phase(ledger, "P001", steps=PL_FEEDBACK, returns=[-100, -80, -60, -40], make_step=make_step)
    for _ in range(3):
        run_phase(ledger, "P001", forms={"sus": SUS_NEUTRAL, "tlx": TLX, "acceptance": ACCEPTANCE_POSITIVE})
    run_phase(
        ledger, "P001", steps=[{}] * 4, returns=[-50, -30], evaluation_returns=[-20, -10], make_step=make_step
    )  # EQ
    for _ in range(3):
        run_phase(ledger, "P001", forms={"sus": SUS_BEST, "tlx": TLX, "acceptance": ACCEPTANCE_POSITIVE})
    # EAQPR: the SUS form is submitted, then the app dies before the phase completes; redone with other answers
    run_phase(ledger, "P001", steps=[{}], returns=[-5], make_step=make_step)
    phase = ledger.progress("P001").current
    ledger.begin_phase("P001", phase.id)
    ledger.record_questionnaire("P001", "sus", as_answers(store, "sus", SUS_BEST), phase_id=phase.id)
    for _ in range(3):  # the first of these redoes the SUS phase (attempt 2)
        run_phase(ledger, "P001", forms=neutral)
    ledger.add_participant("P002")  # order 1: EQ, AQ, PL, EAQ, EAQPR; stops after the first condition
    run_until(ledger, "P002", PhaseKind.SESSION)
    run_phase(
        ledger, "P002", steps=[{"feedback_kind": "reward", "feedback_label": 1}], returns=[-7], make_step=make_step
    )
    for _ in range(3):
        run_phase(ledger, "P002", forms={"sus": SUS_BEST, "tlx": [0] * 6, "acceptance": ACCEPTANCE_POSITIVE})
    return store


def row(table, pid, condition):
    found = table[(table["participant_id"] == pid) & (table["condition"] == condition)]
    assert len(found) == 1
    return found.iloc[0]


def test_scores_table_has_one_row_per_participant_and_condition(study):
    table = scores_table(study)
    assert len(table) == 10
    assert list(table.columns[:6]) == [
        "participant_id",
        "participant_index",
        "status",
        "condition",
        "order_id",
        "position",
    ]
    score_columns = [
        "sus_score",
        "tlx_mean",
        "tlx_mental_demand",
        "tlx_physical_demand",
        "tlx_temporal_demand",
        "tlx_performance",
        "tlx_effort",
        "tlx_frustration",
        "acceptance_usefulness",
        "acceptance_satisfying",
    ]
    assert [c for c in table.columns if c in score_columns] == score_columns
    pl = row(table, "P001", "PL")
    assert (pl["order_id"], pl["position"], pl["session_status"], pl["session_attempts"]) == (0, 1, "completed", 1)
    assert (pl["sus_score"], pl["tlx_mean"], pl["tlx_frustration"]) == (50.0, 35.0, 60.0)
    assert (pl["acceptance_usefulness"], pl["acceptance_satisfying"]) == (2.0, 2.0)


def test_feedback_counts_by_kind(study):
    pl = row(scores_table(study), "P001", "PL")
    counts = {
        c: int(pl[c])
        for c in (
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
    }
    assert counts == {
        "corrections": 3,
        "rewards": 2,
        "punishments": 1,
        "holds": 1,
        "unsure": 1,
        "feedback_instances": 6,
        "passive_rewards": 2,
        "queries": 3,
        "queries_epistemic": 2,
        "queries_aleatoric": 2,
        "steps": 11,
    }


def test_performance_uses_evaluation_episodes_else_the_last_ones(study):
    table = scores_table(study)
    pl, eq = row(table, "P001", "PL"), row(table, "P001", "EQ")
    assert (pl["performance"], pl["performance_source"], pl["episodes"]) == (-60.0, "last_episodes", 4)
    assert (eq["performance"], eq["performance_source"], eq["evaluation_episodes"]) == (-15.0, "evaluation", 2)
    assert row(scores_table(study, last_episodes=1), "P001", "PL")["performance"] == -40.0


def test_a_redone_questionnaire_is_scored_from_its_latest_form(study):
    eaqpr = row(scores_table(study), "P001", "EAQPR")
    assert eaqpr["sus_score"] == 50.0
    answers = answers_table(study)
    sus = answers[
        (answers["participant_id"] == "P001") & (answers["condition"] == "EAQPR") & (answers["instrument"] == "sus")
    ]
    assert sorted(sus.groupby("attempt")["used_in_scores"].first().items()) == [(1, False), (2, True)]


def test_missing_conditions_stay_visible_as_empty_rows(study):
    table = scores_table(study)
    p2 = table[table["participant_id"] == "P002"].set_index("condition")
    assert list(p2.index) == ["EQ", "AQ", "PL", "EAQ", "EAQPR"]
    assert p2.loc["EQ", "sus_score"] == 100.0 and p2.loc["EQ", "tlx_mean"] == 0.0
    assert p2.loc["EQ", "performance"] == -7.0
    assert p2.loc["AQ", ["sus_score", "performance"]].isna().all()
    assert pd.isna(p2.loc["AQ", "session_id"]) and pd.isna(p2.loc["AQ", "corrections"])
    p1 = table[table["participant_id"] == "P001"].set_index("condition")
    assert p1.loc[["AQ", "EAQ"], "sus_score"].isna().all()


def test_the_long_table_has_every_item_with_order_and_position(study):
    answers = answers_table(study)
    forms = answers.groupby("form_id")
    assert forms.ngroups == 3 + 3 + 4 + 3
    assert len(answers) == 25 * 4 + 10
    first = answers[answers["form_id"] == answers["form_id"].min()]
    assert list(first["item"]) == [f"q{i}" for i in range(1, 11)]
    assert list(first["item_number"]) == list(range(1, 11))
    assert set(first["value"]) == {3}
    assert (first["condition"].iloc[0], first["position"].iloc[0], first["order_id"].iloc[0]) == ("PL", 1, 0)


def test_exports_are_written_as_csv_and_parquet_from_a_read_only_store(study, store_path, tmp_path):
    with StudyStore.open(store_path, read_only=True) as reader:  # the writer still holds the lock
        paths = write_exports(reader, tmp_path / "exports")
    assert {p.name for p in paths.values()} == {"scores.csv", "scores.parquet", "answers.csv", "answers.parquet"}
    scores = pd.read_parquet(paths["scores_parquet"])
    pd.testing.assert_frame_equal(scores, scores_table(study))
    from_csv = pd.read_csv(paths["scores_csv"])
    assert row(from_csv, "P001", "EQ")["sus_score"] == 100.0
    assert len(pd.read_csv(paths["answers_csv"])) == len(answers_table(study))


def test_session_performance_known_answers():
    frame = pd.DataFrame(
        {"episode_index": [0, 1, 2, 3], "episode_return": [1.0, 2.0, 3.0, 10.0], "evaluation": [0, 0, 0, 1]}
    )
    assert session_performance(frame) == (10.0, "evaluation")
    assert session_performance(frame[frame["evaluation"] == 0], last_episodes=2) == (2.5, "last_episodes")
    value, source = session_performance(frame.iloc[0:0])
    assert math.isnan(value) and source is None


def test_a_study_without_answers_yet_has_every_score_column_empty(store, ledger):
    ledger.add_participant("P001")
    table = scores_table(store)
    assert len(table) == 5
    for column in ("sus_score", "tlx_mean", "tlx_performance", "acceptance_satisfying", "performance"):
        assert table[column].dtype == float and table[column].isna().all()
    assert table["corrections"].isna().all()


COUNTS = ("corrections", "rewards", "punishments", "holds", "unsure", "feedback_instances", "passive_rewards")
QUERY_COUNTS = ("queries", "queries_epistemic", "queries_aleatoric")


def test_a_count_without_events_is_zero_not_missing(study, ledger, make_step):
    ledger.add_participant("P003")  # order 2; its first session stores no step and no episode
    run_until(ledger, "P003", PhaseKind.SESSION)
    run_phase(ledger, "P003", make_step=make_step)
    table = scores_table(study)
    eq = row(table, "P001", "EQ")  # four steps without feedback or queries (every query_cause NULL)
    assert {c: eq[c] for c in (*COUNTS, *QUERY_COUNTS, "steps")} == {
        **dict.fromkeys((*COUNTS, *QUERY_COUNTS), 0),
        "steps": 4,
    }
    reward_only = row(table, "P002", "EQ")
    assert (reward_only["rewards"], reward_only["queries_epistemic"], reward_only["queries_aleatoric"]) == (1, 0, 0)
    first = table[(table["participant_id"] == "P003") & (table["position"] == 1)].iloc[0]
    assert not pd.isna(first["session_id"])
    assert all(first[c] == 0 for c in (*COUNTS, *QUERY_COUNTS, "steps", "episodes", "evaluation_episodes"))
    assert math.isnan(first["performance"]) and pd.isna(first["performance_source"])
    for column in (*COUNTS, *QUERY_COUNTS, "steps", "episodes", "evaluation_episodes"):
        assert table[column].dtype == "Int64"
        assert table.loc[table["session_id"].notna(), column].notna().all(), column
        assert table.loc[table["session_id"].isna(), column].isna().all(), column  # no session: still missing
