"""Long runs (``pytest -m slow``): the paper's full protocol time-scaled, and a crash in the middle of a session."""

import os
import signal
import subprocess
import sys
import time

import pytest

from app.cli import main
from data import StudyStore

pytestmark = pytest.mark.slow


def test_the_full_protocol_of_the_paper_at_sixty_times_speed(tmp_path):
    """Five minutes of practice, five ten-minute sessions, fifteen questionnaires and the other forms: the default study."""
    store = tmp_path / "study.sqlite"
    start = time.monotonic()
    assert (
        main(
            [
                "study",
                "--store",
                str(store),
                "--participant",
                "P001",
                "--headless",
                "--script",
                "--time-scale",
                "60",
                "--learner",
                "episode_update_steps=50",
            ]
        )
        == 0
    )
    elapsed = time.monotonic() - start
    with StudyStore.open(store, read_only=True) as reader:
        teaching = [s for s in reader.sessions("P001") if s.kind == "teaching"]
        assert [s.status for s in teaching] == ["completed"] * 5
        for session in teaching:
            steps = reader.steps(session.session_id)
            assert steps[-1].monotonic_time == pytest.approx(600.0, abs=0.2)  # ten minutes of session time
        rows = reader.connection.execute(
            "SELECT instrument, COUNT(*) FROM forms WHERE participant_id = 'P001' GROUP BY instrument"
        )
        assert dict(rows.fetchall()) == {  # the three questionnaires after each session, and the other forms
            "sus": 5,
            "tlx": 5,
            "acceptance": 5,
            "demographics": 1,
            "session_comment": 5,
            "ranking": 1,
            "open_question": 1,
        }
        assert reader.participant("P001").status == "finished"
    assert elapsed < 600, f"the time-scaled protocol took {elapsed:.0f} s"


def test_a_killed_app_loses_nothing_and_the_participant_resumes_the_session(tmp_path):
    config = tmp_path / "study.toml"
    config.write_text('[study]\ntask = "skiing"\npractice_minutes = 0\nsession_minutes = 2\n', encoding="utf-8")
    store = tmp_path / "study.sqlite"
    command = [
        sys.executable,
        "-m",
        "app.cli",
        "study",
        "--store",
        str(store),
        "--config",
        str(config),
        "--participant",
        "P001",
        "--headless",
        "--script",
        "--time-scale",
        "3",
    ]
    env = {**os.environ, "SDL_VIDEODRIVER": "dummy", "SDL_AUDIODRIVER": "dummy", "OMP_NUM_THREADS": "1"}
    process = subprocess.Popen(command, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 120
        steps = 0
        while steps < 100:
            assert process.poll() is None, "the app ended before it could be killed"
            assert time.monotonic() < deadline, "the session did not start"
            time.sleep(0.3)
            if store.exists():
                with StudyStore.open(store, read_only=True) as reader:
                    teaching = [s for s in reader.sessions() if s.kind == "teaching"]
                    steps = len(reader.steps(teaching[0].session_id)) if teaching else 0
        process.send_signal(signal.SIGKILL)
        process.wait(timeout=30)
    finally:
        if process.poll() is None:
            process.kill()
    with StudyStore.open(store, read_only=True) as reader:
        kept = len(reader.steps(teaching[0].session_id))
        assert kept >= steps
    assert (
        main(
            [
                "study",
                "--store",
                str(store),
                "--resume",
                "P001",
                "--headless",
                "--script",
                "--time-scale",
                "3",
                "--frame-limit",
                "400",
            ]
        )
        == 0
    )
    with StudyStore.open(store, read_only=True) as reader:
        sessions = [s for s in reader.sessions("P001") if s.kind == "teaching"]
        assert [(s.phase_id, s.attempt) for s in sessions[:2]] == [("session-1-PL", 1), ("session-1-PL", 2)]
        assert sessions[0].status == "interrupted"
        assert len(reader.steps(sessions[0].session_id)) == kept
        recovered = reader.events(kind="session_interrupted")
        assert recovered[0].session_id == sessions[0].session_id
        assert "not closed" in recovered[0].payload["reason"]
        assert [e.payload["phase_id"] for e in reader.events("P001", kind="phase_redone")] == ["session-1-PL"]
