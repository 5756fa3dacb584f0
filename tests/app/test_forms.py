"""Filling in a form: no default answers, every item required page by page, a review, then submit."""

import pytest

from app.forms import FormState, paginate
from questionnaires import AnswerError, builtin_instrument


@pytest.fixture
def tlx():
    instrument = builtin_instrument("tlx")
    return FormState(instrument, paginate(instrument.items, [100] * 6, 350))


def test_pages_are_as_few_as_fit_and_balanced():
    sus = builtin_instrument("sus")
    pages = paginate(sus.items, [60] * 10, 460)  # 7 fit greedily, so two pages: 5 and 5
    assert [len(p) for p in pages] == [5, 5]
    assert [i for p in pages for i in p] == list(sus.item_ids)
    assert [len(p) for p in paginate(sus.items, [60] * 10, 1000)] == [10]
    assert [len(p) for p in paginate(sus.items, [500] * 10, 300)] == [1] * 10
    with pytest.raises(ValueError, match="expected one height per item, got 3 heights for 10 items"):
        paginate(sus.items, [1, 2, 3], 100)


def test_nothing_is_answered_until_the_participant_answers(tlx):
    assert tlx.answers == {}
    assert tlx.cursor("mental_demand") == 50  # the keyboard cursor sits mid-scale ...
    tlx.move_cursor("mental_demand", -3, when=1.0)
    assert tlx.cursor("mental_demand") == 35
    assert "mental_demand" not in tlx.answers  # ... and is not an answer
    tlx.commit_cursor("mental_demand", when=2.0)
    assert tlx.answers == {"mental_demand": 35} and tlx.answered_at == {"mental_demand": 2.0}
    tlx.move_cursor("mental_demand", 30, when=3.0)  # an answered item follows the arrows, clamped at the end
    assert tlx.answers["mental_demand"] == 100 and tlx.changes == 1


def test_a_page_must_be_complete_before_the_next_and_the_review(tlx):
    assert tlx.pages == (
        ("mental_demand", "physical_demand", "temporal_demand"),
        ("performance", "effort", "frustration"),
    )
    assert tlx.next_page() == ("mental_demand", "physical_demand", "temporal_demand")
    for item, value in (("mental_demand", 10), ("physical_demand", 0), ("temporal_demand", 100)):
        tlx.select(item, value, when=0.0)
    assert tlx.next_page() == () and tlx.page == 1
    with pytest.raises(ValueError, match="cannot review with unanswered items"):
        tlx.go_to_review()
    for item in ("performance", "effort", "frustration"):
        tlx.select(item, 55, when=0.0)
    assert tlx.next_page() == () and tlx.on_review
    tlx.go_to_item("physical_demand")  # change an answer from the review
    assert tlx.page == 0
    tlx.select("physical_demand", 5, when=9.0)
    tlx.go_to_review()
    assert tlx.submit() == {
        "mental_demand": 10,
        "physical_demand": 5,
        "temporal_demand": 100,
        "performance": 55,
        "effort": 55,
        "frustration": 55,
    }


def test_only_the_scales_values_are_answers():
    sus = builtin_instrument("sus")
    form = FormState(sus, paginate(sus.items, [50] * 10, 300))
    with pytest.raises(ValueError, match="expected an integer box position between 1 and 5, got 6"):
        form.select("q1", 6, when=0.0)
    assert form.choose_number("q1", 4, when=0.0) and form.answers["q1"] == 4
    assert not form.choose_number("q1", 7, when=0.0)
    with pytest.raises(AnswerError, match="item 'q2': missing"):
        form.submit()
    tlx = builtin_instrument("tlx")
    tick_form = FormState(tlx, paginate(tlx.items, [50] * 6, 300))
    assert not tick_form.choose_number("effort", 3, when=0.0)  # 21 ticks: no digit shortcut
    with pytest.raises(ValueError, match="expected a multiple of 5 between 0 and 100, got 37"):
        tick_form.select("effort", 37, when=0.0)
