"""Free text, single choice, number and ranking items: loading, validation and (where it applies) scoring."""

import pytest

from questionnaires import (
    AnswerError,
    FreeTextResponse,
    InstrumentFileError,
    NumberResponse,
    RankingResponse,
    RankOption,
    SingleChoiceResponse,
    builtin_instrument,
    check_answers,
    parse_instrument,
    score,
    validate_answer,
    with_ranking_options,
)

DEMOGRAPHICS = {"age_band": 2, "gender": "woman", "video_games": 4, "robot_experience": 1, "ai_experience": 3}
MET = (
    RankOption("EQ", "Teaching session 1"),
    RankOption("PL", "Teaching session 2"),
    RankOption("AQ", "Teaching session 3"),
)

MIXED = """
schema = 1
id = "mixed"
version = "1"
title = "Mixed"

[[items]]
id = "hours"
text = "Hours of gaming per week?"
response = { kind = "number", minimum = 0, maximum = 80 }

[[items]]
id = "often"
text = "How often?"
response = { kind = "single_choice", options = ["never", "sometimes", "often"] }
transform = "reverse"

[[items]]
id = "why"
text = "Why?"
response = { kind = "free_text", max_length = 10, optional = true }

[[items]]
id = "order"
text = "Order these"
response = { kind = "ranking", options = [{ id = "a", label = "Apple" }, { id = "b", label = "Banana" }] }

[scoring.transforms]
reverse = { factor = -1, offset = 4 }

[[scoring.subscales]]
id = "play"
items = ["hours", "often"]
aggregate = "sum"
range = [1, 83]
"""


def test_the_demographics_form_is_single_choices_and_a_gender_in_free_text_that_may_be_declined():
    form = builtin_instrument("demographics")
    kinds = {item.id: item.kind for item in form.items}
    assert kinds == {
        "age_band": "single_choice",
        "gender": "free_text",
        "video_games": "single_choice",
        "robot_experience": "single_choice",
        "ai_experience": "single_choice",
    }
    gender = form.item("gender").response
    assert isinstance(gender, FreeTextResponse) and gender.decline_label == "Prefer not to say"
    assert "Prefer not to say" in form.item("age_band").response.options
    assert check_answers(form, DEMOGRAPHICS) == DEMOGRAPHICS
    assert check_answers(form, {**DEMOGRAPHICS, "gender": None})["gender"] is None  # prefer not to say
    assert not form.scored and score(form, DEMOGRAPHICS) == {}


def test_single_choice_takes_the_position_of_an_option_and_names_the_range_when_refused():
    form = builtin_instrument("demographics")
    response = form.item("video_games").response
    assert isinstance(response, SingleChoiceResponse) and response.label(5) == "Daily"
    for value in (0, 6, 2.0, True, "2"):
        with pytest.raises(AnswerError, match="expected an option number between 1 and 5, got"):
            validate_answer(form, "video_games", value)


def test_a_required_free_text_refuses_empty_text_too_long_text_and_non_text():
    form = builtin_instrument("demographics")
    for value, got in (("", "got ''"), ("   ", "got '   '"), ("x" * 61, "got 61 characters"), (3, "got 3")):
        with pytest.raises(AnswerError) as caught:
            validate_answer(form, "gender", value)
        assert f"expected text of at most 60 characters (not empty), or None for 'Prefer not to say', {got}" in str(
            caught.value
        )
    assert validate_answer(form, "gender", "non-binary") == "non-binary"


def test_an_optional_comment_may_be_left_empty_but_not_declined():
    form = builtin_instrument("session_comment")
    assert check_answers(form, {"comment": ""})["comment"] == ""
    assert check_answers(form, {"comment": "It asked a lot.\nThen less."})["comment"] == "It asked a lot.\nThen less."
    with pytest.raises(AnswerError, match=r"expected text of at most 600 characters \(may be empty\), got None"):
        check_answers(form, {"comment": None})
    with pytest.raises(AnswerError, match="got 601 characters"):
        check_answers(form, {"comment": "y" * 601})


def test_a_ranking_uses_every_option_once_and_says_what_is_missing_or_doubled():
    form = with_ranking_options(builtin_instrument("ranking"), MET)
    assert check_answers(form, {"conditions": ["PL", "AQ", "EQ"]})["conditions"] == ("PL", "AQ", "EQ")
    with pytest.raises(AnswerError) as caught:
        check_answers(form, {"conditions": ["PL", "PL", "XQ"]})
    assert str(caught.value) == (
        "ranking-1: item 'conditions': expected each of EQ, PL, AQ exactly once, in rank order (rank 1 first), "
        "got ['PL', 'PL', 'XQ'] (EQ, AQ missing; PL more than once; unknown 'XQ')"
    )
    for value in ("PLAQEQ", ["PL", "AQ"], None, [1, 2, 3]):
        with pytest.raises(AnswerError, match="expected each of EQ, PL, AQ exactly once"):
            check_answers(form, {"conditions": value})


def test_a_ranking_of_the_conditions_is_refused_before_its_options_are_filled_in():
    form = builtin_instrument("ranking")
    response = form.item("conditions").response
    assert isinstance(response, RankingResponse) and response.options_from == "conditions" and not response.options
    with pytest.raises(AnswerError, match="options are filled in first"):
        check_answers(form, {"conditions": ["PL", "EQ"]})
    filled = with_ranking_options(form, MET)
    assert filled.item("conditions").response.label("PL") == "Teaching session 2"
    assert filled.source_text == form.source_text  # the store keeps the one data file
    with pytest.raises(ValueError, match="at least two distinct ranking options"):
        with_ranking_options(form, (MET[0], MET[0]))
    with pytest.raises(ValueError, match="expected a ranking item with options_from"):
        with_ranking_options(builtin_instrument("sus"), MET)


def test_numbers_and_choices_are_scored_free_text_and_rankings_are_not():
    form = parse_instrument(MIXED, "mixed-1.toml")
    assert isinstance(form.item("hours").response, NumberResponse)
    answers = {"hours": 12, "often": 1, "why": "", "order": ["b", "a"]}
    assert score(form, answers) == {"play": 12 + 3}
    with pytest.raises(AnswerError, match="expected a whole number between 0 and 80, got 81"):
        score(form, {**answers, "hours": 81})
    assert check_answers(form, answers)["order"] == ("b", "a")


@pytest.mark.parametrize(
    "old, new, field, message",
    [
        ('"never", "sometimes", "often"', '"never"', "items[1].response.options", "at least two non-empty labels"),
        ('"never", "sometimes", "often"', '"never", "never"', "items[1].response.options", "expected distinct labels"),
        ("minimum = 0, maximum = 80", "minimum = 5, maximum = 5", "items[0].response.maximum", "maximum > minimum"),
        ("max_length = 10", "max_length = 0", "items[2].response.max_length", "between 1 and 5000, got 0"),
        (
            '{ id = "b", label = "Banana" }',
            '{ id = "a", label = "Again" }',
            "items[3].response.options",
            "distinct ids",
        ),
        ("options = [{", 'options_from = "conditions", options = [{', "items[3].response.options", "exactly one"),
        ('items = ["hours", "often"]', 'items = ["hours", "why"]', "scoring.subscales[0].items", "which has no score"),
    ],
)
def test_schema_errors_of_the_new_kinds_name_the_field(old, new, field, message):
    assert old in MIXED
    with pytest.raises(InstrumentFileError) as caught:
        parse_instrument(MIXED.replace(old, new, 1), "mixed-1.toml")
    assert caught.value.field == field
    assert message in caught.value.problem


def test_an_unknown_ranking_source_is_refused():
    text = MIXED.replace("options = [{", 'options_from = "people", ignored = [{')
    with pytest.raises(InstrumentFileError) as caught:
        parse_instrument(text, "mixed-1.toml")
    assert caught.value.field == "items[3].response.options_from"
    assert "expected one of conditions, got 'people'" in caught.value.problem
