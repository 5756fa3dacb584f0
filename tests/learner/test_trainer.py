"""The trainer process: the same update as in a thread, its faults, and no trainer outliving its app."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from learner import Agent, Correction
from learner.trainer import ProcessUpdates

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]


@pytest.fixture
def doubles(monkeypatch):
    monkeypatch.syspath_prepend(str(HERE))
    import trainer_doubles

    return trainer_doubles


@pytest.fixture
def updates():
    made = []

    def make(**kwargs):
        made.append(ProcessUpdates(**kwargs))
        return made[-1]

    yield make
    for one in made:
        one.close()


def _teach(agent: Agent) -> tuple[list, bytes]:
    """Three episodes of seeded steps with corrections, each ended by a background update waited for."""
    rng = np.random.default_rng(0)
    steps = []
    for episode in range(3):
        for t in range(40):
            feedback = [Correction(t % 2)] if t % 3 == 0 else []
            result = agent.step(rng.normal(size=4).astype(np.float32), feedback, now=episode * 10 + t * 0.1)
            steps.append((result.action, result.epistemic_uncertainty, result.aleatoric_uncertainty))
        agent.end_episode(background=True)
        assert agent.wait(60)
    state = agent.to_bytes()
    agent.close()
    return steps, state


def test_an_update_in_the_trainer_process_gives_what_it_gives_in_a_thread():
    in_thread = _teach(Agent((4,), 2, "ICREATe", seed=3, episode_update_steps=50))
    agent = Agent((4,), 2, "ICREATe", seed=3, episode_update_steps=50)
    agent.use_trainer_process()
    assert agent.take_trainer_fault() is None
    assert _teach(agent) == in_thread


def test_a_result_comes_back_once_and_an_error_of_the_update_is_raised(updates, doubles):
    trainer = updates()
    trainer.start(doubles.echo, (), {"a": 1})
    trainer.wait(60)
    assert trainer.collect() == {"a": 1} and trainer.collect() is None and not trainer.started
    trainer.start(doubles.failing, (), "bad labels")
    trainer.wait(60)
    with pytest.raises(ValueError, match="bad labels"):
        trainer.collect()
    assert trainer.take_fault() is None


def test_a_trainer_that_dies_costs_one_update_and_the_next_starts_a_new_one(updates, doubles):
    trainer = updates()
    trainer.prepare()
    first = trainer.pid
    trainer.start(doubles.dying, (), 3)
    trainer.wait(60)
    assert trainer.collect() is None and not trainer.started
    assert trainer.take_fault() == "the trainer process ended during an update (exit code 3)"
    assert trainer.take_fault() is None and trainer.faults == 1
    trainer.start(doubles.echo, (), 7)
    trainer.wait(60)
    assert trainer.collect() == 7 and trainer.pid != first


def test_a_trainer_that_does_not_answer_in_time_is_ended(updates, doubles):
    trainer = updates(hang_after_s=0.5)
    trainer.prepare()
    hung = trainer.pid
    trainer.start(doubles.sleepy, (), 30.0)
    trainer.wait(20)
    assert not trainer.training and trainer.collect() is None
    assert trainer.take_fault() == "the trainer process did not finish an update within 0.5 s"
    assert not _running(hung)


def test_cancel_abandons_the_update_under_way(updates, doubles):
    trainer = updates()
    trainer.start(doubles.sleepy, (), 30.0)
    time.sleep(0.2)
    trainer.cancel()
    trainer.wait(20)
    assert trainer.collect() is None and trainer.take_fault() is None and trainer.stop()


def _running(pid: int) -> bool:
    """The process exists and is not a zombie waiting to be reaped."""
    try:
        status = Path(f"/proc/{pid}/status").read_text()
    except (FileNotFoundError, ProcessLookupError):
        return False
    return "\nState:\tZ" not in status


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads the process table in /proc")
def test_a_sigkill_of_the_app_leaves_no_trainer_process():
    code = (
        "import sys, time\n"
        "from learner.trainer import ProcessUpdates\n"
        "if __name__ == '__main__':\n"
        "    trainer = ProcessUpdates(); trainer.prepare(); print(trainer.pid, flush=True); time.sleep(120)\n"
    )
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    app = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True, env=env, cwd=ROOT)
    try:
        trainer_pid = int(app.stdout.readline())
        assert _running(trainer_pid)
        os.kill(app.pid, signal.SIGKILL)
        app.wait(10)
        deadline = time.monotonic() + 20
        while _running(trainer_pid) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert not _running(trainer_pid)
    finally:
        app.kill()
        app.wait(10)
