"""The built-in forms carry the published items, anchors and response formats verbatim."""

from questionnaires import BipolarResponse, InstrumentLibrary, LikertResponse, TickScaleResponse, builtin_instrument

SUS_ITEMS = (
    "I think that I would like to use this system frequently.",
    "I found the system unnecessarily complex.",
    "I thought the system was easy to use.",
    "I think that I would need the support of a technical person to be able to use this system.",
    "I found the various functions in this system were well integrated.",
    "I thought there was too much inconsistency in this system.",
    "I would imagine that most people would learn to use this system very quickly.",
    "I found the system very cumbersome to use.",
    "I felt very confident using the system.",
    "I needed to learn a lot of things before I could get going with this system.",
)

TLX_SCALES = (
    ("Mental Demand", "How mentally demanding was the task?", "Very Low", "Very High"),
    ("Physical Demand", "How physically demanding was the task?", "Very Low", "Very High"),
    ("Temporal Demand", "How hurried or rushed was the pace of the task?", "Very Low", "Very High"),
    ("Performance", "How successful were you in accomplishing what you were asked to do?", "Perfect", "Failure"),
    ("Effort", "How hard did you have to work to accomplish your level of performance?", "Very Low", "Very High"),
    ("Frustration", "How insecure, discouraged, irritated, stressed, and annoyed were you?", "Very Low", "Very High"),
)

ACCEPTANCE_ITEMS = (
    ("Useful", "Useless", False),
    ("Pleasant", "Unpleasant", False),
    ("Bad", "Good", True),
    ("Nice", "Annoying", False),
    ("Effective", "Superfluous", False),
    ("Irritating", "Likeable", True),
    ("Assisting", "Worthless", False),
    ("Undesirable", "Desirable", True),
    ("Raising Alertness", "Sleep-inducing", False),
)


def test_the_builtin_library_holds_the_three_instruments_of_the_user_study_and_its_other_forms():
    library = InstrumentLibrary.builtin()
    assert library.ids() == {"sus", "tlx", "acceptance", "demographics", "session_comment", "ranking", "open_question"}
    assert [i for i in sorted(library.ids()) if library.get(i).scored] == ["acceptance", "sus", "tlx"]
    assert [library.get(i).key for i in ("sus", "tlx", "acceptance")] == ["sus-1", "tlx-1", "acceptance-1"]


def test_sus_form_is_brookes_ten_items_on_five_boxes_with_labelled_ends():
    sus = builtin_instrument("sus", "1")
    assert sus.title == "System Usability Scale"
    assert tuple(item.text for item in sus.items) == SUS_ITEMS
    assert [item.number for item in sus.items] == list(range(1, 11))
    for item in sus.items:
        assert item.response == LikertResponse(n_boxes=5, labelled=("left", "right"))
        assert (item.left_anchor, item.right_anchor) == ("Strongly disagree", "Strongly agree")
        assert list(item.response.values) == [1, 2, 3, 4, 5]


def test_tlx_form_is_six_scales_of_21_ticks_with_the_published_anchors():
    tlx = builtin_instrument("tlx")
    got = tuple((item.label, item.text, item.left_anchor, item.right_anchor) for item in tlx.items)
    assert got == TLX_SCALES
    for item in tlx.items:
        assert item.response == TickScaleResponse(minimum=0, maximum=100, step=5)
        assert item.response.n_ticks == 21
        assert list(item.response.values) == list(range(0, 101, 5))


def test_acceptance_form_has_the_stem_nine_bipolar_items_and_mirrors_3_6_8():
    acceptance = builtin_instrument("acceptance")
    assert acceptance.stem == "I find the system ..."
    got = tuple((i.left_anchor, i.right_anchor, i.response.mirrored) for i in acceptance.items)
    assert got == ACCEPTANCE_ITEMS
    assert all(isinstance(i.response, BipolarResponse) and i.response.n_boxes == 5 for i in acceptance.items)
    assert [i.number for i in acceptance.items if i.response.mirrored] == [3, 6, 8]


def test_forms_keep_their_source_text_so_a_store_can_save_the_exact_form():
    sus = builtin_instrument("sus")
    assert sus.source_format == "toml"
    assert 'id = "sus"' in sus.source_text and "I felt very confident using the system." in sus.source_text
