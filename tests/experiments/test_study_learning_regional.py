"""The study-learning benchmark with a regionally inconsistent human-like participant (Sect. 3.2.2)."""

import argparse
import importlib.util
import json
import sys
from pathlib import Path

import pytest

from study_protocol import default_config

BENCH = Path(__file__).resolve().parents[2] / "bench" / "study_learning.py"


@pytest.fixture(scope="module")
def bench():
    """bench/study_learning.py as a module (it is a script, not a package)."""
    spec = importlib.util.spec_from_file_location("bench_study_learning", BENCH)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    yield module
    del sys.modules[spec.name]


def _job(bench, **chosen):
    settings = dict(decision_rate=None, update_interval="study", profile=None, minutes=0.1, participants=1)
    settings |= dict(participant_style="human_like", inconsistency="uniform", region_mistake_rate=0.5) | chosen
    return bench.jobs(argparse.Namespace(**settings), default_config())[0]


def test_a_regional_session_records_the_choice_and_the_region(bench):
    outcome = bench.run_session(_job(bench, inconsistency="regional", region_mistake_rate=0.5))
    assert outcome["inconsistency"] == "regional" and outcome["region_mistake_rate"] == 0.5
    region = outcome["region"]
    assert (region["name"], region["threshold"], region["above"]) == ("right_side", 77, True)  # the study's Skiing
    assert {"judged_in_region", "mistakes_in_region"} <= set(outcome["participant_tally"])
    json.dumps(outcome)  # written as the session's file


def test_a_uniform_job_records_no_region(bench):
    job = _job(bench)
    assert (job["inconsistency"], job["region_mistake_rate"]) == ("uniform", None)
    assert bench._inconsistency_record("uniform", None, None) == {
        "inconsistency": "uniform",
        "region_mistake_rate": None,
        "region": None,
    }


def test_the_tapping_participant_refuses_a_regional_inconsistency(bench, monkeypatch, tmp_path, capsys):
    with pytest.raises(ValueError, match="the tapping participant has no regional inconsistency"):
        bench.run_session(_job(bench, participant_style="tapping", inconsistency="regional"))
    argv = ["study_learning.py", "--out", str(tmp_path), "--participant-style", "tapping", "--inconsistency", "regional"]
    monkeypatch.setattr(sys, "argv", argv)
    with pytest.raises(SystemExit):
        bench.main()
    assert "--inconsistency regional: expected --participant-style human_like, got tapping" in capsys.readouterr().err
