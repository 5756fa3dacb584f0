"""The study's other forms on screen, headless: choices, free text, a number, "prefer not to say", the ranking.

``FormState`` keeps the answers (tested without pygame first); the scene turns
keys, text and the mouse into them and draws them without changing anything.
"""

from dataclasses import replace

import numpy as np
import pygame
import pytest

from app.forms import FormState
from app.intents import (
    Choose,
    Confirm,
    Erase,
    FocusNext,
    InputContext,
    Navigate,
    PointerMoved,
    PointerPressed,
    PointerReleased,
    TextTyped,
)
from app.scenes.questionnaire import QuestionnaireScene
from app.widgets.form_fields import ChoiceRow, RankingList, TextBox, chip_rows
from questionnaires import RankOption, builtin_instrument, parse_instrument, with_ranking_options

MET = tuple(RankOption(c, f"Teaching session {i}") for i, c in enumerate(("PL", "EQ", "EAQPR", "AQ", "EAQ"), start=1))
NUMBER_FORM = """
schema = 1
id = "age"
version = "1"
title = "Age"

[[items]]
id = "years"
text = "How old are you?"
response = { kind = "number", minimum = 18, maximum = 99 }
"""


def one_page(instrument):
    return FormState(instrument, (instrument.item_ids,))


def ranking_form():
    return with_ranking_options(builtin_instrument("ranking"), MET)


def click(scene, pos):
    scene.handle(PointerPressed(pos))
    scene.handle(PointerReleased(pos))


def pixels(surface):
    return pygame.surfarray.array3d(surface).copy()


# ---------------------------------------------------------------------- FormState, without pygame
def test_free_text_is_typed_within_its_limit_and_a_required_one_is_unanswered_while_blank():
    form = one_page(builtin_instrument("demographics"))
    form.type_text("gender", "  ", when=1.0)
    assert "gender" not in form.answers and form.text("gender") == "  "
    form.type_text("gender", "non-binary and more than sixty characters long, which is cut right here: " * 2, 2.0)
    assert len(form.answers["gender"]) == 60 and form.answered_at["gender"] == 2.0
    for _ in range(60):
        form.erase("gender", when=3.0)
    assert form.text("gender") == "" and "gender" not in form.answers
    form.erase("gender", when=3.5)  # nothing left to erase
    assert form.text("gender") == ""


def test_prefer_not_to_say_answers_none_and_keeps_what_was_typed_aside():
    form = one_page(builtin_instrument("demographics"))
    form.type_text("gender", "woman", when=1.0)
    form.toggle_decline("gender", when=2.0)
    assert form.declined("gender") and form.answers["gender"] is None and form.text("gender") == "woman"
    form.toggle_decline("gender", when=3.0)
    assert form.answers["gender"] == "woman"
    with pytest.raises(ValueError, match="offers no 'prefer not to say'"):
        one_page(builtin_instrument("session_comment")).toggle_decline("comment", when=1.0)


def test_an_optional_comment_is_answered_with_empty_text_from_the_start():
    form = one_page(builtin_instrument("session_comment"))
    assert form.complete and form.submit() == {"comment": ""}
    form.type_text("comment", "fine", when=1.0)
    assert form.submit() == {"comment": "fine"}


def test_a_number_is_answered_only_while_it_is_a_whole_number_in_range():
    form = one_page(parse_instrument(NUMBER_FORM, "age-1.toml"))
    form.type_number("years", "1", when=1.0)
    assert "years" not in form.answers
    assert form.number_problem("years") == "expected a whole number between 18 and 99, got '1'"
    form.type_number("years", "7x", when=2.0)  # a letter is not taken
    assert form.text("years") == "17"
    assert "years" not in form.answers  # 17 is below the range
    form.erase("years", when=3.0)
    form.type_number("years", "9", when=4.0)
    assert form.answers["years"] == 19 and form.number_problem("years") == ""


def test_a_ranking_is_not_an_answer_until_moved_or_kept():
    form = one_page(ranking_form())
    assert form.order("conditions") == ["PL", "EQ", "EAQPR", "AQ", "EAQ"] and not form.complete
    assert form.move_entry("conditions", 2, -5, when=1.0) == 0  # clamped at rank 1
    assert form.answers["conditions"] == ("EAQPR", "PL", "EQ", "AQ", "EAQ")
    form.place("conditions", 4, 1, when=2.0)
    assert form.submit() == {"conditions": ("EAQPR", "EAQ", "PL", "EQ", "AQ")} and form.changes == 1
    with pytest.raises(ValueError, match="expected ranks 1..5, got a move from 6 to 1"):
        form.place("conditions", 5, 0, when=3.0)
    kept = one_page(ranking_form())
    kept.confirm_ranking("conditions", when=1.0)
    assert kept.submit() == {"conditions": ("PL", "EQ", "EAQPR", "AQ", "EAQ")}


def test_a_single_choice_cursor_starts_on_the_first_option_and_digits_pick():
    form = one_page(builtin_instrument("demographics"))
    assert form.cursor("video_games") == 1
    assert form.choose_number("video_games", 5, when=1.0) and form.answers["video_games"] == 5
    assert not form.choose_number("video_games", 6, when=1.0)


# ---------------------------------------------------------------------- widgets
def test_chips_wrap_into_rows_and_map_clicks_to_their_option(fonts):
    labels = ("Never", "Less than monthly", "Monthly", "Weekly", "Daily")
    row = ChoiceRow(labels, pygame.Rect(80, 100, 1120, 0), fonts)
    assert chip_rows(fonts, labels, 1120) == 1 and chip_rows(fonts, labels, 300) > 1
    for value in row.values:
        assert row.value_at(row.centre(value)) == value
    assert row.value_at((5, 5)) is None
    narrow = ChoiceRow(labels, pygame.Rect(80, 100, 300, 0), fonts)
    assert narrow.option_rect(5).top > narrow.option_rect(1).top  # wrapped onto a later row


def test_a_text_box_cuts_at_its_limit_and_shows_the_end_of_a_long_text(fonts):
    box = TextBox(pygame.Rect(80, 100, 400, 90), max_length=10, lines=2)
    assert box.typed("12345678", "abcd") == "12345678ab" and box.erased("ab") == "a"
    lines = box.shown_lines(fonts, "word " * 40 + "last")
    assert len(lines) == 2 and lines[-1].endswith("last")
    assert all(fonts.width(line, 21) <= 400 - 28 for line in box.shown_lines(fonts, "x" * 300))


def test_a_ranking_list_finds_rows_and_slots():
    ranking = RankingList(5, pygame.Rect(80, 200, 600, 230))
    assert [ranking.index_at(ranking.centre(i)) for i in range(5)] == [0, 1, 2, 3, 4]
    assert ranking.index_at((10, 10)) is None
    assert ranking.slot_at(0) == 0 and ranking.slot_at(10_000) == 4


# ---------------------------------------------------------------------- the scene
def test_the_demographics_form_by_keyboard_and_mouse(ctx, display):
    scene = QuestionnaireScene(
        ctx, builtin_instrument("demographics"), number=1, total=1, heading="Before the practice"
    )
    scene.enter()
    assert scene.heading == "Before the practice" and scene.context is InputContext.FORM
    targets = scene.item_targets()
    assert list(targets) == ["age_band", "gender", "video_games"]  # five items on two pages
    scene.handle(PointerPressed(targets["age_band"][7]))  # a click on a chip
    assert scene.form.answers["age_band"] == 7
    scene.handle(FocusNext())
    assert scene.focused_item == "gender" and scene.context is InputContext.TEXT  # keys are text now
    for char in "womanx":
        scene.handle(TextTyped(char))
    scene.handle(Erase())
    assert scene.form.answers["gender"] == "woman"
    scene.handle(FocusNext())  # to "prefer not to say"
    assert scene.decline_focus and scene.context is InputContext.FORM
    scene.handle(Confirm())
    assert scene.form.answers["gender"] is None
    click(scene, targets["gender"][1])  # the mouse un-ticks it
    assert scene.form.answers["gender"] == "woman" and scene.decline_focus
    scene.handle(FocusNext())  # from the box to the next item
    assert scene.focused_item == "video_games" and scene.context is InputContext.FORM
    scene.handle(Navigate(1, 0))
    scene.handle(Confirm())  # the cursor (first option, moved once) becomes the answer
    click(scene, scene.button("next").rect.center)
    assert list(scene.item_targets()) == ["robot_experience", "ai_experience"]
    assert scene.focused_item == "robot_experience"  # a new page starts with its first item focused
    scene.handle(Choose(3))
    scene.handle(FocusNext())
    scene.handle(Choose(1))
    assert scene.form.complete
    scene.draw(display)
    click(scene, scene.button("review").rect.center)
    assert scene.form.on_review
    assert scene.review_answer(builtin_instrument("demographics").item("age_band")) == "Prefer not to say"
    assert scene.review_answer(builtin_instrument("demographics").item("gender")) == "woman"
    scene.draw(display)
    click(scene, scene.button("submit").rect.center)
    assert scene.result.data["answers"] == {
        "age_band": 7,
        "gender": "woman",
        "video_games": 2,
        "robot_experience": 3,
        "ai_experience": 1,
    }


def test_the_ranking_moves_by_keys_and_by_dragging(ctx, display):
    scene = QuestionnaireScene(ctx, ranking_form(), number=1, total=2, heading="At the end of the study")
    scene.enter()
    assert scene.focused_item == "conditions" and not scene.button_enabled("submit")
    scene.handle(Navigate(0, 1))
    scene.handle(Navigate(0, 1))  # highlight rank 3 (EAQPR)
    assert scene.ranking_cursor("conditions") == 2 and "conditions" not in scene.form.answers
    scene.handle(Confirm())  # pick it up
    assert scene.grabbed == "conditions"
    scene.handle(Navigate(0, -1))
    scene.handle(Navigate(0, -1))
    scene.handle(Confirm())  # put it down at rank 1
    assert scene.form.answers["conditions"] == ("EAQPR", "PL", "EQ", "AQ", "EAQ") and scene.grabbed is None
    scene.handle(Choose(5))  # a digit sends the highlighted entry to that rank
    assert scene.form.order("conditions") == ["PL", "EQ", "AQ", "EAQ", "EAQPR"]
    rows = scene.item_targets()["conditions"]
    scene.handle(PointerPressed(rows[3]))  # drag EAQ from rank 4 to rank 1
    scene.handle(PointerMoved(rows[2]))
    scene.handle(PointerMoved(rows[0]))
    scene.draw(display)  # drawn while dragged
    scene.handle(PointerReleased(rows[0]))
    assert scene.form.answers["conditions"] == ("EAQ", "PL", "EQ", "AQ", "EAQPR")
    assert scene.ranking_cursor("conditions") == 0
    click(scene, scene.button("review").rect.center)
    assert "1. Teaching session 5   2. Teaching session 1" in scene.review_answer(ranking_form().items[0])
    click(scene, scene.button("submit").rect.center)
    assert scene.result.data["answers"] == {"conditions": ("EAQ", "PL", "EQ", "AQ", "EAQPR")}


def test_a_number_out_of_range_says_so(ctx):
    scene = QuestionnaireScene(ctx, parse_instrument(NUMBER_FORM, "age-1.toml"), number=1, total=1)
    scene.enter()
    assert scene.context is InputContext.TEXT
    scene.handle(TextTyped("1"))
    scene.handle(TextTyped("2"))
    assert scene.message == "Item 1: expected a whole number between 18 and 99, got '12'."
    scene.handle(TextTyped("0"))
    assert "got '120'" in scene.message
    scene.handle(Erase())
    scene.handle(Erase())
    scene.handle(TextTyped("9"))
    assert scene.message == "" and scene.form.answers == {"years": 19}


@pytest.mark.parametrize("instrument", ["demographics", "session_comment", "ranking", "open_question"])
def test_drawing_the_new_forms_changes_nothing(ctx, display, instrument):
    form = ranking_form() if instrument == "ranking" else builtin_instrument(instrument)
    scene = QuestionnaireScene(ctx, form, number=1, total=1)
    scene.enter()
    scene.handle(TextTyped("a") if instrument != "ranking" else Confirm())
    before = (dict(scene.form.answers), dict(scene.form.texts), scene.focused_item, scene.grabbed, scene.message)
    scene.draw(display)
    once = pixels(display)
    scene.draw(display)
    assert np.array_equal(once, pixels(display))
    assert (
        dict(scene.form.answers),
        dict(scene.form.texts),
        scene.focused_item,
        scene.grabbed,
        scene.message,
    ) == before


def test_every_page_of_the_new_forms_fits_the_window(ctx):
    for form in (builtin_instrument("demographics"), ranking_form(), builtin_instrument("open_question")):
        scene = QuestionnaireScene(ctx, form, number=1, total=1)
        for page in range(len(scene.form.pages)):
            scene.form.page = page
            bottom = max(layout.rect.bottom for layout in scene.page_layout())
            assert bottom < ctx.size[1] - 100, (form.id, page)  # above the buttons


def test_the_screenshot_scenes_show_what_their_names_say(display):
    from app.screenshots import FORM_SCREENS, form_scenes
    from study_protocol import default_config

    scenes = form_scenes(replace(default_config(), conditions=("PL", "EQ", "AQ"), session_minutes=5))
    assert tuple(scenes) == FORM_SCREENS
    assert "three teaching sessions of about 5 minutes each" in scenes["consent"].body
    assert scenes["demographics"].form.answers == {"age_band": 2, "gender": "woman"}
    assert scenes["session-comment"].form.text("comment").startswith("It asked for help")
    ranking = scenes["ranking"]
    assert ranking.grabbed == "conditions" and not ranking.form.on_review
    assert [o.label for o in ranking.instrument.items[0].response.options] == [
        "Teaching session 1",
        "Teaching session 2",
        "Teaching session 3",
    ]
    for scene in scenes.values():
        scene.draw(display)


def test_every_key_on_every_new_kind_of_item_is_taken_without_an_error(ctx):
    """Left / Right, digits, Enter, Tab, text and Backspace on each item of the new forms, in every state."""
    intents = [Navigate(1, 0), Navigate(-1, 0), Navigate(0, 1), Navigate(0, -1), Choose(9), Choose(2), Confirm()]
    intents += [FocusNext(), FocusNext(backward=True), TextTyped("z"), Erase()]
    for form in (builtin_instrument("demographics"), ranking_form(), builtin_instrument("session_comment")):
        scene = QuestionnaireScene(ctx, form, number=1, total=1)
        scene.enter()
        for first in intents:
            for second in intents:
                scene.handle(first)
                scene.handle(second)
        assert not scene.form.on_review or scene.form.complete


def test_a_page_change_while_an_entry_is_held_by_the_mouse_ends_the_drag(ctx):
    """Keys that leave the page while the mouse holds a ranking entry: the release finds no entry to drop
    and the form goes on (it used to stop the app with a StopIteration)."""
    scene = QuestionnaireScene(ctx, ranking_form(), number=1, total=2, heading="At the end of the study")
    scene.enter()
    scene.handle(Confirm())
    scene.handle(Confirm())  # picked up and put down: the order 1-5 is the answer
    rows = scene.item_targets()["conditions"]
    scene.handle(PointerPressed(rows[3]))
    scene.handle(FocusNext())
    assert scene.focused_item is None
    scene.handle(Confirm())  # the focused button: to the review
    assert "conditions" not in scene.item_targets()
    scene.handle(PointerMoved(rows[0]))
    scene.handle(PointerReleased(rows[0]))
    assert scene.interaction.drag is None
    assert scene.form.answers["conditions"] == ("PL", "EQ", "EAQPR", "AQ", "EAQ")
