"""The study's other forms in the store: free text and rankings in ``text_answers``, choices in ``answers``.

Each form is a phase of the plan stored through the ledger as the questionnaires
are; a kill after a submit keeps it; a store made before free text existed gets
its table when opened for writing.
"""

import json
import sqlite3
from dataclasses import replace

import pytest

from data import StudyLedger, StudyStore, TextAnswerRecord
from data.exports import scores_table
from data.form_answers import choice_answers_table, ranking_table, text_answers_table
from questionnaires import RankOption, builtin_instrument, with_ranking_options
from study_protocol import NO_FORMS, PhaseKind, default_config

DEMOGRAPHICS = {"age_band": 3, "gender": "Frau / woman", "video_games": 5, "robot_experience": 2, "ai_experience": 1}
SCALES = {
    "sus": [3] * 10,
    "tlx": [50] * 6,
    "acceptance": [3] * 9,
}


def labels_of(plan):
    return tuple(RankOption(p.condition, f"Teaching session {p.position}") for p in plan if p.kind is PhaseKind.SESSION)


def answer(ledger, pid, phase, comment="", ranked=None):
    """The answers a participant gives to the form of ``phase``; the instrument (with its options filled in)."""
    if phase.instrument == "demographics":
        return builtin_instrument("demographics"), DEMOGRAPHICS
    if phase.instrument == "session_comment":
        return builtin_instrument("session_comment"), {"comment": comment}
    if phase.instrument == "ranking":
        form = with_ranking_options(builtin_instrument("ranking"), labels_of(ledger.plan(pid)))
        return form, {"conditions": ranked}
    if phase.instrument == "open_question":
        return builtin_instrument("open_question"), {"remarks": ""}
    form = builtin_instrument(phase.instrument)
    return form, dict(zip(form.item_ids, SCALES[phase.instrument], strict=True))


def walk_all(ledger, pid, ranked, comments, stop_at=None):
    while (phase := ledger.progress(pid).current) is not None and phase.id != stop_at:
        ledger.begin_phase(pid, phase.id)
        if phase.kind in (PhaseKind.SESSION, PhaseKind.PRACTICE):
            ledger.store.end_session(ledger.start_phase_session(pid, phase.id))
        elif phase.kind in (PhaseKind.QUESTIONNAIRE, PhaseKind.FORM):
            form, values = answer(ledger, pid, phase, comments.get(phase.condition, ""), ranked)
            with ledger.store.atomic("a form"):
                ledger.record_questionnaire(pid, form, values, phase_id=phase.id)
                ledger.complete_phase(pid, phase.id)
            continue
        ledger.complete_phase(pid, phase.id)


@pytest.fixture
def study(tmp_path):
    path = tmp_path / "forms.sqlite"
    with StudyStore.create(path, default_config()) as store:
        ledger = StudyLedger(store)
        ledger.add_participant("P001")  # order 0: PL, EQ, EAQPR, AQ, EAQ
        comments = {"EQ": "It kept asking.\nThen it got better.", "AQ": "‘smiley’ 😀 was helpful"}
        walk_all(ledger, "P001", ["EAQPR", "EQ", "PL", "EAQ", "AQ"], comments)
        yield store


@pytest.fixture
def begin_form(tmp_path):
    """``begin_form(phase_id)``: a new store of the default protocol with P001 walked up to its form phase
    ``phase_id`` and that phase begun; the store's ledger (the store is closed after the test)."""
    stores = []

    def begin(phase_id):
        stores.append(StudyStore.create(tmp_path / "s.sqlite", default_config()))
        ledger = StudyLedger(stores[-1])
        ledger.add_participant("P001")
        walk_all(ledger, "P001", None, {}, stop_at=phase_id)
        ledger.begin_phase("P001", phase_id)
        return ledger

    yield begin
    for store in stores:
        store.close()


def test_every_form_runs_and_free_text_is_kept_verbatim_empty_or_declined(study):
    texts = study.text_answers("P001")
    comments = {t.condition: t.text for t in texts if t.instrument == "session_comment"}
    assert comments == {
        "PL": "",
        "EQ": "It kept asking.\nThen it got better.",
        "EAQPR": "",
        "AQ": "‘smiley’ 😀 was helpful",
        "EAQ": "",
    }
    gender = next(t for t in texts if t.item == "gender")
    assert isinstance(gender, TextAnswerRecord) and gender.kind == "free_text" and gender.text == "Frau / woman"
    assert gender.phase_id == "form-before_practice-demographics" and gender.condition is None
    ints = {a.item: a.value for a in study.answers("P001") if a.instrument == "demographics"}
    assert ints == {k: v for k, v in DEMOGRAPHICS.items() if k != "gender"}
    table = text_answers_table(study)
    assert list(table[table["item"] == "remarks"]["text"]) == [""]
    assert not table["declined"].any()


def test_the_ranking_is_stored_as_condition_codes_with_the_labels_shown_in_rank_order(study):
    (ranking,) = [t for t in study.text_answers("P001") if t.kind == "ranking"]
    assert ranking.ranking == (
        ("EAQPR", "Teaching session 3"),
        ("EQ", "Teaching session 2"),
        ("PL", "Teaching session 1"),
        ("EAQ", "Teaching session 5"),
        ("AQ", "Teaching session 4"),
    )
    raw = study.connection.execute("SELECT text FROM text_answers WHERE kind = 'ranking'").fetchone()[0]
    assert json.loads(raw)[0] == {"option": "EAQPR", "label": "Teaching session 3"}
    table = ranking_table(study)
    assert list(zip(table["condition"], table["rank"], strict=True)) == [
        ("EAQPR", 1),
        ("EQ", 2),
        ("PL", 3),
        ("EAQ", 4),
        ("AQ", 5),
    ]
    assert table["latest"].all() and set(table["participant_id"]) == {"P001"}


def test_choices_carry_their_labels_and_unscored_forms_leave_the_scores_as_they_were(study):
    choices = choice_answers_table(study)
    assert dict(zip(choices["item"], choices["label"], strict=True)) == {
        "age_band": "35-44",
        "video_games": "Daily",
        "robot_experience": "A little",
        "ai_experience": "None",
    }
    scores = scores_table(study)
    assert len(scores) == 5 and scores["sus_score"].eq(50).all()
    assert not any(column.startswith(("demographics", "session_comment", "ranking")) for column in scores.columns)


def test_declining_to_give_a_gender_is_stored_as_null(begin_form):
    ledger = begin_form("form-before_practice-demographics")
    store = ledger.store
    ledger.record_questionnaire(
        "P001", "demographics", {**DEMOGRAPHICS, "gender": None}, phase_id="form-before_practice-demographics"
    )
    row = store.connection.execute("SELECT kind, text FROM text_answers").fetchone()
    assert row == ("free_text", None)
    assert text_answers_table(store)["declined"].tolist() == [True]


def test_a_resumed_participant_continues_at_the_form_after_the_last_one_submitted(tmp_path):
    path = tmp_path / "s.sqlite"
    with StudyStore.create(path, default_config()) as store:
        ledger = StudyLedger(store)
        ledger.add_participant("P001")
        walk_all(ledger, "P001", None, {}, stop_at="form-end-ranking")
    with StudyStore.open(path) as store:  # as after a kill: the ranking is next, nothing before is asked again
        ledger = StudyLedger(store)
        assert ledger.progress("P001").current.id == "form-end-ranking"
        walk_all(ledger, "P001", ["PL", "EQ", "EAQPR", "AQ", "EAQ"], {})
        assert store.participant("P001").status == "finished"
        forms = store.connection.execute("SELECT instrument, COUNT(*) FROM forms GROUP BY instrument").fetchall()
        assert dict(forms) == {
            "acceptance": 5,
            "demographics": 1,
            "open_question": 1,
            "ranking": 1,
            "session_comment": 5,
            "sus": 5,
            "tlx": 5,
        }


def test_a_ranking_with_its_options_not_filled_in_is_refused_and_nothing_is_stored(begin_form):
    ledger = begin_form("form-end-ranking")
    store = ledger.store
    count = store.connection.execute("SELECT COUNT(*) FROM forms").fetchone()[0]
    with pytest.raises(ValueError, match="options are filled in first"):
        ledger.record_questionnaire("P001", "ranking", {"conditions": ["PL", "EQ"]}, phase_id="form-end-ranking")
    assert store.connection.execute("SELECT COUNT(*) FROM forms").fetchone()[0] == count


def test_a_store_made_before_text_answers_gets_the_table_when_opened_for_writing(tmp_path):
    path = tmp_path / "old.sqlite"
    StudyStore.create(path, replace(default_config(), forms=NO_FORMS)).close()
    old = sqlite3.connect(path)
    with old:
        old.execute("DROP TABLE text_answers")
    old.close()
    with StudyStore.open(path, read_only=True) as reader:
        assert reader.text_answers() == () and ranking_table(reader).empty
    with StudyStore.open(path) as store:
        names = {r[0] for r in store.connection.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}
        assert "text_answers" in names and store.text_answers() == ()


def test_the_export_has_the_free_text_and_the_rankings_and_erasing_deletes_them(study, tmp_path):
    import pandas as pd

    from data.export_records import write_record_tables

    paths = write_record_tables(study, tmp_path / "export")
    texts = pd.read_parquet(paths["text_answers_parquet"])
    assert "It kept asking.\nThen it got better." in set(texts["text"])
    rankings = pd.read_parquet(paths["rankings_parquet"])
    assert list(rankings.sort_values("rank")["condition"]) == ["EAQPR", "EQ", "PL", "EAQ", "AQ"]
    forms = pd.read_csv(paths["forms_csv"])
    assert forms.loc[forms["instrument"] == "session_comment", "items"].tolist() == [1] * 5  # text items count
    ledger = StudyLedger(study)
    deleted = ledger.erase("P001", reason="asked to")
    assert deleted["text_answers"] == len(texts) + 1
    assert study.text_answers() == ()
    assert b"Then it got better" not in study.path.read_bytes()  # overwritten, not left in a free page
