"""The pace of stored sessions: frame timing and trainer faults read back, and the sessions flagged for the experimenter."""

from app.cli import main
from data import EventRecord, SessionRecord, StudyLedger, StudyStore
from data.timing import flagged_sessions, format_flagged, session_timings
from study_protocol import default_config


def timing(frames, missed, longest, within, rate=14.9):
    return {
        "frames": frames,
        "missed_deadlines": missed,
        "missed_share": missed / frames,
        "longest_frame_s": longest,
        "within_budget": within,
        "learner_wait_s": 1.5,
        "decisions": 100,
        "decision_rate_hz": rate,
        "planned_decision_rate_hz": 15.0,
    }


def a_study(path):
    """P001 with three teaching sessions: one paced, one late, one whose trainer failed once."""
    with StudyStore.create(path, default_config()) as store:
        StudyLedger(store).add_participant("P001")
        ids = [
            store.start_session(SessionRecord("P001", "teaching", "skiing", 1.0 + i, condition=c))
            for i, c in enumerate(("PL", "EQ", "AQ"))
        ]
        store.log_event(EventRecord("frame_timing", 2.0, "P001", ids[0], payload=timing(36_000, 10, 0.04, True)))
        store.log_event(EventRecord("frame_timing", 3.0, "P001", ids[1], payload=timing(36_000, 1476, 0.35, False)))
        store.log_event(EventRecord("trainer_fault", 3.5, "P001", ids[2], payload={"what": "ended"}))
        store.log_event(EventRecord("frame_timing", 4.0, "P001", ids[2], payload=timing(36_000, 0, 0.02, True)))
    return ids


def test_each_session_has_its_timing_and_the_late_and_faulty_ones_are_flagged(tmp_path):
    ids = a_study(tmp_path / "s.sqlite")
    with StudyStore.open(tmp_path / "s.sqlite", read_only=True) as store:
        timings = session_timings(store)
        flagged = flagged_sessions(store)
    assert [t.session_id for t in timings] == ids and [t.condition for t in timings] == ["PL", "EQ", "AQ"]
    assert [t.session_id for t in flagged] == ids[1:] and flagged[1].trainer_faults == 1
    assert flagged[0].describe() == (
        f"P001 session {ids[1]} (EQ): 4.10% of 36,000 frames late, longest 0.350 s, waited 1.5 s for the learner, "
        "14.9 of 15 decisions/s"
    )
    assert format_flagged(()) == "" and format_flagged(flagged).count("\n") == 2


def test_the_participants_list_names_the_flagged_sessions(tmp_path, capsys):
    ids = a_study(tmp_path / "s.sqlite")
    assert main(["participants", str(tmp_path / "s.sqlite")]) == 0
    out = capsys.readouterr().out
    assert "sessions outside the frame budget or with trainer faults" in out
    assert f"P001 session {ids[1]} (EQ): 4.10%" in out and "1 trainer fault(s)" in out
    assert f"session {ids[0]} " not in out
