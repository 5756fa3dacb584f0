"""Participant-facing texts: templates filled from the study's configuration, overridable by files, checked."""

from dataclasses import replace

import pytest

from app.cli import main
from study_protocol import NO_FORMS, default_config
from study_protocol.texts import (
    DEFAULT_TEMPLATES,
    PLACEHOLDERS,
    TEMPLATE_NAMES,
    StudyTexts,
    TextTemplateError,
    counted,
    fill,
    minutes,
    study_values,
    template_fields,
    text_sha256,
)

KEYS = {"reward": "R", "punish": "F", "hold": "H", "unsure": "U"}


def values_for(config, task="skiing"):
    return study_values(
        conditions=config.n_conditions,
        session_minutes=config.session_minutes,
        practice_minutes=config.practice_minutes,
        questionnaire_titles=[f"Q{i}" for i in range(len(config.questionnaires))],
        other_forms=list(config.forms.all),
        task=task,
        keys=KEYS,
    )


def test_a_study_of_three_sessions_of_five_minutes_says_so_in_its_consent_text():
    config = replace(default_config(), conditions=("PL", "EQ", "AQ"), session_minutes=5, questionnaires=("sus", "tlx"))
    consent = StudyTexts().text("consent", values_for(config))
    assert "three teaching sessions of about 5 minutes each" in consent
    assert "another of three versions of the learning system" in consent
    assert "answer two short questionnaires after each one" in consent
    assert "five" not in consent and "ten minutes" not in consent
    assert "First you will play the game yourself for about 5 minutes." in consent  # the default practice
    assert "We will also ask you to answer a few questions about yourself and your experience" in consent


def test_the_paper_study_says_five_sessions_of_ten_minutes_and_a_study_without_practice_or_forms_says_neither():
    paper = StudyTexts().text("consent", values_for(default_config()))
    assert "five teaching sessions of about 10 minutes each" in paper and "three short questionnaires" in paper
    bare = replace(default_config(), practice_minutes=0, forms=NO_FORMS, conditions=("PL",), questionnaires=("sus",))
    consent = StudyTexts().text("consent", values_for(bare))
    assert "play the game yourself" not in consent and "We will also ask" not in consent
    assert "in one teaching session of about 10 minutes" in consent and "one short questionnaire after" in consent


def test_the_teaching_instructions_name_the_keys():
    text = StudyTexts().text("teaching_instructions", values_for(default_config()))
    assert "good (R) or bad (F)" in text and "hold key (H)" in text and '"I don\'t know" key (U)' in text


def test_words_for_counts_and_minutes():
    assert counted(1, "teaching session") == "one teaching session"
    assert counted(12, "box", "boxes") == "twelve boxes" and counted(14, "box", "boxes") == "14 boxes"
    assert minutes(1) == "1 minute" and minutes(0.5) == "0.5 minutes" and minutes(10.0) == "10 minutes"


def test_every_builtin_template_uses_only_known_placeholders():
    assert set(DEFAULT_TEMPLATES) == set(TEMPLATE_NAMES)
    for name, template in DEFAULT_TEMPLATES.items():
        assert set(template_fields(template, name)) <= set(PLACEHOLDERS)
    filled = {n: StudyTexts().text(n, values_for(default_config())) for n in TEMPLATE_NAMES}
    assert not any("{" in text or "}" in text for text in filled.values())


def test_an_unknown_placeholder_or_a_stray_brace_is_refused_naming_the_text():
    with pytest.raises(TextTemplateError) as caught:
        StudyTexts.with_overrides({"consent": ("You teach {sesions} times.", "mine.txt")})
    assert str(caught.value).startswith(
        "consent text mine.txt: unknown placeholder {sesions}; expected one of {sessions}"
    )
    with pytest.raises(TextTemplateError, match=r"end: Single '\}' encountered"):
        fill("Thanks } bye", {}, "end")
    assert fill("Literal {{braces}} and {task}", {"task": "Pong"}) == "Literal {braces} and Pong"
    with pytest.raises(TextTemplateError, match="unknown text 'goodbye'"):
        StudyTexts.with_overrides({"goodbye": ("Bye", "bye.txt")})


def test_an_override_is_recorded_with_its_source_and_the_hashes_of_template_and_text():
    texts = StudyTexts.with_overrides({"consent": ("{sessions}, yes?", "ethics/consent-v3.txt")})
    values = values_for(default_config())
    record = texts.record(values)
    assert record["consent"] == {
        "source": "ethics/consent-v3.txt",
        "template_sha256": text_sha256("{sessions}, yes?"),
        "sha256": text_sha256("five teaching sessions, yes?"),
    }
    assert record["end"]["source"] == "built-in" and set(record) == set(TEMPLATE_NAMES)


def test_the_command_line_refuses_a_text_file_with_an_unknown_placeholder_before_anything_starts(tmp_path, capsys):
    bad = tmp_path / "consent.txt"
    bad.write_text("Welcome to {study_name}!", encoding="utf-8")
    store = tmp_path / "s.sqlite"
    assert main(["study", "--store", str(store), "--headless", "--script", "--consent-text", str(bad)]) == 2
    error = capsys.readouterr().err.strip()
    assert error.startswith(f"icreate study: error: consent text {bad}: unknown placeholder {{study_name}}")
    assert not store.exists()
    assert main(["study", "--store", str(store), "--text", "goodbye=x.txt"]) == 2
    assert "--text: unknown text 'goodbye'; the texts are consent, practice_instructions" in capsys.readouterr().err
    assert main(["study", "--store", str(store), "--text", "end"]) == 2
    assert "--text: expected NAME=FILE such as consent=my-consent.txt, got 'end'" in capsys.readouterr().err
    assert not store.exists()
