"""Scenes: the life cycle, drawing that changes nothing, consent, the questionnaire widgets, the smiley."""

import numpy as np
import pygame
import pytest

from app.errors import SceneError
from app.intents import (
    ActionPressed,
    Cancel,
    Choose,
    Confirm,
    FocusNext,
    Navigate,
    PointerPressed,
    PointerReleased,
)
from app.scenes.base import Outcome
from app.scenes.consent import ConsentScene
from app.scenes.questionnaire import QuestionnaireScene
from app.scenes.teaching import TeachingScene
from app.theme import SMILEY
from questionnaires import builtin_instrument


def click(scene, pos):
    scene.handle(PointerPressed(pos))
    scene.handle(PointerReleased(pos))


def pixels(surface):
    return pygame.surfarray.array3d(surface).copy()


def snapshot(scene):
    """The scene's own state, shallowly (what draw must not change)."""
    state = {k: (dict(v) if isinstance(v, dict) else v) for k, v in vars(scene).items()}
    form = getattr(scene, "form", None)
    if form is not None:
        state["form"] = (form.page, dict(form.answers), dict(form.cursors), form.changes)
    session = getattr(scene, "session", None)
    if session is not None:
        state["session"] = (session.time, session.state, session.counts.decisions, session.gate.pending)
    return state


def test_the_life_cycle_is_enforced(ctx, display):
    scene = ConsentScene(ctx, "Text")
    with pytest.raises(SceneError, match="draw\\(\\) before enter\\(\\)"):
        scene.draw(display)
    scene.enter()
    with pytest.raises(SceneError, match="enter\\(\\) called twice"):
        scene.enter()
    scene.exit()
    with pytest.raises(SceneError, match="update\\(\\) while the scene is 'exited'"):
        scene.update(0.1)


def test_escape_is_never_consent_and_is_recorded_as_what_it_is(ctx, journal):
    scene = ConsentScene(ctx, "Consent text")
    scene.enter()
    scene.handle(Cancel())
    scene.handle(Confirm())  # nothing is focused: Enter alone does not consent either
    assert scene.result is None
    assert journal.events == [("consent_escape", {"escapes": 1, "note": "Escape is not consent"})]
    click(scene, scene.button("agree").rect.center)
    assert scene.result.outcome is Outcome.DONE and len(scene.result.data["consent_sha256"]) == 64


def test_declining_consent_is_its_own_outcome(ctx):
    scene = ConsentScene(ctx, "Consent text")
    scene.enter()
    click(scene, scene.button("decline").rect.center)
    assert scene.result.outcome is Outcome.DECLINED


def test_the_tlx_is_a_21_tick_line_answered_by_click_or_keys(ctx):
    scene = QuestionnaireScene(ctx, builtin_instrument("tlx"), number=2, total=3)
    scene.enter()
    targets = scene.item_targets()
    assert list(targets)[:2] == ["mental_demand", "physical_demand"]
    assert all(list(values) == list(range(0, 101, 5)) for values in targets.values())
    x, y = targets["mental_demand"][65]
    scene.handle(PointerPressed((x + 3, y + 4)))  # near a tick is that tick
    assert scene.form.answers == {"mental_demand": 65}
    scene.handle(FocusNext())  # to the next item; its hollow cursor starts mid-scale
    assert scene.focused_item == "physical_demand"
    scene.handle(Navigate(1, 0))
    scene.handle(Navigate(1, 0))
    assert "physical_demand" not in scene.form.answers
    scene.handle(Confirm())
    assert scene.form.answers["physical_demand"] == 60


def test_every_item_is_required_and_the_review_comes_before_submit(ctx):
    scene = QuestionnaireScene(ctx, builtin_instrument("sus"), number=1, total=3)
    scene.enter()
    assert len(scene.form.pages) >= 2  # ten statements do not fit one 1280x720 page
    first_page = list(scene.item_targets())
    click(scene, scene.button("next").rect.center)
    numbers = ", ".join(item_id[1:] for item_id in first_page)
    assert scene.form.page == 0 and f"unanswered: {numbers}" in scene.message
    expected = {}
    while not scene.form.on_review:
        for index, item_id in enumerate(scene.item_targets()):
            if index % 2:  # mouse on every other item, the keyboard on the others
                scene.handle(PointerPressed(scene.item_targets()[item_id][4]))
                expected[item_id] = 4
            else:
                while scene.focused_item != item_id:
                    scene.handle(FocusNext())
                scene.handle(Choose(2))
                expected[item_id] = 2
        click(scene, scene.buttons()[-1].rect.center)  # Next, or Review answers on the last page
    assert scene.button_enabled("submit") and len(expected) == 10
    click(scene, scene.review_targets()["q3"])  # change an answer from the review
    assert scene.form.page == scene.form.page_of("q3") and scene.focused_item == "q3"
    scene.handle(Choose(1))
    expected["q3"] = 1
    click(scene, scene.button("review").rect.center)
    click(scene, scene.button("submit").rect.center)
    assert scene.result.data["answers"] == expected
    assert scene.result.data["changes"] == 1 and set(scene.result.data["item_times"]) == set(expected)


@pytest.mark.parametrize("instrument", ["sus", "tlx", "acceptance"])
def test_drawing_changes_nothing(ctx, display, instrument):
    scene = QuestionnaireScene(ctx, builtin_instrument(instrument), number=1, total=3)
    scene.enter()
    first_item = next(iter(scene.item_targets()))
    scene.handle(PointerPressed(next(iter(scene.item_targets()[first_item].values()))))
    before = snapshot(scene)
    scene.draw(display)
    once = pixels(display)
    scene.draw(display)
    assert np.array_equal(once, pixels(display))
    assert snapshot(scene) == before


def smiley_pixels(surface, scene):
    window = scene.layout.query_window
    region = pygame.surfarray.array3d(surface.subsurface(window))
    return int(np.all(region == np.array(SMILEY), axis=-1).sum())


def test_the_smiley_shows_exactly_when_the_condition_queries(ctx, display, make_session):
    shown = {}
    for condition in ("PL", "EQ"):
        scene = TeachingScene(ctx, make_session(condition), title="Teaching session 1 of 5")
        scene.enter()
        click(scene, scene.button("start").rect.center)
        frames_with_smiley = 0
        for _ in range(40):
            scene.update(1 / 20)
            before = snapshot(scene)
            scene.draw(display)
            assert snapshot(scene) == before
            visible = smiley_pixels(display, scene) > 500
            assert visible == scene.session.query_visible
            frames_with_smiley += visible
        shown[condition] = frames_with_smiley
        scene.exit("test")
    assert shown["PL"] == 0
    assert shown["EQ"] > 0  # the untrained heads disagree: epistemic queries from the start


def test_a_correction_key_on_the_teaching_screen_reaches_the_agent(ctx, make_session, line_store):
    scene = TeachingScene(ctx, make_session("PL"), title="t")
    scene.enter()
    scene.handle(ActionPressed(1, "key:right"))  # before Start: the session is not running yet
    click(scene, scene.button("start").rect.center)
    scene.update(0.0)
    assert scene.session.counts.decisions == 1 and scene.session.counts.corrections == 0
    scene.handle(ActionPressed(1, "key:right"))
    assert scene.held_keys == {"right"}
    scene.update(0.1)
    assert scene.session.counts.corrections == 1
    scene.suspend()  # a pause: held keys are forgotten (their release will not arrive)
    scene.update(0.1)
    assert scene.session.counts.corrections == 1 and scene.held_keys == set()
    scene.exit("test")
    assert line_store.session(scene.session.recorder.session_id).status == "interrupted"


class Directory:
    """A participant directory with one participant."""

    study_lines = ("Study 'test'",)

    def suggest_id(self):
        return "P002"

    def check_new(self, participant_id):
        if participant_id.casefold() == "p001":
            return False, "participant 'P001' exists already; resume that participant or choose a new id"
        return bool(participant_id), "gets order #1"

    def participants(self):
        from app.scenes.setup import ParticipantLine

        return (ParticipantLine("P001", "active", "practice (5 min)"),)


def test_the_setup_screen_types_a_new_id_or_resumes_one(ctx, display):
    from app.intents import Erase, TextTyped
    from app.scenes.setup import SetupScene

    scene = SetupScene(ctx, Directory())
    scene.enter()
    assert scene.text == "P002" and scene.focus == "field"
    for _ in range(4):
        scene.handle(Erase())
    for character in "p001":
        scene.handle(TextTyped(character))
    assert not scene.button_enabled("create")
    scene.draw(display)  # the reason is shown; drawing leaves the scene as it was
    scene.handle(Confirm())
    assert scene.result is None
    scene.handle(Erase())
    scene.handle(TextTyped("9"))
    scene.handle(Confirm())
    assert scene.result.data == {"mode": "new", "participant_id": "p009"}

    other = SetupScene(ctx, Directory())
    other.enter()
    click(other, other.row_rect(0).center)
    click(other, other.button("resume").rect.center)
    assert other.result.data == {"mode": "resume", "participant_id": "P001"}
