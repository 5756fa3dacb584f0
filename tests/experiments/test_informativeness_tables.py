"""The queries' informativeness in the results: stored with every run, in the tables' evidence columns and in
the study-learning benchmark's table, and "-" for what was stored before it (known answers)."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from data import StudyStore
from experiments.evidence import EVIDENCE_COLUMNS, INFORMATIVENESS_COLUMNS, mean_ignoring_nan, row_evidence
from experiments.records import run_into_store, stored_informativeness
from experiments.reproduce import markdown_table, summarize
from experiments.run import RunResult, RunSpec, run_learning, task_teacher
from experiments.study_learning import condition_rows, markdown
from experiments.tables import TABLE1
from session import InformativenessReport

NAN = math.nan
V1_STUDY = Path(__file__).resolve().parents[2] / "docs" / "results" / "study-learning" / "v1"


def _report(auroc_e, lift_e, *, eq_first=0, eq_last=0, aq_in=0, aq_out=0):
    """A report of 600 decisions, ten per bin: ``eq_first`` epistemic queries in each bin of the first tenth,
    ``eq_last`` in every other; 100 decisions in the region, 500 outside."""
    return InformativenessReport(
        decisions=600,
        agent_wrong_share=0.5,
        auroc_epistemic_agent_wrong=auroc_e,
        auroc_aleatoric_label_wrong=NAN,
        auroc_aleatoric_agent_wrong=NAN,
        auroc_aleatoric_region=NAN,
        lift_epistemic=lift_e,
        lift_aleatoric=NAN,
        labels=0,
        bin_decisions=(10,) * 60,
        bin_epistemic_queries=(eq_first,) * 6 + (eq_last,) * 54,
        bin_aleatoric_queries=(0,) * 60,
        bin_agent_wrong=(5,) * 60,
        bin_epistemic_uncertain=(0,) * 60,
        decisions_in_region=100,
        decisions_outside_region=500,
        aleatoric_queries_in_region=aq_in,
        aleatoric_queries_outside_region=aq_out,
    ).as_dict()


def _run(informativeness, seed=0):
    spec = RunSpec("cartpole", "ICREATe", seed, task_teacher("cartpole"))
    episodes = (
        {"teaching": True, "length": 100, "corrections": 30, "rewards": 0, "punishments": 0, "queries_total": 50,
         "passive_rewards": 0, "return": 100.0},
        {"teaching": False, "length": 200, "return": 200.0},
    )  # fmt: skip
    return RunResult(spec, episodes, None, informativeness)


def test_mean_ignoring_nan():
    assert mean_ignoring_nan([1.0, NAN, 3.0]) == 2.0
    assert math.isnan(mean_ignoring_nan([NAN, NAN])) and math.isnan(mean_ignoring_nan([]))


def test_a_rows_evidence_has_the_mean_measures_of_its_runs_ignoring_nan_and_old_runs():
    runs = [
        _run(_report(0.8, NAN, eq_first=8, eq_last=1, aq_in=50, aq_out=50)),
        _run(_report(0.6, 2.0, eq_first=6, eq_last=3, aq_in=10, aq_out=0)),
        _run(None),  # stored before the report
    ]
    evidence = row_evidence(runs, [200.0, 200.0, 200.0])
    assert set(INFORMATIVENESS_COLUMNS) <= set(EVIDENCE_COLUMNS) and set(EVIDENCE_COLUMNS) == set(evidence)
    assert evidence["auroc_epistemic_agent_wrong"] == pytest.approx(0.7)
    assert evidence["lift_epistemic"] == 2.0  # the NaN of the first run is left out
    assert evidence["epistemic_query_share_first_tenth"] == pytest.approx(0.7)
    assert evidence["epistemic_query_share_last_quarter"] == pytest.approx(0.2)
    assert evidence["aleatoric_query_share_region"] == pytest.approx((0.5 + 0.1) / 2)
    assert evidence["aleatoric_query_share_outside"] == pytest.approx(0.05)
    assert evidence["agent_wrong_share"] == 0.5 and math.isnan(evidence["lift_aleatoric"])
    old = row_evidence([_run(None)], [200.0])
    assert all(math.isnan(old[name]) for name in INFORMATIVENESS_COLUMNS)


def test_the_table_shows_three_compact_columns_and_a_dash_for_runs_stored_before_them():
    row = TABLE1.rows[14]
    new = summarize(row, [_run(_report(0.8, 1.5, eq_first=4, eq_last=1))])
    old = summarize(row, [_run(None)])
    text = markdown_table(TABLE1, [new, old], 1, 1)
    header = next(line for line in text.splitlines() if line.startswith("| # |"))
    assert header.endswith("| AUROC u_e | lift e | EQ share 1st tenth -> last quarter |")
    new_line, old_line = (line for line in text.splitlines() if line.startswith(f"| {row.number} |"))
    assert new_line.endswith("| 0.80 | 1.50 | 40% -> 10% |")
    assert old_line.endswith("| - | - | - |")
    assert len(new_line.split("|")) == len(header.split("|")) == len(text.splitlines()[3].split("|"))


def test_a_run_stored_step_by_step_keeps_each_steps_audit_and_its_report(tmp_path):
    spec = RunSpec("cartpole", "ICREATe", 1, task_teacher("cartpole", feedback_episodes=3), 1)
    light = run_learning(spec)
    with StudyStore.create(tmp_path / "s.sqlite") as store:
        session_id = run_into_store(store, spec, wall_time=lambda: 1.0, store_observations=False)
        steps, audits = store.steps(session_id), store.step_audits(session_id)
        report = stored_informativeness(store, session_id)
    assert report.as_dict() == light.informativeness  # the same seeds, the same run
    assert [a.step_index for a in audits] == [s.step_index for s in steps] and len(steps) == report.decisions
    wrong = [not a.agent_right(s) for a, s in zip(audits, steps, strict=True)]
    assert np.mean(wrong) == pytest.approx(report.agent_wrong_share)
    labelled = [a.label_right for a, s in zip(audits, steps, strict=True) if s.feedback_kind is not None]
    assert None not in labelled and sum(labelled) == light.audit["teacher_labels_right"]
    assert all(a.label_right is None for a, s in zip(audits, steps, strict=True) if s.feedback_kind is None)
    assert {a.in_region for a in audits} <= {True, False, None}


def _outcome(participant, condition, informativeness=None):
    outcome = {
        "key": f"P{participant:03d}-{condition}",
        "participant": participant,
        "condition": condition,
        "evaluation_returns": [-9000.0],
        "teaching_returns": [-9000.0, -1000.0],
        "counts": {"decisions": 900, "corrections": 10, "rewards": 0, "punishments": 0, "queries": 40,
                   "passive_rewards": 0, "queries_epistemic": 30, "queries_aleatoric": 10},
        "updates": 60,
    }  # fmt: skip
    if informativeness is not None:
        outcome["informativeness"] = informativeness
    return outcome


def test_the_study_table_averages_the_measures_over_the_participants_with_a_report():
    outcomes = [
        _outcome(1, "EAQ", _report(0.9, 3.0, aq_in=20, aq_out=50)),
        _outcome(2, "EAQ", _report(0.7, NAN, aq_in=40, aq_out=0)),
        _outcome(3, "EAQ"),  # stored before the report
        _outcome(1, "PL"),
    ]
    eaq, pl = condition_rows(outcomes, ("EAQ", "PL"))
    assert eaq.epistemic_queries == 30 and eaq.aleatoric_queries == 10  # from every session's counts
    assert eaq.auroc_epistemic_agent_wrong == pytest.approx(0.8) and eaq.lift_epistemic == 3.0
    assert eaq.aleatoric_query_share_region == pytest.approx(0.3) and eaq.aleatoric_query_share_outside == 0.05
    assert math.isnan(pl.auroc_epistemic_agent_wrong)
    text = markdown(outcomes, ("EAQ", "PL"), title="t")
    assert "| EAQ | 30 | 10 | 0.80 | 3.00 | - | 0% | 0% | 0.300 | 0.050 |" in text
    assert "| PL | 30 | 10 | - | - | - | - | - | - | - |" in text


def test_the_v1_study_table_is_regenerated_with_a_dash_for_the_measures_it_did_not_store():
    outcomes = [json.loads(p.read_text()) for p in sorted((V1_STUDY / "sessions").glob("*.json"))]
    assert outcomes and not any("informativeness" in o for o in outcomes)
    conditions = ("PL", "EQ", "AQ", "EAQ", "EAQPR")
    text = markdown(outcomes, conditions, title="Study-learning benchmark: what ten-minute sessions taught")
    stored = (V1_STUDY / "study-learning.md").read_text().splitlines()
    lines = text.splitlines()
    assert all(line in lines for line in stored)  # the stored table, unchanged, and the new one beside it
    new = [line for line in lines if line not in stored and line.startswith("| EQ |")]
    assert new == ["| EQ | 3,225 | 0 | - | - | - | - | - | - | - |"]
