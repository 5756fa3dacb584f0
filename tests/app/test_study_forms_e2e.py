"""``icreate study`` end to end with every new form, headless, with the scripted participant.

A short study (three conditions on CartPole) with the demographics form before
the practice, a comment after each session, and the ranking and the open
question at the end; the consent and the end page come from the study's own
template files. The first run is cut inside the demographics form and resumed:
the form is asked again from its start and stored once. Then the store holds
every form as the script answered it, the ranking by condition code under the
labels the participant saw, the free text verbatim, and the hashes of the texts.
"""

import pytest

from data import StudyStore
from data.form_answers import ranking_table, text_answers_table
from study_protocol.texts import text_sha256

CONFIG = """
[study]
name = "forms-e2e"
seed = 5
task = "cartpole"
conditions = ["PL", "EQ", "EAQPR"]
practice_minutes = 0.1
session_minutes = 0.2
questionnaires = ["sus"]
forms = { before_practice = ["demographics"], after_session = ["session_comment"], end = ["ranking", "open_question"] }
"""
CONSENT = "Our own consent: {sessions} of {session_minutes} each, {questionnaires} after each ({task}).\n"
END = "All {sessions} are done. Thank you!\n"
CUT_IN_DEMOGRAPHICS = 75
"""Frames until the first run stops: inside the demographics form (after consent and instructions)."""


@pytest.fixture(scope="module")
def run(tmp_path_factory, run_study_twice):
    directory = tmp_path_factory.mktemp("forms")
    consent, end = directory / "consent.txt", directory / "end.txt"
    consent.write_text(CONSENT, encoding="utf-8")
    end.write_text(END, encoding="utf-8")
    texts = ["--consent-text", str(consent), "--text", f"end={end}"]
    first = ["--frame-limit", str(CUT_IN_DEMOGRAPHICS), *texts, "--script-seed", "3"]
    store, logs, between, _ = run_study_twice(
        directory, CONFIG, first, [*texts, "--script-seed", "4"], update_steps=20, evaluation_max_steps=100
    )
    return store, logs, between


def test_a_participant_cut_inside_a_form_resumes_at_that_form(run):
    store, logs, between = run
    assert between.current.id == "form-before_practice-demographics" and between.redoing
    assert logs[0]["forms"] == []  # nothing was submitted before the cut
    with StudyStore.open(store, read_only=True) as reader:
        demographics = [a for a in reader.phase_history("P001") if a.phase_id == between.current.id]
        assert [(a.attempt, a.status) for a in demographics] == [(1, "started"), (2, "completed")]
        forms = reader.connection.execute("SELECT COUNT(*) FROM forms WHERE instrument = 'demographics'")
        assert forms.fetchone()[0] == 1
        assert reader.participant("P001").status == "finished"


def test_every_form_is_stored_as_the_script_answered_it(run):
    store, logs, _ = run
    scripted = logs[1]["forms"]
    assert [f["instrument"] for f in scripted] == [
        "demographics",
        *["sus", "session_comment"] * 3,
        "ranking",
        "open_question",
    ]
    with StudyStore.open(store, read_only=True) as reader:
        stored: dict[int, dict] = {}
        for answer in (*reader.answers("P001"), *reader.text_answers("P001")):
            form = stored.setdefault(answer.form_id, {"instrument": answer.instrument, "answers": {}})
            if getattr(answer, "kind", None) == "ranking":
                form["answers"][answer.item] = [option for option, _ in answer.ranking]
            else:
                form["answers"][answer.item] = answer.text if hasattr(answer, "kind") else answer.value
        texts = text_answers_table(reader)
        ranking = ranking_table(reader)
    in_order = [stored[form_id] for form_id in sorted(stored)]
    assert in_order == [{"instrument": f["instrument"], "answers": f["answers"]} for f in scripted]
    comments = texts[texts["instrument"] == "session_comment"]
    assert sorted(comments["condition"]) == ["EAQPR", "EQ", "PL"]
    assert list(comments["text"]) == [f["answers"]["comment"] for f in scripted if f["instrument"] == "session_comment"]
    (wanted,) = [f["answers"]["conditions"] for f in scripted if f["instrument"] == "ranking"]
    assert list(ranking["condition"]) == wanted and list(ranking["rank"]) == [1, 2, 3]
    with StudyStore.open(store, read_only=True) as reader:
        schedule = reader.schedule("P001")
    positions = {c: p for p, c in enumerate(schedule.conditions, start=1)}
    assert all(
        label == f"Teaching session {positions[c]}"
        for c, label in zip(ranking["condition"], ranking["label"], strict=True)
    )


def test_the_study_texts_are_filled_from_the_config_and_their_hashes_stored(run):
    store, *_ = run
    with StudyStore.open(store, read_only=True) as reader:
        consent = [e.payload for e in reader.events("P001", kind="consent")]
        recorded = [e.payload for e in reader.events("P001", kind="study_texts")]
    shown = (
        "Our own consent: three teaching sessions of 0.2 minutes each, one short questionnaire after each (Cartpole).\n"
    )
    assert consent == [{"consent_sha256": text_sha256(shown), "phase_id": "consent"}]
    assert len(recorded) == 2  # one per start (the first run and the resumed one)
    for payload in recorded:
        assert payload["consent"]["template_sha256"] == text_sha256(CONSENT)
        assert payload["consent"]["sha256"] == text_sha256(shown)
        assert payload["consent"]["source"].endswith("consent.txt")
        assert payload["end"]["template_sha256"] == text_sha256(END)
        assert payload["teaching_instructions"]["source"] == "built-in"
