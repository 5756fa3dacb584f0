"""The main loop: the experimenter's pause stops scene time, closing the window asks first, frame limits."""

import signal

import pygame
import pytest

from app.clock import SteppedClock
from app.input import InputLayer
from app.loop import AppLoop
from app.scenes.base import SceneContext
from app.scenes.breaks import BreakScene
from app.scenes.overlays import ConfirmCloseOverlay
from app.settings import GamepadBindings, KeyBindings
from app.signals import StopRequest


class OneSceneFlow:
    """A flow with one break scene; it keeps the events the loop reports."""

    def __init__(self, ctx_parts):
        self.events = []
        self.ctx = SceneContext(journal=self.log, **ctx_parts)
        self.scene = BreakScene(self.ctx, minutes=1.0, position=1, total=5)
        self.shut = None
        self.polls = 0

    def first_scene(self):
        return self.scene

    def next_scene(self, finished):
        finished.exit("done")
        return None

    def log(self, kind, payload):
        self.events.append((kind, dict(payload)))

    def close_detail(self, scene):
        return "nothing is lost"

    def poll(self):
        self.polls += 1

    def shutdown(self, scene, reason):
        if scene is not None:
            scene.exit(reason)
        self.shut = reason


class Script:
    """Posts the events planned for a frame (a list, or a function called when that frame comes)."""

    def __init__(self, plan):
        self.plan = plan
        self.frame = 0

    def events(self, scene, overlay, now):
        self.frame += 1
        planned = self.plan.get(self.frame, [])
        return planned() if callable(planned) else planned


def key(name, mod=0):
    code = pygame.key.key_code(name)
    return [
        pygame.event.Event(pygame.KEYDOWN, key=code, mod=mod, unicode="", scancode=0),
        pygame.event.Event(pygame.KEYUP, key=code, mod=mod, unicode="", scancode=0),
    ]


def clicks_on(flow_holder, key_name):
    def events():
        overlay = flow_holder["loop"].overlay
        pos = overlay.button(key_name).rect.center
        return [
            pygame.event.Event(pygame.MOUSEBUTTONDOWN, pos=pos, button=1),
            pygame.event.Event(pygame.MOUSEBUTTONUP, pos=pos, button=1),
        ]

    return events


@pytest.fixture
def make_loop(display, fonts, wall_clock, line_task):
    def build(plan, frame_limit=None):
        flow = OneSceneFlow({"size": (1280, 720), "fonts": fonts, "keys": KeyBindings(), "wall_time": wall_clock})
        layer = InputLayer(line_task.key_map, line_task.gamepad_map, KeyBindings(), GamepadBindings())
        loop = AppLoop(
            flow, layer, SteppedClock(60.0, time_scale=6.0), display, script=Script(plan), frame_limit=frame_limit
        )
        return flow, loop

    return build


def test_the_pause_stops_the_scenes_time_and_is_recorded(make_loop):
    ctrl = pygame.KMOD_LCTRL
    flow, loop = make_loop({3: key("p", ctrl), 13: key("p", ctrl)}, frame_limit=20)
    result = loop.run()
    assert result.reason == "frame limit" and flow.shut == "frame limit"
    # 20 frames of 0.1 s, 10 of them paused (frames 3..12); the first frame has dt 0
    assert flow.scene.elapsed == pytest.approx(0.9)
    assert [kind for kind, _ in flow.events] == ["pause", "resume"]


def test_closing_the_window_asks_first_and_keep_going_keeps_going(make_loop):
    holder = {}
    quit_event = [pygame.event.Event(pygame.QUIT)]
    flow, loop = make_loop({}, frame_limit=12)
    loop.script = Script({2: quit_event, 4: clicks_on(holder, "stay")})
    holder["loop"] = loop
    assert loop.run().reason == "frame limit"
    assert [p["confirmation"] for k, p in flow.events if k == "window_close"] == ["asked", "kept going"]


def test_closing_confirmed_leaves_and_the_flow_shuts_down(make_loop):
    holder = {}
    flow, loop = make_loop({})
    loop.script = Script({2: [pygame.event.Event(pygame.QUIT)], 3: clicks_on(holder, "close")})
    holder["loop"] = loop
    result = loop.run()
    assert result.reason == "closed" and flow.shut == "closed"
    assert [p["confirmation"] for k, p in flow.events if k == "window_close"] == ["asked", "closed"]


def test_escape_on_the_close_confirmation_goes_back(make_loop):
    flow, loop = make_loop({2: [pygame.event.Event(pygame.QUIT)], 4: key("escape")}, frame_limit=8)
    assert loop.run().reason == "frame limit"
    assert loop.overlay is None


def test_a_stop_signal_ends_the_loop_at_once_even_on_the_close_confirmation(make_loop):
    """SIGTERM while the close dialog waits for an answer nobody gives (headless): the loop leaves anyway."""
    stop = StopRequest()

    def signal_arrives():
        stop.signal_number = signal.SIGTERM  # what the installed handler does
        return []

    flow, loop = make_loop({2: [pygame.event.Event(pygame.QUIT)], 6: signal_arrives}, frame_limit=50)
    loop.stop = stop
    result = loop.run()
    assert (result.reason, result.signal_number, result.frames) == ("signal SIGTERM", signal.SIGTERM, 5)
    assert flow.shut == "signal SIGTERM"
    assert isinstance(loop.overlay, ConfirmCloseOverlay)  # still open, unanswered
    assert [p["confirmation"] for k, p in flow.events if k == "window_close"] == ["asked"]


def test_a_stop_signal_before_the_first_frame_opens_no_scene(make_loop):
    stop = StopRequest()
    stop.signal_number = signal.SIGINT
    flow, loop = make_loop({}, frame_limit=5)
    loop.stop = stop
    result = loop.run()
    assert (result.reason, result.frames, flow.shut) == ("signal SIGINT", 0, "signal SIGINT")
    assert flow.scene.stage == "new" and loop.scene is None


def test_the_close_dialog_pauses_the_scene_as_the_pause_does_and_is_recorded_so(make_loop):
    holder = {}
    flow, loop = make_loop({}, frame_limit=20)
    loop.script = Script({3: [pygame.event.Event(pygame.QUIT)], 13: clicks_on(holder, "stay")})
    holder["loop"] = loop
    assert loop.run().reason == "frame limit"
    # as with Ctrl+P on frames 3 and 13: 20 frames of 0.1 s, 10 of them paused, the first with dt 0
    assert flow.scene.elapsed == pytest.approx(0.9)
    kinds = [(kind, payload.get("cause")) for kind, payload in flow.events if kind in ("pause", "resume")]
    assert kinds == [("pause", "close dialog"), ("resume", "close dialog")]
    assert flow.polls == 20  # the flow's own work goes on every frame, paused or not
