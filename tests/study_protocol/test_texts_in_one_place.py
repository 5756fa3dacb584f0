"""Every participant-facing string is in ``study_protocol.texts`` (issue 12): none is left in the scenes or widgets.

The guard reads the source of ``app/scenes/*.py`` and ``app/widgets/*.py`` with
``ast`` and looks for string literals (and f-strings) that read as text for a
person: two or more words starting with a capital letter ("Keep teaching",
"Time left {clock}"), or any literal drawn or put on a button (``Button``,
``draw_line``, ``draw_card``, ...: "Resume", "{n} more"). Docstrings,
messages raised to the developer and what is only recorded (``journal`` events,
``ignore_press`` / ``interrupt`` reasons) are not shown, so they are left out.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

from study_protocol import texts

ROOT = Path(__file__).resolve().parents[2]
SOURCES = sorted((ROOT / "app" / "scenes").glob("*.py")) + sorted((ROOT / "app" / "widgets").glob("*.py"))

WORDS = re.compile(r"^[A-Z]\S*\s+\S")
"""Two or more words, the first with a capital letter."""

LETTER = re.compile(r"[^\W\d_]")
"""A drawn literal with no letter ("{number}. {text}", "≡") is a layout, not a text."""

RECORDED_ONLY = {"journal", "ignore_press", "interrupt"}
"""Calls whose strings are recorded (event kinds, notes, reasons), never drawn."""

DRAWN = {
    "Button": (1,),
    "card_button": (1,),
    "draw_line": (2,),
    "draw_paragraph": (2,),
    "draw_card": (3, 4),
    "draw_banner": (3,),
    "draw_header": (3, 4),
}
"""Functions that draw a text, and the positions of their text arguments."""


def _text(node: ast.AST) -> str | None:
    """A string literal's text; an f-string's with ``{}`` for each field; None for anything else."""
    if isinstance(node, ast.Constant) and isinstance(node.value, str):
        return node.value
    if isinstance(node, ast.JoinedStr):
        return "".join(v.value if isinstance(v, ast.Constant) else "{}" for v in node.values)
    return None


def _name(call: ast.Call) -> str:
    func = call.func
    return func.attr if isinstance(func, ast.Attribute) else func.id if isinstance(func, ast.Name) else ""


def participant_strings(source: str) -> list[tuple[int, str]]:
    """(line, text) of every string in ``source`` that looks shown to a participant."""
    tree = ast.parse(source)
    ignored: set[int] = set()
    drawn: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Expr) and _text(node.value) is not None:  # a docstring
            ignored.add(id(node.value))
        elif isinstance(node, ast.Raise) or (isinstance(node, ast.Call) and _name(node) in RECORDED_ONLY):
            ignored.update(id(sub) for sub in ast.walk(node))
        elif isinstance(node, ast.JoinedStr):
            ignored.update(id(part) for part in node.values)  # judged as a whole, not part by part
        if isinstance(node, ast.Call) and _name(node) in DRAWN:
            drawn.update(id(node.args[i]) for i in DRAWN[_name(node)] if i < len(node.args))
    found = []
    for node in ast.walk(tree):
        text = _text(node)
        if text is None or id(node) in ignored:
            continue
        if WORDS.match(text) or (id(node) in drawn and LETTER.search(text.replace("{}", ""))):
            found.append((node.lineno, text))
    return sorted(found)


def test_the_guard_reads_the_scenes_and_widgets():
    names = {path.name for path in SOURCES}
    assert {"teaching.py", "overlays.py", "waiting.py", "setup.py", "summary.py", "keycaps.py"} <= names


def test_no_participant_facing_string_is_left_in_the_scenes_or_widgets():
    left = [
        f"{path.relative_to(ROOT)}:{line}: {text!r}"
        for path in SOURCES
        for line, text in participant_strings(path.read_text(encoding="utf-8"))
    ]
    assert not left, "move these into study_protocol/texts.py:\n" + "\n".join(left)


@pytest.mark.parametrize(
    "source",
    [
        'Button("keep", "Keep teaching", left)',
        'x = ("Reward: good", theme.GOOD)',
        'draw_line(surface, fonts, "Resume", (0, 0), theme.BODY)',
        'draw_line(surface, fonts, f"{hidden} more (use --resume ID)", (0, 0), theme.SMALL)',
        'label = f"Time left {clock}"',
        'class A:\n    title = "One moment, please"',
    ],
)
def test_the_guard_finds_a_string_put_back_in_a_scene(source):
    assert participant_strings(source)


@pytest.mark.parametrize(
    "source",
    [
        '"""The teaching screen: the agent plays and learns."""',
        'def f():\n    """Keep teaching, or end the session."""',
        'raise SceneError(f"Teaching scene {name}: draw() before enter()")',
        'self.ctx.journal("consent_escape", {"note": "Escape is not consent"})',
        'Button("keep", texts.KEEP_TEACHING, left)',
        'view = "confirm_stop"',
        'draw_line(surface, fonts, f"{index + 1}.", (0, 0), theme.BODY)',
    ],
)
def test_the_guard_leaves_docstrings_errors_records_and_keys_alone(source):
    assert participant_strings(source) == []


def test_the_moved_texts_say_what_the_scenes_said():
    assert texts.TEACHING_INTRO[0] == "Ready to teach?"
    assert texts.correction_flash("LEFT", "←") == "Correction: LEFT (←)"
    assert texts.correction_flash("FIRE", None) == "Correction: FIRE"
    assert texts.free_play_clock("1:05") == "Time 1:05  ·  Esc ends"
    assert texts.agent_learning_waited(3.4) == "The agent is learning... the clock waits for it (3 s)"
    assert texts.session_evaluating("episode 2 of 3", 1234, "0:41") == (
        "This session is over. The agent's final policy plays on its own to measure what it learnt: "
        "episode 2 of 3, 1,234 decisions, 0:41."
    )
    assert texts.evaluation_progress("Teaching session 2 of 5", "episode 2 of 3", 1234, "0:41") == (
        "Teaching session 2 of 5: episode 2 of 3, 1,234 decisions, 0:41"
    )
    assert texts.pause_hint("Ctrl+P") == "Ctrl+P or Resume continues"
    assert texts.item_problem(3, "too large") == "Item 3: too large."
    assert texts.summary_title("P007", new=True, kind="human") == "Participant P007 (new)"
    assert texts.summary_title("X1", new=False, kind="pilot") == "Participant X1 (returning, pilot)"
    assert texts.summary_order("pilot", 2, 7) == "Pilot index 2 - condition order #7"
    assert texts.nothing_left("withdrawn") == "This participant withdrew from the study; there is nothing left to run."
    assert texts.starts_at(0, "Practice") == "Starts at: Practice" and texts.starts_at(2, "x") == "Continues at: x"
