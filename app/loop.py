"""The main loop: events -> intents -> the scene, time -> the scene, the scene -> the screen, every frame.

One frame:

1. the clock gives the app time; ``dt`` is the time since the previous frame;
2. a scripted participant, if any, posts its pygame events (they take the same
   path as a person's);
3. every pygame event goes through the input layer; the pause combination and
   the window's close button are handled here, the rest goes to the open
   overlay or else to the scene;
4. the scene gets ``update(dt)`` unless an overlay (pause, close confirmation)
   is open; a finished scene is exchanged for the flow's next one;
5. the scene (and the overlay) is drawn, the display flipped, a screenshot taken
   when something new is on screen, the frame reported to an observer;
6. the clock paces the frame.

A stop signal (SIGTERM, SIGINT: ``app.signals``) is checked at the start of every
frame and after the scene's update: it ends the loop at once, without the close
confirmation that the window's close button gets.

A ``Flow`` (``app.study.StudyFlow``, ``app.play.PlayFlow``) decides which scene
comes next and records what the loop reports (pause, resume, window close). On
leaving, for whatever reason (finished, closed, frame limit, a signal, an error), the flow
shuts down: the current scene is exited (a running session is closed as
interrupted) and the store is closed, so nothing recorded is lost.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, Protocol

import pygame

from app.clock import FrameClock
from app.input import InputLayer
from app.intents import CloseRequested, PauseToggled
from app.scenes.base import Outcome, Scene, SceneContext
from app.scenes.overlays import ConfirmCloseOverlay, PauseOverlay
from app.screenshots import ScreenshotTaker
from app.signals import StopRequest


class Flow(Protocol):
    """Which scene comes when, and the records of the app's own events."""

    ctx: SceneContext

    def first_scene(self) -> Scene:
        """The scene to open with."""
        ...

    def next_scene(self, finished: Scene) -> Scene | None:
        """The scene after ``finished`` (which has a result); None ends the app."""
        ...

    def log(self, kind: str, payload: Mapping[str, Any]) -> None:
        """Record an app event (pause, resume, window close...) for the current participant."""
        ...

    def close_detail(self, scene: Scene) -> str:
        """What closing now means, for the confirmation."""
        ...

    def poll(self) -> None:
        """The flow's own work of every frame, whatever the scene (storing a finished background evaluation)."""
        ...

    def shutdown(self, scene: Scene | None, reason: str) -> None:
        """Leave: exit ``scene`` with ``reason``, record, close the store."""
        ...


class EventSource(Protocol):
    """Something that posts pygame events each frame: the scripted participant."""

    def events(self, scene: Scene, overlay: Scene | None, now: float) -> list[pygame.event.Event]:
        """The events to post in this frame."""
        ...


@dataclass(frozen=True)
class FrameInfo:
    """One frame, for statistics (``bench/frame_pacing.py``)."""

    index: int
    app_time: float
    real_start: float
    """``time.perf_counter`` at the frame's start."""
    work_s: float
    """Real seconds from the start to after the flip (before pacing)."""
    scene: str
    training_active: bool


@dataclass(frozen=True)
class RunResult:
    """How the loop ended."""

    reason: str
    """'finished', 'closed', 'frame limit', or 'signal SIGTERM' / 'signal SIGINT'."""
    frames: int
    last_scene: str
    signal_number: int | None = None
    """The stop signal that ended the loop, if one did."""


class AppLoop:
    """Runs a flow's scenes on a display surface."""

    def __init__(
        self,
        flow: Flow,
        input_layer: InputLayer,
        clock: FrameClock,
        surface: pygame.Surface,
        *,
        script: EventSource | None = None,
        screenshots: ScreenshotTaker | None = None,
        frame_limit: int | None = None,
        observer: Callable[[FrameInfo], None] | None = None,
        perf_counter: Callable[[], float] = time.perf_counter,
        stop: StopRequest | None = None,
    ) -> None:
        self.flow = flow
        self.input = input_layer
        self.clock = clock
        self.surface = surface
        self.script = script
        self.screenshots = screenshots
        self.frame_limit = frame_limit
        self.observer = observer
        self._perf = perf_counter
        self.stop = stop or StopRequest()
        """Set by a signal handler (``StopRequest.installed``); never set when nobody installed it."""
        self.scene: Scene | None = None
        self.overlay: Scene | None = None
        self.frames = 0

    def run(self) -> RunResult:
        """Loop until the flow ends, the window is closed (and confirmed), the frame limit or a stop signal comes."""
        try:
            reason = self._frames()
        except BaseException as error:
            try:
                self.flow.shutdown(self.scene, f"error: {type(error).__name__}: {error}")
            except Exception as during:  # the first error is the one to report; this one goes with it
                error.add_note(f"and while shutting down after it: {type(during).__name__}: {during}")
            raise
        self.flow.shutdown(self.scene, reason)
        signalled = self.stop.signal_number if reason.startswith("signal ") else None
        return RunResult(reason, self.frames, self.scene.name if self.scene else "", signalled)

    def _frames(self) -> str:
        """Run frames until the loop must end; why it ended."""
        if self.stop.requested():
            return self.stop.reason
        self.scene = self.flow.first_scene()
        self.scene.enter()
        previous: float | None = None
        while True:
            if self.stop.requested():
                return self.stop.reason
            now = self.clock.begin_frame()
            start = self._perf()
            dt = 0.0 if previous is None else max(0.0, now - previous)
            previous = now
            if self.script is not None:
                for event in self.script.events(self.scene, self.overlay, now):
                    pygame.event.post(event)
            if self._dispatch_events():
                return "closed"
            if self.overlay is None:
                self.scene.update(dt)
            self.flow.poll()
            if self.stop.requested():  # e.g. it came during a wait of the update: no next scene is begun
                return self.stop.reason
            if self.scene.done and not self._next_scene():
                return "finished"
            self.scene.draw(self.surface)
            if self.overlay is not None:
                self.overlay.draw(self.surface)
            pygame.display.flip()
            if self.screenshots is not None:
                tags = self.scene.screenshot_tags() + (self.overlay.screenshot_tags() if self.overlay else ())
                self.screenshots.capture(self.surface, tags)
            self.frames += 1
            if self.observer is not None:
                self.observer(
                    FrameInfo(
                        self.frames, now, start, self._perf() - start, self.scene.name, self.scene.training_active
                    )
                )
            if self.frame_limit is not None and self.frames >= self.frame_limit:
                return "frame limit"
            self.clock.end_frame()

    # ------------------------------------------------------------------ events
    def _dispatch_events(self) -> bool:
        """Hand this frame's events on; True when the app must close now."""
        for event in pygame.event.get():
            target = self.overlay or self.scene
            for intent in self.input.translate(event, target.context):
                if isinstance(intent, PauseToggled):
                    self._toggle_pause()
                elif isinstance(intent, CloseRequested):
                    if self._close_requested():
                        return True
                elif self.overlay is not None:
                    self.overlay.handle(intent)
                else:
                    self.scene.handle(intent)
            if self.overlay is not None and self.overlay.done and self._resolve_overlay():
                return True
        return False

    def _open_overlay(self, overlay: Scene) -> None:
        self.scene.suspend()
        self.overlay = overlay
        overlay.enter()

    def _toggle_pause(self) -> None:
        if isinstance(self.overlay, PauseOverlay):
            self.overlay.finish(Outcome.DONE)
            return
        if self.overlay is None:
            self._open_overlay(PauseOverlay(self.flow.ctx))
            self.flow.log("pause", {"scene": self.scene.name, "frame": self.frames, "cause": "experimenter"})

    def _close_requested(self) -> bool:
        if not self.scene.confirm_close:
            self.flow.log("window_close", {"scene": self.scene.name, "confirmation": "not needed"})
            return True
        if isinstance(self.overlay, ConfirmCloseOverlay):
            return False
        if self.overlay is not None:
            self.overlay.exit("replaced")
            self.overlay = None
        self.flow.log("window_close", {"scene": self.scene.name, "confirmation": "asked"})
        self._open_overlay(ConfirmCloseOverlay(self.flow.ctx, self.flow.close_detail(self.scene)))
        # the scene gets no time while the dialog is open: a pause, recorded as the experimenter's is
        self.flow.log("pause", {"scene": self.scene.name, "frame": self.frames, "cause": "close dialog"})
        return False

    def _resolve_overlay(self) -> bool:
        """Close a finished overlay; True when it confirmed closing the app."""
        overlay, self.overlay = self.overlay, None
        overlay.exit("done")
        if isinstance(overlay, PauseOverlay):
            self.flow.log("resume", {"scene": self.scene.name, "frame": self.frames, "cause": "experimenter"})
            return False
        if overlay.result.outcome is Outcome.QUIT:
            self.flow.log("window_close", {"scene": self.scene.name, "confirmation": "closed"})
            return True
        self.flow.log("window_close", {"scene": self.scene.name, "confirmation": "kept going"})
        self.flow.log("resume", {"scene": self.scene.name, "frame": self.frames, "cause": "close dialog"})
        return False

    def _next_scene(self) -> bool:
        """Exchange finished scenes for the flow's next; False when the flow has none."""
        while self.scene.done:
            following = self.flow.next_scene(self.scene)
            if following is None:
                return False
            self.scene = following
            self.scene.enter()
        return True
