"""Simulated-teacher runs: determinism, resumable sweeps, clear errors."""

import gzip
import json

import pytest

from app.cli import main
from experiments import sweep
from experiments.reproduce import row_spec
from experiments.run import EPISODE_COLUMNS, RunSpec, run_learning, task_teacher
from experiments.sweep import result_path, run_sweep
from experiments.tables import TABLE1, TABLES

FAST = (("episode_update_steps", 10),)


def _spec(seed=0, method="ICREATe", episodes=3, **teacher):
    return RunSpec(
        "cartpole", method, seed, task_teacher("cartpole", feedback_episodes=episodes, **teacher), 1, FAST, "t"
    )


def test_a_run_records_every_episode_with_every_column():
    result = run_learning(_spec())
    assert len(result.episodes) == 4
    assert [e["teaching"] for e in result.episodes] == [True, True, True, False]
    for record in result.episodes:
        assert set(EPISODE_COLUMNS) <= set(record)
    teaching = [e for e in result.episodes if e["teaching"]]
    given = sum(e["corrections"] + e["rewards"] + e["punishments"] for e in teaching)
    assert 0 < given < sum(e["length"] for e in teaching)


def test_same_spec_same_result_and_round_trip():
    first, second = run_learning(_spec(seed=3)), run_learning(_spec(seed=3))
    assert first == second
    assert type(first).from_dict(json.loads(json.dumps(first.to_dict()))) == first


def test_sweep_resumes_without_rerunning_finished_runs(tmp_path, monkeypatch):
    specs = [_spec(seed=s, episodes=1) for s in range(2)]
    first = run_sweep(specs, tmp_path, workers=1, progress=False)
    result_path(tmp_path, specs[1]).unlink()
    ran = []
    original = sweep._run_in_worker
    monkeypatch.setattr(sweep, "_run_in_worker", lambda spec: ran.append(spec.seed) or original(spec))
    second = run_sweep(specs, tmp_path, workers=1, progress=False)
    assert ran == [1]
    assert first == second


def test_local_workers_give_the_same_results_as_one_process(tmp_path):
    specs = [_spec(seed=s, episodes=1) for s in range(2)]
    serial = run_sweep(specs, tmp_path / "a", workers=1, progress=False)
    parallel = run_sweep(specs, tmp_path / "b", workers=2, progress=False)
    assert serial == parallel


def test_bad_specs_are_refused_with_the_valid_choices():
    with pytest.raises(ValueError, match="task names.*cartpole"):
        RunSpec("cartpol", "ICREATe", 0)
    with pytest.raises(ValueError, match="unknown condition 'ICREATe V.9'.*ICREATe V.1"):
        RunSpec("cartpole", "ICREATe V.9", 0)
    with pytest.raises(ValueError, match="only from evaluations.*100% corrections"):
        _spec(method="D-TAMER", correction_share=1.0)
    with pytest.raises(ValueError, match="only from corrections"):
        _spec(method="HG-DAgger", correction_share=0.0)
    with pytest.raises(ValueError, match="seed must be"):
        _spec(seed=-1)


def test_table_rows_map_to_valid_specs():
    for table in TABLES.values():
        if table.task != "cartpole":
            continue
        for row in table.rows:
            spec = row_spec(table, row, 0, episodes=2, evaluation_episodes=1)
            assert spec.teacher.correction_share == row.correction_share
    assert len(TABLE1.rows) == 20
    assert row_spec(TABLE1, TABLE1.rows[19], 0, episodes=2, evaluation_episodes=1).teacher.rate_multiplier == 3.0


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["simulate", "--task", "nope", "--method", "ICREATe"], "task names"),
        (["simulate", "--task", "cartpole", "--method", "nope"], "unknown condition"),
        (
            ["simulate", "--task", "cartpole", "--method", "HG-DAgger", "--correction-share", "0"],
            "only from corrections",
        ),
        (["reproduce", "table7"], "expected one of: table1"),
        (["reproduce", "table1", "--teacher", "speed=1"], "--teacher expects NAME=VALUE"),
        (["reproduce", "table1", "--teacher", "mistake_rate=abc"], "expected a number or true/false"),
        (["reproduce", "fig6", "--task", "pong_decoded"], "fig6 --task must be one of cartpole, skiing"),
        (["reproduce", "fig7", "--task", "skiing"], "--task applies to the tables and fig6 only"),
        (["reproduce", "table3", "--task", "enduro", "--status"], "--task must be a variant of table3's task 'pong'"),
        (["reproduce", "table3", "--task", "pongg", "--status"], "expected one of the task names"),
    ],
)
def test_cli_errors_are_one_clear_line(argv, message, capsys):
    assert main(argv) == 2
    assert message in capsys.readouterr().err


def test_cli_rejects_zero_seeds(capsys):
    with pytest.raises(SystemExit):
        main(["simulate", "--task", "cartpole", "--method", "ICREATe", "--seeds", "0"])
    assert "expected a whole number >= 1, got 0" in capsys.readouterr().err


def test_runs_go_to_the_study_store_once(tmp_path):
    from data.store import StudyStore
    from experiments.records import open_or_create_store, record_runs

    results = [run_learning(_spec(seed=s, episodes=2)) for s in range(2)]
    path = tmp_path / "runs.sqlite"
    with open_or_create_store(path) as store:
        assert record_runs(store, results, wall_time=1.0) == 2
    with open_or_create_store(path) as store:
        assert record_runs(store, results, wall_time=2.0) == 0  # resumed: nothing twice
    with StudyStore.open(path, read_only=True) as store:
        sessions = store.sessions("sim")
        assert [s.condition for s in sessions] == ["ICREATe", "ICREATe"]
        episodes = store.episodes(sessions[0].session_id)
        assert [e.episode_return for e in episodes] == [e["return"] for e in results[0].episodes]
        assert [e.evaluation for e in episodes] == [False, False, True]
        assert episodes[0].corrections == results[0].episodes[0]["corrections"]


def test_a_truncated_skiing_episode_is_charged_its_unpassed_gates(monkeypatch):
    import dataclasses

    import experiments.run as run_module

    short = dataclasses.replace(run_module.get_task("skiing"), max_episode_steps=20)
    monkeypatch.setattr(run_module, "get_task", lambda name: short)
    spec = RunSpec("skiing", "ICREATe", 0, task_teacher("skiing", feedback_episodes=0), 1, FAST, "ski")
    episode = run_learning(spec).episodes[0]
    assert episode["length"] == 20
    # 20 decisions of the game clock (a few points each) plus 20 unpassed gates x -500
    assert -10_000 - 20 * 40 < episode["return"] < -10_000


def test_reproduce_passes_learner_and_teacher_overrides(tmp_path):
    assert (
        main(
            [
                "reproduce",
                "table1",
                "--rows",
                "15",
                "--seeds",
                "1",
                "--episodes",
                "1",
                "--workers",
                "1",
                "--learner",
                "episode_update_steps=5",
                "--teacher",
                "attention_span_steps=20",
                "--out",
                str(tmp_path),
            ]
        )
        == 0
    )
    run = json.loads(gzip.decompress((tmp_path / "runs" / "table1-15-seed0.json.gz").read_bytes()))
    # the table's th_a (the authors' CartPole value) with the override on top
    assert run["spec"]["learner_settings"] == [["aleatoric_threshold", 0.3], ["episode_update_steps", 5]]
    assert run["spec"]["teacher"]["attention_span_steps"] == 20
    assert run["spec"]["teacher"]["model"] == "paper"
    assert run["spec"]["profile"] == "expressive"
    assert set(run["audit"]) >= {"teacher_labels", "teacher_labels_right", "passive_labels", "teacher_dropped"}
    claims = (tmp_path / "table1-claims.md").read_text()
    assert "Claims of the paper tested on table1" in claims


def test_results_of_earlier_versions_are_read_and_not_mistaken_for_the_paper_teacher(tmp_path):
    from dataclasses import replace

    from experiments.sweep import load_finished

    stretches = _spec(episodes=1, model="stretches")
    data = run_learning(stretches).to_dict()
    del data["spec"]["teacher"]["model"], data["spec"]["profile"], data["audit"]
    old = result_path(tmp_path, stretches).with_suffix("")  # <key>.json, uncompressed
    old.parent.mkdir(parents=True)
    old.write_text(json.dumps(data))
    loaded = load_finished(tmp_path, stretches)
    assert loaded is not None and loaded.audit is None and loaded.spec == stretches
    # a file without a teacher model came from the stretch teacher: no reuse for the paper's
    assert load_finished(tmp_path, replace(stretches, teacher=replace(stretches.teacher, model="paper"))) is None


def test_stored_results_are_compressed_and_byte_stable(tmp_path):
    spec = _spec(episodes=1)
    run_sweep([spec], tmp_path / "a", workers=1, progress=False)
    run_sweep([spec], tmp_path / "b", workers=1, progress=False)
    first, second = result_path(tmp_path / "a", spec), result_path(tmp_path / "b", spec)
    assert first.suffix == ".gz" and first.read_bytes() == second.read_bytes()
    assert json.loads(gzip.decompress(first.read_bytes()))["spec"]["teacher"]["model"] == "paper"


def test_a_stored_run_with_other_settings_is_refused_not_replaced(tmp_path, monkeypatch):
    """The key is the row and seed only: a sweep with other episodes into the same folder used to
    rerun and replace the stored run."""
    run_sweep([_spec(episodes=1)], tmp_path, workers=1, progress=False)
    stored = result_path(tmp_path, _spec(episodes=1)).read_bytes()
    ran = []
    monkeypatch.setattr(sweep, "_run_in_worker", lambda spec: ran.append(spec))
    with pytest.raises(ValueError, match=r"other settings \(teacher.feedback_episodes: 1 -> 2\).*--out"):
        run_sweep([_spec(seed=1, episodes=2), _spec(episodes=2)], tmp_path, workers=1, progress=False)
    assert ran == [] and result_path(tmp_path, _spec(episodes=1)).read_bytes() == stored
    with pytest.raises(ValueError, match=r"profile: 'regularised' -> 'expressive'"):
        from dataclasses import replace

        run_sweep([replace(_spec(episodes=1), profile="expressive")], tmp_path, workers=1, progress=False)


def test_killing_a_sweep_ends_its_workers(tmp_path):
    """``pkill -f "icreate reproduce"`` reaches the sweep's process only; its workers used to run on
    as orphans for as long as their runs took."""
    import contextlib
    import os
    import signal
    import subprocess
    import sys
    import time
    from pathlib import Path

    if not any(Path("/proc/self/task").glob("*/children")):
        pytest.skip("needs Linux's /proc/<pid>/task/<tid>/children to find the sweep's workers")
    script = tmp_path / "sweep.py"
    script.write_text(
        "from experiments.run import RunSpec, task_teacher\n"
        "from experiments.sweep import run_sweep\n"
        "if __name__ == '__main__':\n"
        "    specs = [RunSpec('cartpole', 'ICREATe', s, task_teacher('cartpole', feedback_episodes=10_000), 1, (), 't')"
        " for s in range(2)]\n"
        f"    run_sweep(specs, {str(tmp_path / 'out')!r}, workers=2, progress=False)\n"
    )
    root = Path(__file__).resolve().parents[2]
    env = {**os.environ, "PYTHONPATH": f"{root}{os.pathsep}{os.environ.get('PYTHONPATH', '')}"}
    sweep_process = subprocess.Popen([sys.executable, str(script)], env=env)

    def children() -> list[int]:
        found = []
        for task in Path(f"/proc/{sweep_process.pid}/task").glob("*"):
            found += [int(pid) for pid in (task / "children").read_text().split()]
        return found

    workers: list[int] = []
    try:
        deadline = time.monotonic() + 120
        while len(children()) < 2 and time.monotonic() < deadline:
            time.sleep(0.2)
        workers = children()
        assert len(workers) >= 2, "the sweep did not start its workers"
        time.sleep(3)  # the workers are importing and running now
        sweep_process.send_signal(signal.SIGKILL)
        sweep_process.wait(10)
        deadline = time.monotonic() + 30
        alive = workers
        while alive and time.monotonic() < deadline:
            time.sleep(0.2)
            alive = [pid for pid in workers if Path(f"/proc/{pid}").exists() and "Z" not in _state(pid)]
        assert not alive, f"workers {alive} outlived their sweep"
    finally:
        if sweep_process.poll() is None:
            sweep_process.kill()
        for pid in workers:  # a failed check must not leave 10,000-episode runs behind
            with contextlib.suppress(ProcessLookupError):
                os.kill(pid, signal.SIGKILL)


def _state(pid: int) -> str:
    """The process state letter from /proc (Z: a zombie, already ended), or '' if it is gone."""
    from pathlib import Path

    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (FileNotFoundError, IndexError):
        return ""


def test_a_timed_run_teaches_for_its_clock_time_at_its_rate_and_updates_within_episodes():
    """The study's setting in a simulated run: 15 decisions per second, an update every 10 s, 40 s of teaching."""
    spec = RunSpec(
        "cartpole",
        "ICREATe",
        2,
        task_teacher("cartpole", feedback_episodes=1),
        1,
        FAST,
        "timed",
        decision_rate_hz=15.0,
        update_interval_s=10.0,
        teaching_seconds=40.0,
    )
    result = run_learning(spec)
    teaching = [e for e in result.episodes if e["teaching"]]
    assert sum(e["length"] for e in teaching) == 600  # 40 s x 15 per second, the last episode cut at the end
    assert len(teaching) > 1  # feedback_episodes=1 does not end a timed run: the teacher teaches throughout
    assert all(e["corrections"] + e["rewards"] + e["punishments"] > 0 for e in teaching[:-1])
    assert teaching[-1]["sim_seconds"] == pytest.approx(40.0)
    assert run_learning(spec) == result


def test_updates_within_an_episode_start_once_the_interval_has_passed():
    from learner import Agent
    from session import EpisodeEnvironment, EpisodeLog, SimulatedClock, SimulatedTeacher, TeachingSession
    from tasks import get_task

    task = get_task("cartpole")
    agent = Agent(task.observation_shape, task.n_actions, "PL", seed=0, episode_update_steps=2)
    config = task_teacher("cartpole", feedback_rate=1.0, correction_share=1.0, mistake_rate=0.0)
    teacher = SimulatedTeacher(config, 2, 0, oracle=task.make_oracle())  # corrects every step: it balances
    log = EpisodeLog({"run": "x"}, dataset_size=lambda: agent.dataset_size)
    session = TeachingSession(agent, teacher, log, EpisodeEnvironment(task.make_env(seed=0)))
    clock = SimulatedClock(0.1)
    try:
        session.run_episode(clock, update_interval_s=1.0, until=3.05)  # cut at 3.05 s
    finally:
        agent.close()
    assert log.rows[0]["length"] == 31
    assert session.in_episode_updates == 3  # at 1.0, 2.0 and 3.0 s (the session's start counts as an update)
    assert agent.updates == 4  # and the one at the episode's end
