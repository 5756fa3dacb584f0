"""A participant through the ledger and its store: phases in order, questionnaires, resuming, withdrawing."""

import pytest

import data.ledger
from data import RecordError, StudyLedger, StudyStore
from questionnaires import AnswerError, builtin_instrument, check_answers, parse_instrument
from study_protocol import PhaseError, PhaseKind


def test_a_participant_from_consent_to_the_end(store, ledger, walk_plan):
    ledger.add_participant("P001")
    assert ledger.progress("P001").current.id == "consent"
    assert walk_plan(ledger, "P001") is None
    progress = ledger.progress("P001")
    assert progress.finished and not progress.withdrawn
    assert store.participant("P001").status == "finished"
    sessions = [s for s in store.sessions("P001") if s.kind == "teaching"]
    assert [(s.condition, s.position, s.order_id) for s in sessions] == [
        ("PL", 1, 0),
        ("EQ", 2, 0),
        ("EAQPR", 3, 0),
        ("AQ", 4, 0),
        ("EAQ", 5, 0),
    ]
    schedule = ledger.schedule("P001")
    assert [s.seed for s in sessions] == [schedule.seed(s.condition) for s in sessions]
    practice = [s for s in store.sessions("P001") if s.kind == "practice"]
    assert [(p.seed, p.task) for p in practice] == [(schedule.practice_seed, "skiing")]
    forms = {(a.condition, a.instrument) for a in store.answers("P001")}
    assert len(forms) == 15
    # each questionnaire is linked to the session it judges
    by_condition = {s.condition: s.session_id for s in sessions}
    assert all(a.session_id == by_condition[a.condition] for a in store.answers("P001"))
    assert len(store.answers("P001")) == 5 * (10 + 6 + 9)


def test_phases_are_begun_and_completed_in_plan_order(store, ledger):
    ledger.add_participant("P001")
    with pytest.raises(PhaseError, match="cannot begin 'instructions': the current phase is 'consent'"):
        ledger.begin_phase("P001", "instructions")
    with pytest.raises(PhaseError, match="cannot complete 'consent': it was not begun"):
        ledger.complete_phase("P001", "consent")
    ledger.begin_phase("P001", "consent")
    ledger.complete_phase("P001", "consent")
    with pytest.raises(PhaseError, match="cannot begin 'consent': it is completed already and is never redone"):
        ledger.begin_phase("P001", "consent")
    with pytest.raises(PhaseError, match="'session-7-PL' is not part of this participant's plan"):
        ledger.begin_phase("P001", "session-7-PL")
    assert [(a.phase_id, a.attempt, a.status) for a in store.phase_history("P001")] == [("consent", 1, "completed")]


def test_resuming_restarts_the_interrupted_phase_and_records_the_redo(store, ledger, store_path, walk_plan, make_step):
    ledger.add_participant("P001")
    phase = walk_plan(ledger, "P001", until="session-2-EQ")
    assert ledger.begin_phase("P001", phase.id) == 1
    first = ledger.start_phase_session("P001", phase.id)
    store.append_steps([make_step(first, i) for i in range(5)])
    store.close()  # the app went away mid-session

    with StudyStore.open(store_path) as reopened:
        again = StudyLedger(reopened)
        progress = again.progress("P001")
        assert progress.current.id == "session-2-EQ" and progress.redoing
        assert reopened.session(first).status == "interrupted"
        assert [e.payload["reason"] for e in reopened.events(kind="session_interrupted")] == [
            "the store was not closed while the session ran"
        ]
        assert again.begin_phase("P001", phase.id) == 2
        redone = reopened.events(participant_id="P001", kind="phase_redone")
        assert [(e.payload["phase_id"], e.payload["attempt"]) for e in redone] == [("session-2-EQ", 2)]
        second = again.start_phase_session("P001", phase.id)
        assert reopened.session(second).attempt == 2
        assert reopened.session(second).seed == reopened.session(first).seed
        assert len(reopened.steps(first)) == 5  # the interrupted attempt's data stay
        reopened.end_session(second)
        after = again.complete_phase("P001", phase.id)
        assert after.current.id == "questionnaire-2-EQ-sus" and not after.redoing


def test_a_redo_within_one_run_also_closes_the_running_session(store, ledger, begin_at):
    phase = begin_at("session-1-PL")
    session_id = ledger.start_phase_session("P001", phase.id)
    assert ledger.begin_phase("P001", phase.id) == 2
    assert store.session(session_id).status == "interrupted"
    assert store.events(kind="phase_redone")[0].payload["interrupted_sessions"] == [session_id]


def test_questionnaires_are_checked_before_anything_is_stored(store, ledger, forms, begin_at):
    phase = begin_at("questionnaire-1-PL-tlx")
    before = len(store.answers())
    with pytest.raises(AnswerError, match="item 'effort': expected a multiple of 5 between 0 and 100, got 37"):
        ledger.record_questionnaire("P001", "tlx", {**forms["tlx"], "effort": 37}, phase_id=phase.id)
    with pytest.raises(AnswerError, match="item 'frustration': missing"):
        ledger.record_questionnaire(
            "P001", "tlx", {k: v for k, v in forms["tlx"].items() if k != "frustration"}, phase_id=phase.id
        )
    with pytest.raises(PhaseError, match="does not administer 'sus'"):
        ledger.record_questionnaire("P001", "sus", forms["sus"], phase_id=phase.id)
    with pytest.raises(PhaseError, match="is about 'PL', not 'EQ'"):
        ledger.record_questionnaire("P001", "tlx", forms["tlx"], phase_id=phase.id, condition="EQ")
    assert len(store.answers()) == before
    records = ledger.record_questionnaire(
        "P001", "tlx", forms["tlx"], phase_id=phase.id, wall_time=77.0, item_times={"effort": 70.0}
    )
    assert [(r.item, r.value) for r in records] == list(forms["tlx"].items())
    assert {r.condition for r in records} == {"PL"} and records[0].wall_time == 77.0
    assert [r.wall_time for r in records if r.item == "effort"] == [70.0]
    assert store.answers("P001")[-6:] == records


def test_declining_consent_ends_the_participant(store, ledger):
    ledger.add_participant("P001")
    ledger.begin_phase("P001", "consent")
    ledger.withdraw("P001", reason="declined consent")
    assert ledger.progress("P001").finished and ledger.progress("P001").withdrawn
    assert store.participant("P001").status == "withdrawn"
    assert store.events(kind="withdrawn")[0].payload == {"reason": "declined consent"}
    with pytest.raises(PhaseError, match="participant 'P001' withdrew"):
        ledger.complete_phase("P001", "consent")
    # the withdrawn participant keeps the order slot; the next one gets the next order
    assert ledger.add_participant("P002").order_id == 1


def test_a_changed_form_under_the_same_version_is_refused(store, ledger, forms, begin_at):
    phase = begin_at("questionnaire-1-PL-sus")
    sus = builtin_instrument("sus")
    edited = parse_instrument(sus.source_text.replace("frequently", "often"), "sus-1.toml")
    assert edited.items != sus.items
    ledger.record_questionnaire("P001", sus, forms["sus"], phase_id=phase.id)
    with pytest.raises(RecordError, match="a changed form needs a new version"):
        ledger.record_questionnaire("P001", edited, forms["sus"], phase_id=phase.id)
    assert store.stored_instruments().get("sus").source_text == sus.source_text


def test_a_form_whose_file_only_rewords_its_comments_is_the_same_form(store, ledger, forms, begin_at):
    """A store that administered sus-1 goes on taking sus-1 after the file's comment lines change;
    it keeps the text it saved first."""
    phase = begin_at("questionnaire-1-PL-sus")
    sus = builtin_instrument("sus")
    recommented = parse_instrument("# an older comment line\n" + sus.source_text, "sus-1.toml")
    assert recommented.source_text != sus.source_text and recommented == sus
    ledger.record_questionnaire("P001", recommented, forms["sus"], phase_id=phase.id)
    ledger.record_questionnaire("P001", sus, forms["sus"], condition="PL")
    assert store.stored_instruments().get("sus").source_text == recommented.source_text
    assert len(store.answers("P001")) == 2 * len(forms["sus"])


def test_phase_kinds_decide_what_a_session_is(ledger, walk_plan):
    ledger.add_participant("P001")
    phase = walk_plan(ledger, "P001", until="instructions")
    assert phase.kind is PhaseKind.INSTRUCTIONS
    ledger.begin_phase("P001", phase.id)
    with pytest.raises(PhaseError, match=r"'instructions' \(instructions\) is not a practice or teaching session"):
        ledger.start_phase_session("P001", phase.id)


def test_the_ledger_returns_the_progress_it_records(ledger, walk_plan):
    ledger.add_participant("P001")
    walk_plan(ledger, "P001", until="practice")
    ledger.begin_phase("P001", "practice")
    after = ledger.complete_phase("P001", "practice")
    assert after == ledger.progress("P001") and after.current.id == "session-1-PL"
    withdrawn = ledger.withdraw("P001", reason="left")
    assert withdrawn == ledger.progress("P001") and withdrawn.withdrawn and withdrawn.finished


def test_the_next_schedule_is_the_one_a_new_participant_gets(ledger):
    ledger.add_participant("P001")
    upcoming = ledger.next_schedule()
    ledger.add_participant("P002")
    assert ledger.schedule("P002") == upcoming and upcoming.participant_index == 1


def test_checked_answers_are_trusted_and_not_checked_again(store, ledger, forms, monkeypatch, begin_at):
    phase = begin_at("questionnaire-1-PL-sus")
    sus = builtin_instrument("sus")
    checked = check_answers(sus, forms["sus"])
    with pytest.raises(RecordError, match="expected answers to sus-1, got answers checked against tlx-1"):
        ledger.record_questionnaire("P001", sus, check_answers(builtin_instrument("tlx"), forms["tlx"]))

    def no_second_check(*args):
        raise AssertionError("checked answers were checked again")

    monkeypatch.setattr(data.ledger, "check_answers", no_second_check)
    records = ledger.record_questionnaire("P001", sus, checked, phase_id=phase.id)
    assert [(r.item, r.value) for r in records] == list(forms["sus"].items())
    with pytest.raises(RecordError, match="append_form: expected questionnaires.CheckedAnswers"):
        store.append_form(dict(forms["sus"]), participant_id="P001")
