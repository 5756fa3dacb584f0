"""``icreate study`` end to end, headless, with the scripted participant, on a fresh store.

The first run is cut by a frame limit in the middle of the protocol (as if the
app went away); the second resumes the participant and finishes. Then the
store is checked: five teaching sessions in the allocated order, every form
answered as the script answered it and scored, feedback counts equal to what
the script pressed (a held correction once, and its repeats), passive rewards only in EAQPR, no smiley in PL, and the
resumed run continuing at the interrupted phase.
"""

from collections import Counter

import pytest

from data import StudyLedger, StudyStore
from data.exports import scores_table
from questionnaires import builtin_instrument, score

CONFIG = """
[study]
name = "e2e"
seed = 11
task = "skiing"
practice_minutes = 0.1
session_minutes = 0.3
break_minutes = 0.05
"""

FEEDBACK_KINDS = ("correction", "reward", "punishment", "hold", "unsure")


@pytest.fixture(scope="module")
def finished_study(tmp_path_factory, run_study_twice):
    """Run the protocol twice (interrupted, then resumed); the store path, both script logs, the state in between."""
    return run_study_twice(
        tmp_path_factory.mktemp("e2e"),
        CONFIG,
        ["--frame-limit", "1800", "--script-seed", "5"],
        ["--script-seed", "6"],
        update_steps=40,
        evaluation_max_steps=300,
    )


def test_the_interrupted_participant_resumes_at_the_phase_that_was_cut(finished_study):
    store, _, between, history_before = finished_study
    assert 3 < between.completed < len(between.plan) - 3, "the frame limit should cut the protocol in its middle"
    cut = between.current
    assert between.redoing  # it had been begun, so it restarts from its beginning
    with StudyStore.open(store, read_only=True) as reader:
        history = reader.phase_history("P001")
        redone = reader.events("P001", kind="phase_redone")
        cut_sessions = [s for s in reader.sessions("P001") if s.phase_id == cut.id]
        cut_steps = [len(reader.steps(s.session_id)) for s in cut_sessions]
    if cut.kind == "session":  # the interrupted session stays, with its steps; the redone one completes
        assert [(s.attempt, s.status) for s in cut_sessions] == [(1, "interrupted"), (2, "completed")]
        assert cut_steps[0] > 0
    assert history[: len(history_before)] == history_before
    resumed = history[len(history_before)]
    assert (resumed.phase_id, resumed.attempt) == (cut.id, 2)
    assert [e.payload["phase_id"] for e in redone] == [cut.id]
    done_before = {a.phase_id for a in history_before if a.status == "completed"}
    assert all(a.attempt == 1 for a in history if a.phase_id in done_before)  # nothing completed is redone


def test_five_sessions_in_the_allocated_order_then_the_end(finished_study):
    store, *_ = finished_study
    with StudyStore.open(store, read_only=True) as reader:
        schedule = reader.schedule("P001")
        teaching = [s for s in reader.sessions("P001") if s.kind == "teaching" and s.status == "completed"]
        assert [s.condition for s in teaching] == list(schedule.conditions)
        assert [s.position for s in teaching] == [1, 2, 3, 4, 5]
        assert [s.seed for s in teaching] == list(schedule.seeds)
        assert all(s.settings["agent_seed"] == s.seed for s in teaching)
        assert reader.participant("P001").status == "finished" and StudyLedger(reader).progress("P001").finished
        for session in teaching:
            episodes = reader.episodes(session.session_id)
            assert [e.evaluation for e in episodes].count(True) == 1  # the final policy, without feedback
            assert sum(e.length for e in episodes if not e.evaluation) == len(reader.steps(session.session_id))


def test_every_form_is_answered_as_the_script_answered_and_scored(finished_study):
    store, logs, *_ = finished_study
    scripted = logs[0]["forms"] + logs[1]["forms"]
    with StudyStore.open(store, read_only=True) as reader:
        answers = reader.answers("P001")
        forms: dict[int, dict] = {}
        for answer in answers:
            forms.setdefault(
                answer.form_id, {"instrument": answer.instrument, "condition": answer.condition, "answers": {}}
            )["answers"][answer.item] = answer.value
        table = scores_table(reader, kinds=("scripted",))  # a scripted participant is analysed only when asked
    stored = [forms[form_id] for form_id in sorted(forms)]
    assert [(f["instrument"], f["answers"]) for f in stored] == [(f["instrument"], f["answers"]) for f in scripted]
    assert len(stored) == 15
    assert Counter((f["condition"], f["instrument"]) for f in stored) == Counter(
        {(c, i): 1 for c in ("PL", "EQ", "AQ", "EAQ", "EAQPR") for i in ("sus", "tlx", "acceptance")}
    )
    for form in stored:
        instrument = builtin_instrument(form["instrument"])
        assert set(form["answers"]) == set(instrument.item_ids)
        score(instrument, form["answers"])  # every item answered within its scale
    rows = table[table["participant_id"] == "P001"]
    assert len(rows) == 5
    score_columns = ["sus_score", "tlx_mean", "acceptance_usefulness", "acceptance_satisfying"]
    assert not rows[score_columns].isna().any().any()


def test_feedback_counts_equal_what_the_script_pressed(finished_study):
    store, logs, *_ = finished_study
    pressed: dict[int, Counter] = {}
    for log in logs:
        for session_id, counts in log["presses"].items():
            pressed.setdefault(int(session_id), Counter()).update(counts)
    repeats = 0
    with StudyStore.open(store, read_only=True) as reader:
        teaching = [s for s in reader.sessions("P001") if s.kind == "teaching"]
        assert set(pressed) <= {s.session_id for s in teaching}
        for session in teaching:
            stored = Counter(s.feedback_kind for s in reader.steps(session.session_id) if s.feedback_kind)
            discarded = Counter(
                kind
                for e in reader.events(kind="feedback_discarded")
                if e.session_id == session.session_id
                for kind in e.payload["kinds"]
            )
            expected = Counter(pressed.get(session.session_id, Counter()))
            (closed,) = [  # a held correction key is pressed once and repeated at every decision while held
                e.payload
                for e in reader.events("P001")
                if e.session_id == session.session_id and e.kind in ("session_end", "session_interrupted")
            ]
            expected["correction"] += closed["repeats"]
            repeats += closed["repeats"]
            assert {k: stored[k] + discarded[k] for k in FEEDBACK_KINDS} == {k: expected[k] for k in FEEDBACK_KINDS}
        total = sum((pressed[s.session_id] for s in teaching if s.session_id in pressed), Counter())
        # the default (human-like) script holds its correction keys; its rare taps are tested in tests/session
        assert total["correction"] > 0 and repeats > total["correction"]


def test_passive_rewards_only_in_eaqpr_and_no_smiley_in_pl(finished_study):
    store, *_ = finished_study
    with StudyStore.open(store, read_only=True) as reader:
        ends = {e.session_id: e.payload for e in reader.events(kind="session_end")}
        for session in reader.sessions("P001"):
            if session.kind != "teaching" or session.status != "completed":
                continue
            steps = reader.steps(session.session_id)
            passive = sum(s.passive for s in steps)
            if session.condition == "EAQPR":
                assert passive > 0
            else:
                assert passive == 0, session.condition
            if session.condition == "PL":
                assert not any(s.query for s in steps)
                assert ends[session.session_id]["query_frames"] == 0
            if session.condition == "EQ":
                assert all(s.query_cause in (None, "epistemic") for s in steps)
            if session.condition == "AQ":
                assert all(s.query_cause in (None, "aleatoric") for s in steps)


def test_each_evaluation_runs_on_after_its_session_and_is_stored_once(finished_study):
    """The session closes before its evaluation ends; the end comes after the next form (or at the app's exit)."""
    store, *_ = finished_study
    with StudyStore.open(store, read_only=True) as reader:
        events = reader.events("P001")
        teaching = [s for s in reader.sessions("P001") if s.kind == "teaching" and s.status == "completed"]
    kinds = [(e.kind, e.session_id) for e in events]
    assert not [e for e in events if e.kind == "evaluation_abandoned"]
    assert sum(kind == "evaluation_wait" for kind, _ in kinds) >= 1  # stepped clock: waited for before a session
    for session in teaching:
        sid = session.session_id
        (started,) = [i for i, k in enumerate(kinds) if k == ("evaluation_started", sid)]
        (ended,) = [i for i, k in enumerate(kinds) if k == ("evaluation_end", sid)]
        (closed,) = [i for i, k in enumerate(kinds) if k == ("session_end", sid)]
        assert started < closed < ended
        between = [kind for kind, _ in kinds[closed:ended]]
        at_exit = kinds[ended + 1 : ended + 2] == [("app_exit", None)]  # the app waited for it as it closed
        assert "questionnaire_submitted" in between or "app_exit" in between or at_exit
