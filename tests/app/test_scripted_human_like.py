"""The scripted participant's human-like style in the real app: held correction keys, taps, nothing left held.

A teaching screen of the line task runs in the real main loop (headless, stepped
clock) with the real input layer and the scripted participant in its default style,
``human_like``: its held keys reach the store as corrections repeated at every
decision of their stretch, it counts each press once, and no key is down after the
session. The tapping style (``--script-style tapping``) gives no repeats.
"""

from collections import Counter
from typing import NamedTuple

import numpy as np
import pytest

from app.cli import build_parser
from app.clock import SteppedClock
from app.commands import app_settings as _app_settings
from app.errors import AppError
from app.input import InputLayer
from app.loop import AppLoop
from app.scenes.base import SceneContext
from app.scenes.teaching import TeachingScene
from app.scripted import ScriptedParticipant
from app.settings import GamepadBindings, KeyBindings, ScriptSettings
from session import HumanLikeParticipant, HumanLikeSettings, PressCorrection, TeachingView, apply_key_actions


class TeachingFlow:
    """A flow of one teaching screen."""

    def __init__(self, scene):
        self.scene = scene

    def first_scene(self):
        return self.scene

    def next_scene(self, finished):
        finished.exit("done")
        return None

    def close_detail(self, scene):
        return ""

    def poll(self):
        """Nothing in the background."""

    def shutdown(self, scene, reason):
        if scene is not None:
            scene.exit(reason)


class Taught(NamedTuple):
    """What one teaching session with the script left: the script, the session and its records."""

    script: ScriptedParticipant
    session: object
    steps: list
    end: dict
    discarded: Counter
    """Feedback the session discarded, by kind."""
    pressed: Counter
    """What the script pressed in the session, by kind (a held key once)."""
    stored: Counter
    """The feedback kinds of the stored steps."""


@pytest.fixture
def teach(display, fonts, wall_clock, line_task, line_store, make_session):
    """``teach(style)``: one 30-second teaching session of the line task with the script in ``style``."""

    def run(style):
        ctx = SceneContext(
            size=(1280, 720), fonts=fonts, keys=KeyBindings(), wall_time=wall_clock, journal=lambda k, p: 0
        )
        session = make_session("EAQPR", minutes=0.5, blocking_waits=True)  # the stepped clock waits for training
        scene = TeachingScene(ctx, session, title="t")
        script = ScriptedParticipant(ScriptSettings(seed=2, style=style), line_task, KeyBindings())
        layer = InputLayer(line_task.key_map, line_task.gamepad_map, KeyBindings(), GamepadBindings())
        loop = AppLoop(TeachingFlow(scene), layer, SteppedClock(60.0, time_scale=6.0), display, script=script)
        assert loop.run().reason == "finished"
        session_id = session.recorder.session_id
        steps = line_store.steps(session_id)
        (end,) = [e.payload for e in line_store.events(kind="session_end") if e.session_id == session_id]
        discarded = Counter(
            kind
            for e in line_store.events(kind="feedback_discarded")
            if e.session_id == session_id
            for kind in e.payload["kinds"]
        )
        pressed = script.record.presses[session_id]
        stored = Counter(s.feedback_kind for s in steps if s.feedback_kind)
        return Taught(script, session, steps, end, discarded, pressed, stored)

    return run


def test_a_human_like_script_holds_corrections_that_the_store_keeps_as_repeats_and_lets_go_at_the_end(teach):
    script, session, steps, end, discarded, pressed, stored = teach("human_like")
    assert pressed["correction"] > 5
    assert end["repeats"] > 2 * pressed["correction"]  # each held key repeats over its stretch (0.5-2.5 s at 10 Hz)
    assert stored["correction"] + discarded["correction"] == pressed["correction"] + end["repeats"]
    for kind in ("reward", "punishment", "unsure"):  # taps: one stored value per press
        assert stored[kind] + discarded[kind] == pressed[kind]
    longest, length, previous = 0, 0, None  # the longest run of one corrected action: one held key
    for step in steps:
        label = step.feedback_label if step.feedback_kind == "correction" else None
        length = length + 1 if label is not None and label == previous else int(label is not None)
        longest, previous = max(longest, length), label
    assert longest >= 5
    # never a key left down: every hold released, nothing held in the session's gate, the scene or the script
    notes = [what.split()[0] for _, _, what in script.record.actions]
    keys = [n for n in notes if n in ("hold", "release")]
    assert keys.count("hold") == keys.count("release") == pressed["correction"]
    assert all(a != b for a, b in zip(keys, keys[1:], strict=False))  # down, up, down, up...
    assert script.human_like.held_action is None and session.gate.held_action is None
    assert script.human_like.tally.stretches == pressed["correction"]


def test_the_tapping_style_taps_one_key_per_piece_of_feedback(teach):
    script, _, _, end, discarded, pressed, stored = teach("tapping")
    assert script.human_like is None
    assert end["repeats"] == 0 and sum(pressed.values()) > 5
    assert {k: stored[k] + discarded[k] for k in pressed} == dict(pressed)


def test_the_closed_loop_style_holds_corrections_draws_its_style_from_the_seed_and_lets_go_at_the_end(teach, line_task):
    from session.participant import ClosedLoopParticipant

    script, session, _, end, discarded, pressed, stored = teach("closed_loop")
    assert isinstance(script.human_like, ClosedLoopParticipant)
    assert script.record.style == script.human_like.style.as_dict() and script.record.as_json()["style"]["name"]
    again = ScriptedParticipant(ScriptSettings(seed=2, style="closed_loop"), line_task, KeyBindings())
    assert again.human_like.style == script.human_like.style  # drawn from the script's seed
    assert pressed["correction"] > 0
    assert stored["correction"] + discarded["correction"] == pressed["correction"] + end["repeats"]
    assert script.human_like.held_action is None and session.gate.held_action is None


def test_a_scene_change_releases_a_held_key(display, line_task):
    import pygame

    participant = ScriptedParticipant(ScriptSettings(style="human_like"), line_task, KeyBindings())
    person = participant.human_like
    # the dot stays at the left end (STAY = 0): the oracle wants RIGHT
    now, view = 0.0, TeachingView(None, np.array([0.0, 0.0]), 1, 3, 0, query_shown=True)
    while person.held_action is None:
        now += 0.05
        view.episode_step += 1
        actions = person.act(view, now)
    assert isinstance(actions[-1], PressCorrection)
    held = participant._action_keys[person.held_action]
    events = participant.events(object(), None, now + 0.05)  # another screen
    assert [(e.type, e.key) for e in events] == [(pygame.KEYUP, pygame.key.key_code(held))]
    assert person.held_action is None


def test_script_settings_choose_a_style_and_share_the_mistake_rate():
    assert ScriptSettings().style == "human_like"
    assert ScriptSettings(mistake_rate=0.35).human_like_settings == HumanLikeSettings(mistake_rate=0.35)
    own = HumanLikeSettings(mistake_rate=0.1, look_away_probability=0.0)
    assert ScriptSettings(mistake_rate=0.1, human_like=own).human_like_settings is own
    with pytest.raises(AppError, match="script style must be one of human_like, tapping, closed_loop, got 'typing'"):
        ScriptSettings(style="typing")
    with pytest.raises(
        AppError, match=r"human_like.mistake_rate must equal the script's mistake_rate \(0.2\), got 0.1"
    ):
        ScriptSettings(human_like=own)


def test_the_command_line_takes_the_style_and_the_mistake_rate_for_either(tmp_path, capsys):
    parser = build_parser()
    argv = ["play", "--script", "--headless"]
    script = _app_settings(parser.parse_args(argv)).script
    assert script.style == "human_like" and script.human_like_settings.mistake_rate == 0.2  # the defaults
    for style in ("human_like", "tapping", "closed_loop"):
        script = _app_settings(parser.parse_args([*argv, "--script-style", style, "--mistake-rate", "0.05"])).script
        assert (script.style, script.mistake_rate, script.human_like_settings.mistake_rate) == (style, 0.05, 0.05)
    with pytest.raises(SystemExit):
        parser.parse_args([*argv, "--script-style", "typing"])
    assert "--script-style: invalid choice: 'typing'" in capsys.readouterr().err


def test_key_actions_drive_a_live_session_directly_without_key_events(make_session, run_until, line_task):
    """What a benchmark does: ``apply_key_actions`` on the ``LiveSession`` itself, in session time."""
    session = make_session("EAQPR", minutes=0.3, blocking_waits=True)
    person = HumanLikeParticipant(HumanLikeSettings(), line_task.make_oracle(), (0, 1, 2), np.random.default_rng(4))

    def step(s):
        view = s.loop.view() if s.accepting_feedback else None
        apply_key_actions(person.act(view, s.time), s)
        return s.over

    run_until(session, step)
    assert person.held_action is None and session.gate.held_action is None
    assert session.counts.corrections == person.tally.stretches + session.counts.repeats
    assert session.counts.repeats > 2 * person.tally.stretches > 0
