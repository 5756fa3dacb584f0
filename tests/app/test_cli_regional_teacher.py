"""``icreate simulate`` and ``icreate reproduce`` with the regional simulated teacher (Sect. 3.2.2, 4.1.1)."""

import dataclasses
import gzip
import json

import pytest

from app.cli import main


def _stored_run(folder, key):
    return json.loads(gzip.decompress((folder / "runs" / f"{key}.json.gz").read_bytes()))


def test_reproduce_takes_the_regional_teacher_as_teacher_overrides(tmp_path):
    argv = ["reproduce", "table1", "--rows", "15", "--seeds", "1", "--episodes", "1", "--workers", "1"]
    argv += ["--learner", "episode_update_steps=5", "--out", str(tmp_path)]
    argv += ["--teacher", "inconsistency=regional", "--teacher", "region_mistake_rate=0.4", "--teacher", "mistake_rate=0"]
    assert main(argv) == 0
    run = _stored_run(tmp_path, "table1-15-seed0")
    teacher = run["spec"]["teacher"]
    assert (teacher["inconsistency"], teacher["region_mistake_rate"], teacher["mistake_rate"]) == ("regional", 0.4, 0.0)
    audit = run["audit"]
    assert audit["teacher_decided_in_region"] > 0
    assert audit["teacher_mistakes"] == audit["teacher_mistakes_in_region"]  # none outside the region
    table = (tmp_path / "table1.md").read_text()
    assert "wrong 40% of the time in the task's inconsistency region and 0% elsewhere" in table


def test_simulate_takes_the_regional_teacher_as_options(tmp_path, capsys):
    argv = ["simulate", "--task", "cartpole", "--method", "ICREATe", "--episodes", "1", "--evaluation-episodes", "1"]
    argv += ["--workers", "1", "--out", str(tmp_path), "--mistake-rate", "0"]
    argv += ["--teacher-inconsistency", "regional", "--region-mistake-rate", "0.5"]
    assert main(argv) == 0
    teacher = _stored_run(tmp_path, "cartpole-ICREATe-seed0")["spec"]["teacher"]
    assert (teacher["inconsistency"], teacher["region_mistake_rate"], teacher["mistake_rate"]) == ("regional", 0.5, 0.0)
    capsys.readouterr()
    assert main([*argv[:-4], "--seeds", "1"]) == 2  # the same folder with a uniform teacher: refused, not replaced
    assert "teacher.inconsistency: 'regional' -> 'uniform'" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["reproduce", "table1", "--teacher", "inconsistency=regionl"], "expected one of uniform, regional, got 'regionl'"),
        (["reproduce", "table1", "--teacher", "region_mistake_rate=2"], r"region_mistake_rate must lie in [0, 1], got 2"),
        (["reproduce", "table1", "--teacher", "inconsistency=1"], "--teacher inconsistency: expected one of uniform"),
    ],
)
def test_bad_regional_settings_are_one_clear_line(argv, message, capsys):
    assert main(argv) == 2
    error = capsys.readouterr().err
    assert message in error and len(error.strip().splitlines()) == 1


@pytest.mark.parametrize(
    ("option", "message"),
    [
        (["--region-mistake-rate", "2"], "expected a number between 0 and 1, got 2"),
        (["--teacher-inconsistency", "local"], "invalid choice: 'local'"),
    ],
)
def test_bad_simulate_options_are_usage_errors(option, message, capsys):
    with pytest.raises(SystemExit) as stopped:
        main(["simulate", "--task", "cartpole", "--method", "ICREATe", *option])
    assert stopped.value.code == 2
    assert message in capsys.readouterr().err


def test_simulate_refuses_a_regional_teacher_for_a_task_without_a_region(monkeypatch, tmp_path, capsys):
    import tasks

    nowhere = dataclasses.replace(tasks.get_task("cartpole"), name="cartpole_nowhere", inconsistency_region=None)
    monkeypatch.setattr(tasks, "get_task", lambda name: nowhere)
    argv = ["simulate", "--task", "cartpole", "--method", "ICREATe", "--teacher-inconsistency", "regional"]
    assert main([*argv, "--out", str(tmp_path)]) == 2
    assert "task 'cartpole_nowhere' has none" in capsys.readouterr().err
    assert not (tmp_path / "runs").exists()
