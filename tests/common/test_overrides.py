"""The one ``NAME=VALUE`` grammar of ``--learner`` and ``--teacher`` (``common.overrides``): known answers."""

import math
import re

import pytest

from common.overrides import parse_setting, parse_value


@pytest.mark.parametrize(
    ("text", "value"),
    [
        ("20", 20),
        ("-3", -3),
        ("1_000", 1000),
        ("0x10", 16),
        ("0.5", 0.5),
        (".5", 0.5),
        ("1e-3", 0.001),
        ("-inf", -math.inf),
        ("true", True),
        ("True", True),
        ("false", False),
        ("none", None),
        ("None", None),
        ("'cuda'", "cuda"),
        ('"cuda"', "cuda"),
        ("(1, 1, 2)", (1, 1, 2)),
        ("[0.5, 1]", (0.5, 1)),
        (" 20 ", 20),
    ],
)
def test_the_grammar_reads_numbers_words_quoted_strings_and_tuples(text, value):
    parsed = parse_value(text)
    assert parsed == value and type(parsed) is type(value)


def test_nan_is_a_number():
    assert math.isnan(parse_value("nan"))


@pytest.mark.parametrize("text", ["abc", "cuda", "2O", "", "007", "{1: 2}", "((1, 2),)", "1j", "-True", "1+2", "[a]"])
def test_anything_else_is_refused_never_read_as_a_string(text):
    with pytest.raises(
        ValueError, match=f"rate: expected a number or true/false, none, .*, got {re.escape(repr(text))}"
    ):
        parse_value(text, "rate")


def test_a_setting_is_a_name_and_a_value():
    assert parse_setting("episode_update_steps=20") == ("episode_update_steps", 20)
    assert parse_setting(" mistake_rate = 0.5", {"mistake_rate"}) == ("mistake_rate", 0.5)


@pytest.mark.parametrize(
    ("text", "names", "message"),
    [
        ("nonsense", None, "expects NAME=VALUE such as episode_update_steps=100; got 'nonsense'"),
        ("=1", None, "expects NAME=VALUE such as"),
        ("speed=1", {"rate", "mistake_rate"}, "expects NAME=VALUE with NAME one of mistake_rate, rate; got 'speed=1'"),
    ],
)
def test_a_pair_without_a_known_name_is_refused(text, names, message):
    with pytest.raises(ValueError, match=message):
        parse_setting(text, names)
