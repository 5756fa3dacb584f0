"""A kill once a practice or teaching session has completed, before Continue: the resume goes on with the next phase.

The session's completion and its phase's completion are one transaction, so
the participant never teaches a finished session again (the random kill cycle
of ``test_study_kill_cycle`` found a second completed session of one condition
after a kill on the "Session complete" screen). The real app runs in a
subprocess whose recorder SIGKILLs the process right after it has closed a
session as completed.
"""

import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from app.cli import main
from data import StudyLedger, StudyStore

ROOT = Path(__file__).resolve().parents[2]

DIE_AFTER_A_COMPLETED_SESSION = textwrap.dedent("""
    import os, signal, sys

    from session.recorders import StoreRecorder

    finish = StoreRecorder.finish


    def finish_and_die(recorder, status="completed"):
        finish(recorder, status)
        if status == "completed":  # the "Session complete" card with its Continue button would come now
            os.kill(os.getpid(), signal.SIGKILL)


    StoreRecorder.finish = finish_and_die
    from app.cli import main

    sys.exit(main(sys.argv[1:]))
""")


@pytest.mark.parametrize(
    ("practice_minutes", "finished", "following"),
    [(0.05, "practice", "session-1-PL"), (0, "session-1-PL", "questionnaire-1-PL-sus")],
    ids=["practice", "teaching"],
)
def test_a_kill_after_a_completed_session_resumes_at_the_next_phase(tmp_path, practice_minutes, finished, following):
    config, store = tmp_path / "study.toml", tmp_path / "study.sqlite"
    config.write_text(
        f'[study]\ntask = "cartpole"\npractice_minutes = {practice_minutes}\nsession_minutes = 0.1\n', encoding="utf-8"
    )
    command = [sys.executable, "-c", DIE_AFTER_A_COMPLETED_SESSION, "study", "--store", str(store)]
    command += ["--config", str(config), "--participant", "P001", "--headless", "--script", "--time-scale", "6"]
    command += ["--evaluation-episodes", "1", "--evaluation-max-steps", "50", "--learner", "episode_update_steps=20"]
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    env |= {"SDL_VIDEODRIVER": "dummy", "SDL_AUDIODRIVER": "dummy", "OMP_NUM_THREADS": "1"}
    child = subprocess.run(command, cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
    assert child.returncode == -signal.SIGKILL, child.stderr
    with StudyStore.open(store, read_only=True) as reader:
        (session,) = [s for s in reader.sessions("P001") if s.phase_id == finished]
        assert session.status == "completed"
        progress = StudyLedger(reader).progress("P001")
        assert progress.current.id == following and not progress.redoing
    argv = ["study", "--store", str(store), "--resume", "P001", "--headless", "--script", "--time-scale", "6"]
    assert main([*argv, "--learner", "episode_update_steps=20", "--frame-limit", "30"]) == 0
    with StudyStore.open(store, read_only=True) as reader:
        assert [s.session_id for s in reader.sessions("P001") if s.phase_id == finished] == [session.session_id]
        assert reader.events("P001", kind="phase_redone") == ()
        (attempt,) = [a for a in reader.phase_history("P001") if a.phase_id == following]
        assert attempt.attempt == 1
        if finished.startswith("session"):  # its evaluation was under way when the kill came: recorded as not done
            (abandoned,) = reader.events("P001", kind="evaluation_abandoned")
            assert abandoned.session_id == session.session_id
            assert "program ended before the evaluation was stored" in abandoned.payload["reason"]
            assert not any(e.evaluation for e in reader.episodes(session.session_id))
