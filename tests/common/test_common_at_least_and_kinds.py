"""``common.checks.require_at_least`` and ``kind_of``: known answers."""

import math

import pytest

from common.checks import kind_of, require_at_least


@pytest.mark.parametrize("value", [0, 0.0, 2.5, math.inf])
def test_at_least_accepts_numbers_from_the_minimum_up(value):
    require_at_least(value, "x", 0.0)


@pytest.mark.parametrize("value", [-1, -0.5, math.nan, True, "1", None])
def test_at_least_refuses_what_lies_below_or_is_no_number(value):
    with pytest.raises(KeyError, match=f"x must be >= 0, got {value!r}"):
        require_at_least(value, "x", 0.0, error=KeyError)


@pytest.mark.parametrize(
    ("value", "words"),
    [("a", "a string"), (1, "an integer"), (1.5, "a number"), (True, "a boolean"), ([], "a list"), ({}, "a table")],
)
def test_kind_of_names_a_parsed_value(value, words):
    assert kind_of(value) == words


def test_kind_of_names_any_other_type_by_its_class():
    assert kind_of(None) == "NoneType"
