"""The phase plan as data and the progress state machine (begin, advance, resume, withdraw, what a phase allows)."""

from dataclasses import replace

import pytest

from study_protocol import (
    NO_FORMS,
    FormPlan,
    PhaseError,
    PhaseKind,
    Progress,
    advance,
    begin,
    default_config,
    find_phase,
    participant_schedule,
    phase_plan,
    require_begun,
    require_current,
    require_questionnaire_phase,
    require_session_phase,
    resume_point,
    start_progress,
    withdraw,
)

CONFIG = replace(default_config(), forms=NO_FORMS)
"""The paper's protocol alone (no other forms), as a configuration file written before forms existed."""
SCHEDULE = participant_schedule(CONFIG, 0)
PLAN = phase_plan(CONFIG, SCHEDULE)


def test_the_paper_plan_of_participant_0():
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
    assert PhaseKind.BREAK not in kinds and PhaseKind.FORM not in kinds


def test_the_default_plan_adds_demographics_a_comment_per_session_the_ranking_and_an_open_question():
    plan = phase_plan(default_config(), SCHEDULE)
    ids = [phase.id for phase in plan]
    assert ids[:5] == ["consent", "instructions", "form-before_practice-demographics", "practice", "session-1-PL"]
    assert ids[5:10] == [
        "questionnaire-1-PL-sus",
        "questionnaire-1-PL-tlx",
        "questionnaire-1-PL-acceptance",
        "form-1-PL-session_comment",
        "session-2-EQ",
    ]
    assert ids[-3:] == ["form-end-ranking", "form-end-open_question", "end"]
    assert len(plan) == 4 + 5 * 5 + 3
    kinds = [phase.kind for phase in plan]
    assert kinds.count(PhaseKind.QUESTIONNAIRE) == 15 and kinds.count(PhaseKind.FORM) == 1 + 5 + 2
    comment = find_phase(plan, "form-3-EAQPR-session_comment")
    assert (comment.instrument, comment.condition, comment.position) == ("session_comment", "EAQPR", 3)


def test_forms_run_at_every_position_and_a_config_without_forms_has_the_plan_of_before():
    config = replace(
        CONFIG,
        conditions=("AQ", "EQ"),
        questionnaires=("sus",),
        practice_minutes=0,
        forms=FormPlan(after_consent=("open_question",), before_practice=("demographics",), end=("ranking",)),
    )
    plan = phase_plan(config, participant_schedule(config, 0))
    assert [p.id for p in plan] == [
        "consent",
        "form-after_consent-open_question",
        "instructions",
        "form-before_practice-demographics",
        "session-1-AQ",
        "questionnaire-1-AQ-sus",
        "session-2-EQ",
        "questionnaire-2-EQ-sus",
        "form-end-ranking",
        "end",
    ]
    assert [p.kind for p in PLAN].count(PhaseKind.FORM) == 0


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
    config = replace(
        CONFIG, conditions=("AQ", "EQ"), questionnaires=("sus",), break_minutes=2, practice_minutes=0, forms=NO_FORMS
    )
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
    # one id per attempt: the current phase's attempts are counted
    twice = resume_point(PLAN, ["consent"], started=["consent", "instructions", "instructions"])
    assert (twice.current.id, twice.attempts, twice.redoing) == ("instructions", 2, True)


def test_resume_refuses_a_history_that_does_not_fit_the_plan():
    with pytest.raises(PhaseError, match="'practice' completed out of order \\(expected 'instructions'\\)"):
        resume_point(PLAN, ["consent", "practice"])
    with pytest.raises(PhaseError, match="'session-1-EQ' is not part of this participant's plan"):
        resume_point(PLAN, ["consent", "session-1-EQ"])


def test_plans_must_have_unique_phase_ids():
    with pytest.raises(PhaseError, match="expected unique phase ids"):
        start_progress(PLAN + PLAN[:1])


def test_beginning_counts_attempts_and_a_second_begin_is_a_redo():
    state = start_progress(PLAN)
    assert (state.attempts, state.redoing) == (0, False)
    once = begin(state, "consent")
    assert (once.current.id, once.attempts, once.redoing) == ("consent", 1, True)
    twice = begin(once, "consent")
    assert twice.attempts == 2 and twice.completed == 0
    after = advance(twice, "consent")
    assert (after.current.id, after.attempts, after.redoing) == ("instructions", 0, False)
    assert withdraw(twice).attempts == 0


def test_only_the_current_phase_can_be_acted_on_and_the_error_says_why():
    state = advance(begin(start_progress(PLAN), "consent"), "consent")
    with pytest.raises(PhaseError, match="^cannot begin 'practice': the current phase is 'instructions'$"):
        begin(state, "practice")
    with pytest.raises(PhaseError, match="^cannot begin 'consent': it is completed already and is never redone$"):
        begin(state, "consent")
    with pytest.raises(PhaseError, match="^phase 'session-9-PL' is not part of this participant's plan$"):
        require_current(state, "session-9-PL", "begin")
    with pytest.raises(PhaseError, match="^cannot complete 'instructions': participant 'P7' withdrew$"):
        require_current(withdraw(state), "instructions", "complete", who="participant 'P7'")
    done = resume_point(PLAN, [p.id for p in PLAN])
    with pytest.raises(PhaseError, match="^cannot begin 'end': it is completed already and is never redone$"):
        begin(done, "end")
    assert require_current(state, "instructions", "begin") == find_phase(PLAN, "instructions")


def test_a_phase_must_be_begun_before_it_is_completed_or_used():
    state = advance(begin(start_progress(PLAN), "consent"), "consent")
    with pytest.raises(
        PhaseError, match="^cannot complete 'instructions': it was not begun \\(call begin_phase first\\)$"
    ):
        require_begun(state, "instructions", "complete")
    assert require_begun(begin(state, "instructions"), "instructions", "complete").id == "instructions"


def test_sessions_run_only_in_begun_practice_and_teaching_phases():
    state = resume_point(PLAN, ["consent"], started=["consent", "instructions"])
    with pytest.raises(
        PhaseError, match="^phase 'instructions' \\(instructions\\) is not a practice or teaching session$"
    ):
        require_session_phase(state, "instructions")
    practice = resume_point(PLAN, ["consent", "instructions"])
    with pytest.raises(PhaseError, match="^cannot start a session in 'practice': it was not begun"):
        require_session_phase(practice, "practice")
    assert require_session_phase(begin(practice, "practice"), "practice").seed == SCHEDULE.practice_seed
    done = [p.id for p in PLAN[: PLAN.index(find_phase(PLAN, "session-1-PL"))]]
    session = begin(resume_point(PLAN, done), "session-1-PL")
    assert require_session_phase(session, "session-1-PL").condition == "PL"


def test_a_questionnaire_phase_takes_its_own_instrument_about_its_own_condition():
    done = [p.id for p in PLAN[: PLAN.index(find_phase(PLAN, "questionnaire-1-PL-tlx"))]]
    state = resume_point(PLAN, done)
    with pytest.raises(
        PhaseError, match="^cannot answer a questionnaire in 'questionnaire-1-PL-tlx': it was not begun"
    ):
        require_questionnaire_phase(state, "questionnaire-1-PL-tlx", "tlx")
    state = begin(state, "questionnaire-1-PL-tlx")
    with pytest.raises(PhaseError, match="^phase 'questionnaire-1-PL-tlx' does not administer 'sus'$"):
        require_questionnaire_phase(state, "questionnaire-1-PL-tlx", "sus")
    with pytest.raises(PhaseError, match="^phase 'questionnaire-1-PL-tlx' is about 'PL', not 'EQ'$"):
        require_questionnaire_phase(state, "questionnaire-1-PL-tlx", "tlx", condition="EQ")
    phase = require_questionnaire_phase(state, "questionnaire-1-PL-tlx", "tlx", condition="PL")
    assert (phase.instrument, phase.condition, phase.position) == ("tlx", "PL", 1)
    with pytest.raises(PhaseError, match="^phase 'session-1-PL' does not administer 'tlx'$"):
        require_questionnaire_phase(resume_point(PLAN, done[:-2], started=["session-1-PL"]), "session-1-PL", "tlx")
