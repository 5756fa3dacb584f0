"""The app when the store or a file fails: one clear line and exit status 2, what was stored kept, a way on.

Also the study flow's submit: a form is stored with its phase's completion, so a
kill between a submit and the next screen never asks the same form again.
"""

import shutil

import pytest

import data.store.connection
from app.cli import main
from app.scenes.base import Outcome
from app.settings import AppSettings, KeyBindings
from app.study import ParticipantRequest, StudyFlow
from data import StudyLedger, StudyStore
from study_protocol import PhaseKind

SUS = "questionnaire-1-PL-sus"
SUS_ANSWERS = {f"q{i}": 3 for i in range(1, 11)}
RUN = ["--headless", "--script", "--time-scale", "6"]


def walk_to(ledger, participant_id, until):
    while (phase := ledger.progress(participant_id).current).id != until:
        ledger.begin_phase(participant_id, phase.id)
        if phase.kind in (PhaseKind.SESSION, PhaseKind.PRACTICE):
            ledger.store.end_session(ledger.start_phase_session(participant_id, phase.id))
        if phase.kind is PhaseKind.QUESTIONNAIRE:
            ledger.record_questionnaire(participant_id, phase.instrument, SUS_ANSWERS, phase_id=phase.id)
        ledger.complete_phase(participant_id, phase.id)


def one_line(text):
    lines = text.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in text, text
    return lines[0]


class Killed(BaseException):
    """A kill arriving at that moment (what SIGKILL would leave is what a rolled-back transaction leaves)."""


@pytest.mark.parametrize("killed", ["before the next screen", "while the submit is stored"])
def test_a_kill_at_a_submit_never_asks_the_same_form_again(
    line_store, line_task, fonts, wall_clock, monkeypatch, killed
):
    ledger = StudyLedger(line_store)
    ledger.add_participant("T1")
    walk_to(ledger, "T1", SUS)
    parts = {"size": (1280, 720), "fonts": fonts, "keys": KeyBindings()}
    request = ParticipantRequest(resume_id="T1")
    flow = StudyFlow(
        line_store, line_task, AppSettings(), parts, request, wall_time=wall_clock, config=line_store.config
    )
    flow.participant_id = "T1"
    scene = flow._phase_scene()  # begins the questionnaire phase, as the app does
    scene.enter()
    scene.finish(Outcome.DONE, answers=SUS_ANSWERS, item_times={"q1": wall_clock()}, changes=0)

    def kill(*args, **kwargs):
        raise Killed

    target = "begin_phase" if killed == "before the next screen" else "complete_phase"
    monkeypatch.setattr(flow.ledger, target, kill)
    with pytest.raises(Killed):
        flow.next_scene(scene)
    forms = [a.form_id for a in line_store.answers("T1") if a.phase_id == SUS]
    progress = StudyLedger(line_store).progress("T1")
    if killed == "before the next screen":  # the form and the completion were stored together
        assert len(set(forms)) == 1 and progress.current.id != SUS
    else:  # neither was: the form is asked again (and nothing of it is stored twice)
        assert forms == [] and progress.current.id == SUS and progress.redoing


def test_a_missing_consent_text_is_one_line(tmp_path, capsys):
    missing = tmp_path / "consent.txt"
    assert main(["study", "--store", str(tmp_path / "s.sqlite"), "--consent-text", str(missing)]) == 2
    assert one_line(capsys.readouterr().err) == (
        f"icreate study: error: --consent-text: there is no file {missing}; give the path of a text file"
    )
    assert not (tmp_path / "s.sqlite").exists()  # refused before anything was created


def test_a_read_only_store_is_one_line(tmp_path, monkeypatch, capsys):
    store_path = tmp_path / "study.sqlite"
    assert main(["study", "--store", str(store_path), "--frame-limit", "1"]) == 0
    capsys.readouterr()
    real_connect = data.store.connection._connect  # SQLite opens a file it may not write read-only (as for chmod 444)
    monkeypatch.setattr(data.store.connection, "_connect", lambda p, mode, **kw: real_connect(p, "ro", **kw))
    assert main(["study", "--store", str(store_path), "--frame-limit", "1"]) == 2
    line = one_line(capsys.readouterr().err)
    assert f"{store_path} cannot be written: the file or its folder is read-only" in line
    assert "everything stored before is safe" in line


def test_a_full_disk_stops_the_session_keeps_what_was_stored_and_the_copy_resumes(tmp_path, monkeypatch, capsys):
    store_path = tmp_path / "study.sqlite"
    assert main(["study", "--store", str(store_path), "--frame-limit", "1"]) == 0  # the study's store exists
    real_configure = data.store.connection._configure_writer

    def small_disk(connection, path):  # SQLite's own "database or disk is full", a few pages from now
        real_configure(connection, path)
        pages = connection.execute("PRAGMA page_count").fetchone()[0]
        connection.execute(f"PRAGMA max_page_count = {pages + 12}")

    monkeypatch.setattr(data.store.connection, "_configure_writer", small_disk)
    assert main(["study", "--store", str(store_path), "--participant", "P001", *RUN, "--frame-limit", "3000"]) == 2
    line = one_line(capsys.readouterr().err)
    assert f"icreate study: error: the disk holding {store_path} is full" in line
    assert f"copy {store_path} and {store_path}-wal (if there is one) to a disk with room" in line
    assert line.endswith(f"then: icreate study --store {store_path} (or the copy) --resume P001")
    monkeypatch.undo()

    copy = tmp_path / "other-disk" / "study.sqlite"
    copy.parent.mkdir()
    for suffix in ("", "-wal"):
        if (tmp_path / f"study.sqlite{suffix}").exists():
            shutil.copy2(tmp_path / f"study.sqlite{suffix}", copy.parent / f"study.sqlite{suffix}")
    with StudyStore.open(copy, read_only=True) as reader:
        (cut,) = reader.sessions("P001")
        assert cut.status == "running" and len(reader.steps(cut.session_id)) > 0  # stored as far as it went
    assert main(["study", "--store", str(copy), "--resume", "P001", *RUN, "--frame-limit", "40"]) == 0
    with StudyStore.open(copy, read_only=True) as reader:
        assert reader.session(cut.session_id).status == "interrupted"
        assert [a.phase_id for a in reader.phase_history("P001")].count(cut.phase_id) == 2  # redone
        assert reader.connection.execute("PRAGMA integrity_check").fetchone() == ("ok",)


def test_a_file_the_system_refuses_is_one_line(tmp_path, capsys):
    log = tmp_path / "no" / "such" / "folder" / "script.json"
    argv = ["study", "--store", str(tmp_path / "s.sqlite"), *RUN, "--frame-limit", "2", "--script-log", str(log)]
    assert main(argv) == 2
    assert one_line(capsys.readouterr().err) == (
        f"icreate study: error: No such file or directory: {log} (check the path)"
    )
