"""Answers are checked item by item; errors say what was expected and what came."""

import numpy as np
import pytest

from questionnaires import (
    AnswerError,
    CheckedAnswers,
    builtin_instrument,
    check_answers,
    score,
    sus_score,
    validate_answer,
    validate_answers,
)

TLX_OK = {
    "mental_demand": 50,
    "physical_demand": 10,
    "temporal_demand": 30,
    "performance": 20,
    "effort": 40,
    "frustration": 60,
}


def test_tlx_refuses_a_value_that_is_not_a_multiple_of_5():
    tlx = builtin_instrument("tlx")
    with pytest.raises(AnswerError) as caught:
        validate_answers(tlx, {**TLX_OK, "effort": 37})
    assert str(caught.value) == "tlx-1: item 'effort': expected a multiple of 5 between 0 and 100, got 37"
    assert caught.value.problems == (("effort", "expected a multiple of 5 between 0 and 100, got 37"),)


@pytest.mark.parametrize("value", [-5, 105, 2.5, 50.0, True, "50", None])
def test_tlx_refuses_out_of_range_and_non_integer_values(value):
    with pytest.raises(AnswerError, match="expected a multiple of 5 between 0 and 100, got"):
        validate_answer(builtin_instrument("tlx"), "effort", value)


@pytest.mark.parametrize("value", [0, 6, 3.0, False])
def test_sus_refuses_anything_but_integers_1_to_5(value):
    with pytest.raises(AnswerError, match=r"expected an integer box position between 1 and 5, got"):
        validate_answer(builtin_instrument("sus"), "q4", value)


def test_acceptance_accepts_box_positions_1_to_5_on_mirrored_items_too():
    acceptance = builtin_instrument("acceptance")
    assert [validate_answer(acceptance, "q3", v) for v in range(1, 6)] == [1, 2, 3, 4, 5]
    with pytest.raises(AnswerError) as caught:
        validate_answer(acceptance, "q6", 0)
    assert "expected a box position between 1 (left) and 5 (right), got 0" in str(caught.value)


def test_every_item_is_required_and_all_problems_are_listed():
    sus = builtin_instrument("sus")
    answers = {f"q{i}": 3 for i in range(1, 11) if i not in (4, 7)}
    answers["q9"] = 9
    with pytest.raises(AnswerError) as caught:
        validate_answers(sus, answers)
    assert [item for item, _ in caught.value.problems] == ["q4", "q7", "q9"]
    assert caught.value.problems[0][1] == "missing: every item is required (an integer box position between 1 and 5)"


def test_unknown_items_are_refused():
    with pytest.raises(AnswerError, match="item 'q11': unknown item"):
        validate_answers(builtin_instrument("sus"), {**{f"q{i}": 3 for i in range(1, 11)}, "q11": 3})


def test_a_sequence_must_have_one_value_per_item():
    with pytest.raises(AnswerError, match="expected 10 values in form order, got 9"):
        sus_score([3] * 9)


def test_validated_answers_come_back_as_ints_in_form_order():
    answers = dict(reversed(list(TLX_OK.items())))
    answers["effort"] = np.int64(40)  # numpy integers from a widget are fine
    checked = validate_answers(builtin_instrument("tlx"), answers)
    assert list(checked) == list(TLX_OK)
    assert checked == TLX_OK and all(type(v) is int for v in checked.values())


def test_score_validates_before_scoring():
    with pytest.raises(AnswerError):
        score(builtin_instrument("acceptance"), [1] * 8 + [6])


def test_checked_answers_keep_the_form_order_and_compare_as_a_mapping():
    tlx = builtin_instrument("tlx")
    checked = check_answers(tlx, dict(reversed(list(TLX_OK.items()))))
    assert isinstance(checked, CheckedAnswers) and checked.instrument is tlx
    assert list(checked) == list(TLX_OK) and checked.values == tuple(TLX_OK.values())
    assert checked == TLX_OK and dict(checked) == TLX_OK and checked["effort"] == TLX_OK["effort"]
    with pytest.raises(KeyError):
        checked["q1"]
    with pytest.raises(AnswerError, match="expected a multiple of 5 between 0 and 100, got 37"):
        check_answers(tlx, {**TLX_OK, "effort": 37})
    with pytest.raises(AnswerError, match="expected 6 checked values in form order, got 2"):
        CheckedAnswers(tlx, (5, 10))
