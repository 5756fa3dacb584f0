"""Who takes part, through the real app (headless, scripted): declining consent, pilots, kinds on resuming.

A scripted participant who selects "I do not agree" (``--script-decline-consent``)
is withdrawn with reason ``consent_declined``, sees the thank-you screen and the
app ends; nothing of the plan is done or redone. A pilot follows the protocol
numbered apart from people. A run is refused a participant of another kind.
"""

import json

import pytest

from app.cli import main
from app.errors import SetupError
from app.runner import run_study
from app.settings import AppSettings, RunSettings, ScriptSettings
from app.study import ParticipantRequest, check_request
from data import ParticipantRecord, StudyLedger, StudyStore
from study_protocol import default_config


def test_declining_consent_withdraws_the_participant_and_ends_on_a_thank_you_screen(tmp_path, capsys):
    store, log, shots = tmp_path / "study.sqlite", tmp_path / "script.json", tmp_path / "shots"
    args = ["study", "--store", str(store), "--headless", "--script", "--script-decline-consent"]
    assert main([*args, "--participant", "P001", "--script-log", str(log), "--screenshots", str(shots)]) == 0
    assert "participant P001 declined consent and is withdrawn (reason consent_declined)" in capsys.readouterr().out
    actions = [tuple(a[1:]) for a in json.loads(log.read_text())["actions"]]
    assert actions == [("summary", "click begin"), ("consent", "click decline"), ("withdrawn", "click close")]
    assert (shots / "withdrawn.png").is_file()
    with StudyStore.open(store, read_only=True) as reader:
        participant = reader.participant("P001")
        assert (participant.kind, participant.status) == ("scripted", "withdrawn")
        kinds = [e.kind for e in reader.events("P001")]
        assert kinds == ["participant_start", "study_texts", "consent_declined", "withdrawn", "app_exit"]
        assert reader.events("P001", kind="withdrawn")[0].payload == {"reason": "consent_declined"}
        assert "sha256" in json.dumps(dict(reader.events("P001", kind="consent_declined")[0].payload))
        assert [(a.phase_id, a.attempt, a.status) for a in reader.phase_history("P001")] == [("consent", 1, "started")]
        assert reader.sessions("P001") == () and reader.answers("P001") == ()
        assert StudyLedger(reader).progress("P001").withdrawn
    assert main([*args, "--resume", "P001"]) == 2  # nothing more is recorded for a withdrawn participant
    assert "the participant is withdrawn; nothing more is recorded" in capsys.readouterr().err


def test_script_decline_consent_needs_the_script(tmp_path, capsys):
    assert main(["study", "--store", str(tmp_path / "s.sqlite"), "--headless", "--script-decline-consent"]) == 2
    assert "expected --script as well" in capsys.readouterr().err
    assert main(["study", "--store", str(tmp_path / "s.sqlite"), "--headless", "--script", "--pilot"]) == 2
    assert "at most one of --pilot and --script" in capsys.readouterr().err
    assert not (tmp_path / "s.sqlite").exists()


def test_a_pilot_follows_the_protocol_numbered_apart_from_people(tmp_path):
    store = tmp_path / "study.sqlite"
    settings = AppSettings(
        run=RunSettings(clock="stepped", time_scale=6, frame_limit=200, headless=True), script=ScriptSettings()
    )
    for _ in range(2):
        run = run_study(settings, store_path=store, request=ParticipantRequest(generate=True, kind="pilot"))
        assert run.reason == "frame limit"
    with StudyStore.open(store) as opened:
        pilots = opened.participants()
        assert [(p.participant_id, p.kind, p.participant_index, p.order_id) for p in pilots] == [
            ("PILOT001", "pilot", 0, 0),
            ("PILOT002", "pilot", 1, 1),
        ]
        assert opened.phase_history("PILOT001")[0].phase_id == "consent"
        person = StudyLedger(opened).add_participant("P001")
        assert (person.participant_index, person.order_id) == (0, 0)  # the first person still gets the first order


def _record(pid, kind, status="active"):
    return ParticipantRecord(pid, kind, 1e9, participant_index=0, order_id=0, practice_seed=1, status=status)


@pytest.mark.parametrize(
    ("stored", "kind", "message"),
    [
        (_record("P001", "human"), "scripted", "cannot resume 'P001' with --script: P001 is a human participant"),
        (_record("S1", "scripted"), "human", "S1 is a scripted participant; resume with --script"),
        (_record("P001", "human"), "pilot", "with --pilot: P001 is a human participant"),
        (_record("P001", "human", "erased"), "human", "the participant is erased"),
    ],
)
def test_a_run_is_refused_a_participant_of_another_kind(tmp_path, stored, kind, message):
    with pytest.raises(SetupError, match=message):
        check_request(ParticipantRequest(resume_id=stored.participant_id, kind=kind), (stored,), tmp_path)


def test_a_pilot_may_be_resumed_without_the_pilot_flag(tmp_path):
    check_request(ParticipantRequest(resume_id="PILOT001"), (_record("PILOT001", "pilot"),), tmp_path)
    with StudyStore.create(tmp_path / "s.sqlite", default_config()) as store:
        StudyLedger(store).add_simulated_participant("sim")
        with pytest.raises(SetupError, match="no such participant"):  # runs of a simulated teacher are not resumed
            check_request(ParticipantRequest(resume_id="sim"), store.participants(), store.path)
