"""Each item kind's view on its own, headless: a key sequence or a click gives a known stored answer.

The views (``app.scenes.items``) are driven here without the scene: the clock
is a counter, so each stored time says which reading of the clock it took.
"""

import itertools

import pytest

from app.forms import FormState
from app.intents import Choose, Confirm, Erase, FocusNext, Navigate, PointerPressed, PointerReleased, TextTyped
from app.scenes.items import VIEWS, Frame, Interaction, Reply, view_for
from app.scenes.items.scales import BipolarRowView, BipolarView, MatrixRowView, TickView
from questionnaires import RankOption, builtin_instrument, parse_instrument, with_ranking_options
from questionnaires.instrument import RESPONSE_KINDS

MET = tuple(RankOption(c, f"Teaching session {i}") for i, c in enumerate(("PL", "EQ", "EAQPR", "AQ", "EAQ"), start=1))


@pytest.fixture
def frame(fonts):
    """The 1280-pixel window's content: 80 pixels either side."""
    return Frame(fonts, left=80, width=1120, numbered=True)


def counter():
    """A clock reading 1, 2, 3... (one step per reading)."""
    ticks = itertools.count(1)
    return lambda: float(next(ticks))


def one_page(instrument):
    return FormState(instrument, (instrument.item_ids,))


def keys(view, form, ui, now, *intents):
    """The view's own keys, then (as the scene does for the rest) Left / Right, digits and Enter; the replies."""
    replies = []
    for intent in intents:
        reply = view.on_intent(intent, form, ui, now)
        replies.append(reply)
        if reply is not Reply.PASS:
            continue
        if isinstance(intent, Navigate) and intent.dx:
            view.step(intent.dx, form, now)
        elif isinstance(intent, Choose):
            view.choose(intent.number, form, now)
        elif isinstance(intent, Confirm):
            view.commit(form, now)
    return replies


def test_every_response_kind_has_a_view():
    assert set(VIEWS) == set(RESPONSE_KINDS)


def test_a_tlx_scale_moves_its_cursor_from_the_middle_by_5_and_enter_commits(frame):
    tlx = builtin_instrument("tlx")
    form, ui, now = one_page(tlx), Interaction(), counter()
    view = view_for(tlx.items[0], frame, top=200)
    assert isinstance(view, TickView) and view.question == tlx.items[0].text  # the scale's name heads it, no number
    keys(view, form, ui, now, Navigate(1, 0), Navigate(1, 0), Confirm())
    assert form.answers == {tlx.items[0].id: 60} and form.answered_at == {tlx.items[0].id: 3.0}
    targets = view.targets()
    assert len(targets) == 21 and targets[0][0] == 80 + 130 and targets[100][0] == 80 + 130 + 1120 - 260


def test_a_sus_row_takes_a_digit_and_arrows_change_the_answer(frame):
    sus = builtin_instrument("sus")
    form, ui, now = one_page(sus), Interaction(), counter()
    view = view_for(sus.items[0], frame, top=200)
    assert isinstance(view, MatrixRowView) and view.header_height == 44 and view.text_width == 1120 - 400 - 40
    keys(view, form, ui, now, Choose(4), Navigate(-1, 0), Choose(9))
    assert form.answers == {sus.items[0].id: 3} and form.changes == 1
    assert view.review_answer(form) == "3"


def test_an_acceptance_pair_is_answered_by_a_click_and_one_with_a_statement_is_a_matrix_row(frame):
    acceptance = builtin_instrument("acceptance")
    form, ui, now = one_page(acceptance), Interaction(), counter()
    item = acceptance.items[0]
    view = view_for(item, frame, top=200)
    assert isinstance(view, BipolarView) and view.height == 40 and view.header_height == 0
    box = view.targets()[5]
    assert view.on_pointer(PointerPressed(box), form, ui, now) is Reply.FOCUS
    assert view.on_pointer(PointerReleased(box), form, ui, now) is Reply.TAKEN
    assert view.on_pointer(PointerPressed((0, 0)), form, ui, now) is Reply.PASS
    assert form.answers == {item.id: 5} and form.answered_at == {item.id: 1.0}
    with_statement = parse_instrument(
        'schema = 1\nid = "pair"\nversion = "1"\ntitle = "Pair"\n[[items]]\nid = "a"\ntext = "The robot was"\n'
        'left_anchor = "slow"\nright_anchor = "fast"\nresponse = { kind = "bipolar", n_boxes = 5 }\n'
    )
    assert type(view_for(with_statement.items[0], frame)) is BipolarRowView


def test_a_single_choice_starts_on_its_first_option(frame):
    demographics = builtin_instrument("demographics")
    form, ui, now = one_page(demographics), Interaction(), counter()
    view = view_for(demographics.item("age_band"), frame, top=200)
    keys(view, form, ui, now, Navigate(1, 0), Navigate(1, 0), Confirm())
    assert form.answers == {"age_band": 3} and view.review_answer(form) == "35-44"


def test_a_number_is_typed_its_range_problem_is_the_message_and_enter_goes_on(frame):
    age = parse_instrument(
        'schema = 1\nid = "age"\nversion = "1"\ntitle = "Age"\n[[items]]\nid = "years"\ntext = "How old are you?"\n'
        'response = { kind = "number", minimum = 18, maximum = 99 }\n'
    )
    form, ui, now = one_page(age), Interaction(), counter()
    view = view_for(age.items[0], frame, top=200)
    assert view.reads_text(ui) and view.question == "1. How old are you?"
    assert keys(view, form, ui, now, TextTyped("1"), TextTyped("5")) == [Reply.TYPED, Reply.TYPED]
    assert "years" not in form.answers and "18" in view.problem(form)
    keys(view, form, ui, now, Erase(), TextTyped("9"))
    assert form.answers == {"years": 19} and view.problem(form) == "" and form.answered_at == {"years": 4.0}
    assert keys(view, form, ui, now, Confirm()) == [Reply.NEXT]


def test_a_free_text_declined_by_tab_and_enter_keeps_its_text_aside(frame):
    demographics = builtin_instrument("demographics")
    form, ui, now = one_page(demographics), Interaction(), counter()
    view = view_for(demographics.item("gender"), frame, top=200)
    replies = keys(view, form, ui, now, TextTyped("w"), TextTyped("o"), FocusNext(), Confirm())
    assert replies == [Reply.TYPED, Reply.TYPED, Reply.TAKEN, Reply.TAKEN]
    assert form.answers == {"gender": None} and form.text("gender") == "wo" and ui.decline_focus
    assert not view.reads_text(ui) and view.review_answer(form) == "Prefer not to say"
    assert keys(view, form, ui, now, TextTyped("x")) == [Reply.PASS]  # the box has the focus, not the field
    assert keys(view, form, ui, now, FocusNext(backward=True)) == [Reply.TAKEN] and not ui.decline_focus
    assert set(view.targets()) == {0, 1}


def test_a_ranking_entry_moves_by_a_digit_and_by_dragging(frame):
    ranking = with_ranking_options(builtin_instrument("ranking"), MET)
    form, ui, now = one_page(ranking), Interaction(), counter()
    view = view_for(ranking.items[0], frame, top=200)
    keys(view, form, ui, now, Choose(3))  # session 1 to rank 3
    assert form.answers == {"conditions": ("EQ", "EAQPR", "PL", "AQ", "EAQ")} and ui.ranking_cursor("conditions") == 2
    rows = view.targets()
    assert view.on_pointer(PointerPressed(rows[4]), form, ui, now) is Reply.FOCUS and ui.drag == ("conditions", 4)
    view.drag_to(PointerReleased(rows[0]), form, ui, now)
    assert form.answers["conditions"] == ("EAQ", "EQ", "EAQPR", "PL", "AQ") and ui.drag is None
    assert view.review_answer(form).startswith("1. Teaching session 5   2. Teaching session 2")
    assert view.review_extra == 26 * 4
