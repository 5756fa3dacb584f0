"""Instrument data files: schema errors name the file and field; new forms need no code change."""

import json
from pathlib import Path

import pytest

from questionnaires import (
    AnswerError,
    InstrumentFileError,
    InstrumentLibrary,
    UnknownInstrumentError,
    load_instrument,
    parse_instrument,
    score,
    validate_answers,
)

# A small custom form, as an experimenter would add one: two 7-point items, one reversed,
# and a 0-10 slider; nothing in the code knows about it.
TRUST_FORM = """
schema = 1
id = "trust"
version = "2"
title = "Trust in the robot"
instructions = "Mark one box per line."

[response]
kind = "likert"
n_boxes = 7
labelled = ["left", "right"]

[defaults]
left_anchor = "Not at all"
right_anchor = "Completely"

[[items]]
id = "reliable"
text = "The robot is reliable."
transform = "up"

[[items]]
id = "suspicious"
text = "I am suspicious of the robot."
transform = "down"

[[items]]
id = "overall"
text = "Overall trust"
response = { kind = "tick_scale", minimum = 0, maximum = 10, step = 1 }
left_anchor = "None"
right_anchor = "Full"

[scoring.transforms]
up = { factor = 1, offset = -1 }
down = { factor = -1, offset = 7 }

[[scoring.subscales]]
id = "trust"
items = ["reliable", "suspicious"]
aggregate = "sum"
multiplier = 0.5
range = [0, 6]

[[scoring.subscales]]
id = "overall"
items = ["overall"]
aggregate = "mean"
range = [0, 10]
"""


def write(directory: Path, name: str, text: str) -> Path:
    path = directory / name
    path.write_text(text, encoding="utf-8")
    return path


def test_a_new_instrument_is_just_a_data_file(tmp_path):
    write(tmp_path, "trust-2.toml", TRUST_FORM)
    write(tmp_path, "trust-1.toml", TRUST_FORM.replace('version = "2"', 'version = "1"'))
    library = InstrumentLibrary.builtin().merged(InstrumentLibrary.from_directory(tmp_path))
    assert library.ids() == {"sus", "tlx", "acceptance", "demographics", "session_comment", "ranking", "open_question", "trust"}
    assert library.versions("trust") == ("1", "2")
    trust = library.get("trust")
    assert trust.key == "trust-2"
    assert trust.items[2].response.n_ticks == 11
    # reliable 6 -> 5, suspicious 2 -> 7 - 2 = 5; (5 + 5) * 0.5
    assert score(trust, {"reliable": 6, "suspicious": 2, "overall": 7}) == {"trust": 5.0, "overall": 7.0}
    with pytest.raises(AnswerError, match="item 'reliable': expected an integer box position between 1 and 7, got 8"):
        validate_answers(trust, {"reliable": 8, "suspicious": 2, "overall": 7})


def test_json_files_use_the_same_schema(tmp_path):
    import tomllib

    data = tomllib.loads(TRUST_FORM)
    path = write(tmp_path, "trust-2.json", json.dumps(data))
    trust = load_instrument(path)
    assert trust.source_format == "json"
    assert score(trust, [1, 7, 0]) == {"trust": 0.0, "overall": 0.0}


def test_versions_are_ordered_numerically(tmp_path):
    for version in ("2", "10", "9"):
        write(tmp_path, f"trust-{version}.toml", TRUST_FORM.replace('version = "2"', f'version = "{version}"'))
    library = InstrumentLibrary.from_directory(tmp_path)
    assert library.versions("trust") == ("2", "9", "10")
    assert library.get("trust").version == "10"
    with pytest.raises(UnknownInstrumentError, match="instrument 'trust' has no version '3' \\(versions: 2, 9, 10\\)"):
        library.get("trust", "3")
    with pytest.raises(UnknownInstrumentError, match="unknown instrument 'sus' \\(known: trust\\)"):
        library.get("sus")


@pytest.mark.parametrize(
    ("edit", "field", "problem"),
    [
        (('title = "Trust in the robot"\n', ""), "title", "missing (required)"),
        (("schema = 1", "schema = 2"), "schema", "expected schema 1, got 2"),
        (("n_boxes = 7", 'n_boxes = "7"'), "items[0].response.n_boxes", "expected an integer, got a string '7'"),
        (("n_boxes = 7", "n_boxes = 1"), "items[0].response.n_boxes", "expected an integer >= 2, got 1"),
        (('transform = "up"', 'transform = "upp"'), "items[0].transform", "unknown transform 'upp'"),
        (
            ('kind = "likert"', 'kind = "slider"'),
            "items[0].response.kind",
            "expected one of bipolar, free_text, likert, number, ranking, single_choice, tick_scale, got 'slider'",
        ),
        (('id = "suspicious"', 'id = "reliable"'), "items[1].id", "duplicate item id 'reliable'"),
        (
            ('text = "The robot is reliable."', 'txt = "The robot is reliable."'),
            "items[0].text",
            "expected a non-empty string for a likert item",
        ),
        (('items = ["overall"]', 'items = ["overal"]'), "scoring.subscales[1].items", "unknown item 'overal'"),
        (
            ('aggregate = "sum"', 'aggregate = "median"'),
            "scoring.subscales[0].aggregate",
            "expected 'sum' or 'mean', got 'median'",
        ),
        (
            ("range = [0, 6]", "range = [0, 7]"),
            "scoring.subscales[0].range",
            "produce scores from 0 to 6, but the file declares 0 to 7",
        ),
        (
            ("down = { factor = -1, offset = 7 }", "down = { factor = -1, offset = 8 }"),
            "scoring.subscales[0].range",
            "produce scores from 0.5 to 6.5",
        ),
        (("multiplier = 0.5", "multiplier = 0.5\nweight = 2"), "scoring.subscales[0].weight", "unknown field"),
    ],
)
def test_schema_errors_name_the_file_and_the_field(tmp_path, edit, field, problem):
    old, new = edit
    assert old in TRUST_FORM
    path = write(tmp_path, "trust-2.toml", TRUST_FORM.replace(old, new, 1))
    with pytest.raises(InstrumentFileError) as caught:
        load_instrument(path)
    assert caught.value.file == str(path)
    assert caught.value.field == field
    assert problem in caught.value.problem
    assert str(caught.value).startswith(f"{path}: field '{field}': ")


def test_malformed_toml_names_the_file(tmp_path):
    path = write(tmp_path, "trust-2.toml", TRUST_FORM.replace('title = "Trust', "title = Trust"))
    with pytest.raises(InstrumentFileError, match=r"trust-2.toml: field '<syntax>': not valid TOML"):
        load_instrument(path)


def test_the_file_name_must_match_id_and_version(tmp_path):
    path = write(tmp_path, "trust.toml", TRUST_FORM)
    with pytest.raises(InstrumentFileError, match="must be named trust-2.toml"):
        load_instrument(path)


def test_a_library_refuses_the_same_form_twice(tmp_path):
    write(tmp_path, "trust-2.toml", TRUST_FORM)
    write(tmp_path, "trust-2.json", json.dumps(__import__("tomllib").loads(TRUST_FORM)))
    with pytest.raises(InstrumentFileError, match="trust-2 is defined twice"):
        InstrumentLibrary.from_directory(tmp_path)


def test_parsing_from_text_keeps_the_text():
    trust = parse_instrument(TRUST_FORM, "inline")
    assert trust.source_text == TRUST_FORM and trust.file == "inline"
