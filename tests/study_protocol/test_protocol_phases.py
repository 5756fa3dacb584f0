"""The phase plan as data and the progress state machine (advance, resume, withdraw)."""

from dataclasses import replace

import pytest

from study_protocol import (
    PhaseError,
    PhaseKind,
    Progress,
    advance,
    default_config,
    find_phase,
    participant_schedule,
    phase_plan,
    resume_point,
    start_progress,
    withdraw,
)

CONFIG = default_config()
SCHEDULE = participant_schedule(CONFIG, 0)
PLAN = phase_plan(CONFIG, SCHEDULE)


def test_the_default_plan_of_participant_0():
    ids = [phase.id for phase in PLAN]
    assert ids[:4] == ["consent", "instructions", "practice", "session-1-PL"]
    assert ids[4:8] == [
        "questionnaire-1-PL-sus",
        "questionnaire-1-PL-tlx",
        "questionnaire-1-PL-acceptance",
        "session-2-EQ",
    ]
    assert ids[-1] == "end"
    assert len(PLAN) == 3 + 5 * 4 + 1
    kinds = [phase.kind for phase in PLAN]
    assert kinds.count(PhaseKind.SESSION) == 5 and kinds.count(PhaseKind.QUESTIONNAIRE) == 15
    assert PhaseKind.BREAK not in kinds


def test_sessions_carry_condition_position_minutes_and_seed():
    session = find_phase(PLAN, "session-3-EAQPR")
    assert (session.condition, session.position, session.minutes) == ("EAQPR", 3, 10.0)
    assert session.seed == SCHEDULE.seed("EAQPR")
    assert find_phase(PLAN, "practice").minutes == 5.0
    assert find_phase(PLAN, "practice").seed == SCHEDULE.practice_seed
    questionnaire = find_phase(PLAN, "questionnaire-3-EAQPR-tlx")
    assert (questionnaire.instrument, questionnaire.condition, questionnaire.position) == ("tlx", "EAQPR", 3)
    with pytest.raises(PhaseError, match="'session-9-PL' is not part of this participant's plan"):
        find_phase(PLAN, "session-9-PL")


def test_breaks_sit_between_conditions_and_practice_can_be_dropped():
    config = replace(CONFIG, conditions=("AQ", "EQ"), questionnaires=("sus",), break_minutes=2, practice_minutes=0)
    plan = phase_plan(config, participant_schedule(config, 1))
    assert [p.id for p in plan] == [
        "consent",
        "instructions",
        "session-1-EQ",
        "questionnaire-1-EQ-sus",
        "break-1",
        "session-2-AQ",
        "questionnaire-2-AQ-sus",
        "end",
    ]
    assert plan[4].minutes == 2.0


def test_advancing_through_the_whole_plan():
    state = start_progress(PLAN)
    assert state.current.kind is PhaseKind.CONSENT
    for phase in PLAN:
        assert state.current == phase
        state = advance(state, phase.id)
    assert state.finished and state.current is None
    with pytest.raises(PhaseError, match="the participant finished the plan"):
        advance(state, "end")


def test_phases_complete_in_order_and_a_completed_one_is_never_redone():
    state = advance(start_progress(PLAN), "consent")
    with pytest.raises(PhaseError, match="expected the current phase 'instructions' to be completed, got 'practice'"):
        advance(state, "practice")
    with pytest.raises(PhaseError, match="'consent' is completed already; it is never redone"):
        advance(state, "consent")
    assert state.current.id == "instructions"


def test_declining_consent_ends_the_plan():
    state = withdraw(start_progress(PLAN))
    assert state.withdrawn and state.finished
    with pytest.raises(PhaseError, match="the participant withdrew"):
        advance(state, "consent")


def test_resume_continues_at_the_start_of_the_interrupted_phase_and_flags_the_redo():
    done = ["consent", "instructions", "practice", "session-1-PL", "questionnaire-1-PL-sus"]
    state = resume_point(PLAN, done, started=set(done) | {"questionnaire-1-PL-tlx"})
    assert state.current.id == "questionnaire-1-PL-tlx"
    assert state.redoing and state.completed == 5
    assert advance(state, "questionnaire-1-PL-tlx").redoing is False
    # the next phase had not been started: a plain continuation
    clean = resume_point(PLAN, done, started=set(done))
    assert clean.current.id == "questionnaire-1-PL-tlx" and not clean.redoing
    assert resume_point(PLAN, []) == Progress(PLAN)
    assert resume_point(PLAN, [p.id for p in PLAN]).finished
    assert resume_point(PLAN, ["consent"], withdrawn=True).finished


def test_resume_refuses_a_history_that_does_not_fit_the_plan():
    with pytest.raises(PhaseError, match="'practice' completed out of order \\(expected 'instructions'\\)"):
        resume_point(PLAN, ["consent", "practice"])
    with pytest.raises(PhaseError, match="'session-1-EQ' is not part of this participant's plan"):
        resume_point(PLAN, ["consent", "session-1-EQ"])


def test_plans_must_have_unique_phase_ids():
    with pytest.raises(PhaseError, match="expected unique phase ids"):
        start_progress(PLAN + PLAN[:1])
