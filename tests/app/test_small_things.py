"""Issue 12, part 8: focus, Tab, Escape on setup, the questionnaire's warning, legend words and lit keys, the CLI."""

import argparse

import pygame
import pytest

from app.cli import build_parser, main
from app.input import InputLayer
from app.intents import (
    Cancel,
    Choose,
    Confirm,
    FocusNext,
    InputContext,
    PointerPressed,
    PointerReleased,
    UnsurePressed,
    UnsureReleased,
)
from app.scenes.base import Outcome
from app.scenes.breaks import BreakScene
from app.scenes.consent import ConsentScene
from app.scenes.instructions import InstructionsScene
from app.scenes.overlays import ConfirmCloseOverlay, PauseOverlay
from app.scenes.pages import MessageScene
from app.scenes.questionnaire import QuestionnaireScene
from app.scenes.setup import SetupScene
from app.scenes.summary import ParticipantPreview, SummaryScene
from app.scenes.teaching import TeachingScene
from app.settings import GamepadBindings, KeyBindings
from questionnaires import builtin_instrument
from tasks import get_task


def click(scene, pos):
    scene.handle(PointerPressed(pos))
    scene.handle(PointerReleased(pos))


# ---------------------------------------------------------------------- focus and keys
def test_every_page_opens_with_its_main_button_focused_but_consent(ctx, line_task):
    preview = ParticipantPreview("P001", True, 0, 0, ("PL", "EQ"), 0, 9, "consent", "consent", False, "active")
    pages = [
        (InstructionsScene(ctx, line_task), "continue"),
        (BreakScene(ctx, 1.0, 1, 5), "continue"),
        (MessageScene(ctx, "Thank you!", "Done."), "close"),
        (SummaryScene(ctx, preview, can_go_back=True), "begin"),
        (PauseOverlay(ctx), "resume"),
        (ConfirmCloseOverlay(ctx, "nothing is lost"), "stay"),
    ]
    for scene, main_button in pages:
        scene.enter()
        assert scene.focus == main_button, scene.name
        assert any(b.key == main_button and (b.primary or scene.name == "summary") for b in scene.buttons())
        scene.handle(Confirm())  # Enter presses it at once
        assert scene.result is not None, scene.name
    consent = ConsentScene(ctx, "text")
    consent.enter()
    consent.handle(Confirm())
    assert consent.focus is None and consent.result is None  # an Enter meant for the screen before does not agree


def test_the_questionnaire_opens_on_its_first_item(ctx):
    scene = QuestionnaireScene(ctx, builtin_instrument("sus"), number=1, total=3)
    scene.enter()
    assert scene.focused_item == "q1"
    scene.handle(Choose(4))  # a digit answers the focused item without a Tab first
    assert scene.form.answers == {"q1": 4}
    tlx = QuestionnaireScene(ctx, builtin_instrument("tlx"), number=2, total=3)
    tlx.enter()
    assert tlx.focused_item == "mental_demand"


def test_tab_reaches_the_buttons_of_the_game_screens_cards(ctx, line_task, make_session):
    layer = InputLayer(line_task.key_map, line_task.gamepad_map, KeyBindings(), GamepadBindings())
    tab = pygame.event.Event(pygame.KEYDOWN, key=pygame.K_TAB, mod=0, unicode="\t", scancode=0)
    shift_tab = pygame.event.Event(pygame.KEYDOWN, key=pygame.K_TAB, mod=pygame.KMOD_LSHIFT, unicode="", scancode=0)
    assert layer.translate(tab, InputContext.CONTROL) == (FocusNext(False),)
    assert layer.translate(shift_tab, InputContext.CONTROL) == (FocusNext(True),)
    scene = TeachingScene(ctx, make_session("PL", minutes=None), title="t", free_play=True)
    scene.enter()
    click(scene, scene.button("start").rect.center)
    scene.handle(Cancel())  # free play: "End this session?"
    assert scene.view == "confirm_stop" and scene.focus == "keep"
    scene.handle(FocusNext())
    assert scene.focus == "stop"
    scene.handle(FocusNext())
    assert scene.focus == "keep"
    scene.handle(FocusNext(backward=True))
    scene.handle(Confirm())
    assert scene.session.state.value == "finishing"
    scene.exit("test")


def test_escape_on_the_setup_screen_offers_to_quit(ctx, display):
    from tests.app.test_scenes import Directory

    scene = SetupScene(ctx, Directory())
    scene.enter()
    scene.handle(Cancel())
    assert scene.confirming_quit and scene.focus == "stay"
    scene.draw(display)
    scene.handle(Confirm())  # Keep going
    assert not scene.confirming_quit and scene.result is None and scene.focus == "field"
    scene.handle(Cancel())
    scene.handle(Cancel())  # Escape again goes back too
    assert not scene.confirming_quit
    scene.handle(Cancel())
    click(scene, scene.button("quit").rect.center)
    assert scene.result.outcome is Outcome.QUIT


def test_escape_then_quit_on_the_setup_screen_ends_the_study_app(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)

    from app import loop

    events = [pygame.event.Event(pygame.KEYDOWN, key=pygame.K_ESCAPE, mod=0, unicode="\x1b", scancode=0)]

    class Keys:
        frame = 0

        def events(self, scene, overlay, now):
            self.frame += 1
            if self.frame == 2:
                return events
            if self.frame == 3:
                pos = scene.button("quit").rect.center
                return [
                    pygame.event.Event(pygame.MOUSEBUTTONDOWN, pos=pos, button=1),
                    pygame.event.Event(pygame.MOUSEBUTTONUP, pos=pos, button=1),
                ]
            return []

    real = loop.AppLoop

    def with_keys(*args, **kwargs):
        kwargs["script"] = Keys()
        return real(*args, **kwargs)

    monkeypatch.setattr(loop, "AppLoop", with_keys)
    assert main(["study", "--headless", "--frame-limit", "50"]) == 0
    from data import StudyStore

    with StudyStore.open(tmp_path / "studies" / "default.sqlite", read_only=True) as store:
        assert [e.payload["reason"] for e in store.events(kind="app_exit")] == ["finished"]
        assert store.participants() == ()


def test_an_answered_page_shows_no_stale_warning(ctx):
    scene = QuestionnaireScene(ctx, builtin_instrument("sus"), number=1, total=3)
    scene.enter()
    click(scene, scene.button("next").rect.center)
    assert "unanswered" in scene.message
    items = list(scene.item_targets())
    for item_id in items[:-1]:
        scene.handle(PointerPressed(scene.item_targets()[item_id][3]))
        assert "unanswered" in scene.message  # still one to answer
    scene.handle(PointerPressed(scene.item_targets()[items[-1]][3]))
    assert scene.message == ""


# ---------------------------------------------------------------------- the legend
def test_the_legend_says_what_the_no_key_action_does():
    assert get_task("skiing").action_names[0] == "go straight"
    assert get_task("pong").action_names[0] == "stay"
    assert get_task("enduro").action_names[0] == "coast"
    assert get_task("goalkeeper").action_names[0] == "stay"
    assert all("no-op" not in get_task(name).action_names for name in ("skiing", "pong", "enduro", "cartpole"))


def test_the_unsure_key_lights_while_held_and_hold_while_on(ctx, make_session):
    keys = KeyBindings()
    scene = TeachingScene(ctx, make_session("EAQPR"), title="t")
    scene.enter()
    click(scene, scene.button("start").rect.center)
    scene.handle(UnsurePressed())
    assert keys.unsure in scene.lit_keys()
    scene.handle(UnsureReleased())
    assert keys.unsure not in scene.lit_keys()
    scene.session.toggle_hold()
    scene.update(0.1)
    assert keys.hold in scene.lit_keys()
    scene.exit("test")


# ---------------------------------------------------------------------- the command line
def test_version(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["--version"])
    assert exit_info.value.code == 0
    out = capsys.readouterr().out
    assert out.startswith("icreate ") and len(out.strip().split()) >= 2


def _play_parser():
    parser = build_parser()
    (subparsers,) = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    return subparsers.choices["play"]


def test_every_play_option_with_a_default_says_it_in_help():
    shown = []
    for action in _play_parser()._actions:
        if not action.option_strings or action.help == argparse.SUPPRESS or action.dest == "help":
            continue
        if action.default is None or action.default is False or action.default in ([], argparse.SUPPRESS):
            continue
        assert "default" in action.help, f"{action.option_strings[0]}: {action.help!r}"
        shown.append(action.option_strings[0])
    assert {"--task", "--condition", "--seed", "--participant", "--store", "--fps", "--time-scale"} <= set(shown)
    text = _play_parser().format_help()
    assert "default EAQPR" in text and "default studies/play.sqlite" in text


@pytest.mark.parametrize("command", ["study", "play"])
def test_a_store_in_a_folder_that_does_not_exist_is_refused_not_created(tmp_path, capsys, command):
    store = tmp_path / "no" / "such" / "folder" / "s.sqlite"
    assert main([command, "--store", str(store), "--headless", "--frame-limit", "1"]) == 2
    err = capsys.readouterr().err
    assert f"the folder {store.parent} does not exist" in err and "mkdir -p" in err
    assert not (tmp_path / "no").exists()


def test_the_readme_set_up_line_works_here_and_says_how_to_get_the_cpu_build_elsewhere():
    """The line itself is the one CI runs (pip set up for CPU wheels, no network but the registries);
    the text after it gives an ordinary machine the CPU index and says what the default wheel costs."""
    from pathlib import Path

    readme = (Path(__file__).resolve().parents[2] / "README.md").read_text(encoding="utf-8")
    start = readme.index("## Start here")
    setup = readme[start : readme.index("```", readme.index("```bash", start) + 7)]
    assert ".venv/bin/pip install torch==2.13.0 && .venv/bin/pip install -e '.[test]'" in setup
    ci = (Path(__file__).resolve().parents[2] / ".ci" / "run").read_text(encoding="utf-8")
    assert "pip install --quiet torch==2.13.0" in ci  # the same torch, installed the same way
    after = readme[start : readme.index("The tests:", start)]
    assert "pip install torch==2.13.0 --index-url https://download.pytorch.org/whl/cpu" in after
    assert "several GB" in after and "default" in after
