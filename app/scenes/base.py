"""The scene life cycle: enter / handle(intent) / update(dt) / draw(surface) / exit.

- ``enter`` once, before anything else; ``exit`` once, at the end (normal or not).
- ``handle`` takes one intent (``app.intents``); scenes never see pygame events.
- ``update(dt)`` lets ``dt`` seconds of app time pass; it is not called while the
  experimenter has paused or a confirmation is open, so scene time stops then.
- ``draw(surface)`` paints the current state and changes nothing: drawing twice
  paints the same pixels and leaves the scene as it was.

A scene ends by setting its ``result`` (an ``Outcome`` and data); the flow that
owns it (``app.study``, ``app.play``) decides what comes next.
``ButtonScene`` adds buttons that work with the mouse and with Tab / arrows /
Enter.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any, ClassVar

import pygame

from app import theme
from app.clock import WallTime
from app.errors import SceneError
from app.intents import (
    Confirm,
    FocusNext,
    InputContext,
    Intent,
    Navigate,
    PointerMoved,
    PointerPressed,
    PointerReleased,
)
from app.settings import KeyBindings
from app.theme import FontBook
from app.widgets.button import Button

Journal = Callable[[str, Mapping[str, Any]], None]
"""Records an event (kind, payload) for the current participant (and session)."""


@dataclass(frozen=True)
class SceneContext:
    """What every scene may use: its size, fonts, the feedback keys, the wall time for records, the journal."""

    size: tuple[int, int]
    fonts: FontBook
    keys: KeyBindings
    wall_time: WallTime
    journal: Journal


class Outcome(StrEnum):
    """How a scene ended."""

    DONE = "done"
    """Its phase is complete."""
    DECLINED = "declined"
    """The participant did not consent."""
    BACK = "back"
    """Go back to the previous screen."""
    QUIT = "quit"
    """Leave the app."""


@dataclass(frozen=True)
class SceneResult:
    """A scene's outcome with what the flow needs (answers, the participant chosen...)."""

    outcome: Outcome
    data: Mapping[str, Any] = field(default_factory=dict)


class Scene:
    """Base of every screen."""

    name: ClassVar[str] = "scene"
    context: ClassVar[InputContext] = InputContext.FORM
    confirm_close: ClassVar[bool] = True
    """Closing the window asks for confirmation (not on the end screen)."""
    opaque: ClassVar[bool] = True
    """Paints the whole screen; overlays are not opaque and are drawn over the scene below."""

    def __init__(self, ctx: SceneContext) -> None:
        self.ctx = ctx
        self.result: SceneResult | None = None
        self.stage = "new"
        """'new', 'entered', 'exited'."""
        self.elapsed = 0.0
        """App seconds spent in the scene (pauses excluded)."""

    # ------------------------------------------------------------------ life cycle (final)
    def enter(self) -> None:
        """Start the scene."""
        if self.stage != "new":
            raise SceneError(f"{self.name}: enter() called twice")
        self.stage = "entered"
        self.on_enter()

    def handle(self, intent: Intent) -> None:
        """Take one intent."""
        self._require_entered("handle")
        self.on_intent(intent)

    def update(self, dt: float) -> None:
        """Let ``dt`` seconds pass."""
        self._require_entered("update")
        self.elapsed += dt
        self.on_update(dt)

    def draw(self, surface: pygame.Surface) -> None:
        """Paint the scene (changes nothing)."""
        if self.stage == "new":
            raise SceneError(f"{self.name}: draw() before enter()")
        if self.opaque:
            surface.fill(theme.BACKGROUND)
        self.on_draw(surface)

    def exit(self, reason: str = "done") -> None:
        """Leave the scene (``reason``: 'done', 'quit', 'frame limit'...); later calls do nothing."""
        if self.stage == "exited":
            return
        self.stage = "exited"
        self.on_exit(reason)

    def _require_entered(self, what: str) -> None:
        if self.stage != "entered":
            raise SceneError(f"{self.name}: {what}() while the scene is {self.stage!r}")

    @property
    def done(self) -> bool:
        """The scene has a result."""
        return self.result is not None

    @property
    def phase_done(self) -> bool:
        """What the phase needs is done and recorded (its result is DONE, or e.g. its session finished)."""
        return self.result is not None and self.result.outcome is Outcome.DONE

    def finish(self, outcome: Outcome, **data: Any) -> None:
        """End the scene with ``outcome`` (the first result stays)."""
        if self.result is None:
            self.result = SceneResult(outcome, data)

    def suspend(self) -> None:
        """The keyboard goes to an overlay (pause, confirmation); releases will not arrive, so forget held keys."""

    def screenshot_tags(self) -> tuple[str, ...]:
        """Names of what is on screen now (a screenshot is taken the first time each appears)."""
        return (self.name,)

    @property
    def training_active(self) -> bool:
        """Background training is running (for frame statistics)."""
        return False

    # ------------------------------------------------------------------ hooks
    def on_enter(self) -> None:
        """Subclass hook of ``enter``."""

    def on_intent(self, intent: Intent) -> None:
        """Subclass hook of ``handle``."""

    def on_update(self, dt: float) -> None:
        """Subclass hook of ``update``."""

    def on_draw(self, surface: pygame.Surface) -> None:
        """Subclass hook of ``draw`` (the background is painted already)."""

    def on_exit(self, reason: str) -> None:
        """Subclass hook of ``exit``."""


class ButtonScene(Scene):
    """A scene with buttons: click, or Tab / arrows to focus and Enter / Space to press."""

    def __init__(self, ctx: SceneContext) -> None:
        super().__init__(ctx)
        self.focus: str | None = None
        self.hover: str | None = None
        self._pressed: str | None = None

    def buttons(self) -> list[Button]:
        """The buttons on screen now."""
        return []

    def button_enabled(self, key: str) -> bool:
        """Whether button ``key`` can be pressed now."""
        return True

    def on_button(self, key: str) -> None:
        """Button ``key`` was pressed."""

    def button(self, key: str) -> Button:
        """The button called ``key``."""
        for button in self.buttons():
            if button.key == key:
                return button
        raise KeyError(f"{self.name}: no button {key!r} on screen (buttons: {[b.key for b in self.buttons()]})")

    def on_intent(self, intent: Intent) -> None:
        self.handle_buttons(intent)

    def handle_buttons(self, intent: Intent) -> bool:
        """Button handling; True if the intent was used."""
        buttons = self.buttons()
        keys = [b.key for b in buttons if self.button_enabled(b.key)]
        if isinstance(intent, PointerMoved):
            self.hover = next((b.key for b in buttons if b.contains(intent.pos)), None)
            return False
        if isinstance(intent, PointerPressed):
            self._pressed = next((b.key for b in buttons if b.contains(intent.pos)), None)
            return self._pressed is not None
        if isinstance(intent, PointerReleased):
            pressed, self._pressed = self._pressed, None
            hit = next((b.key for b in buttons if b.contains(intent.pos)), None)
            if hit is not None and hit == pressed and self.button_enabled(hit):
                self.focus = hit
                self.on_button(hit)
                return True
            return False
        if isinstance(intent, FocusNext | Navigate) and keys:
            step = (
                -1
                if (isinstance(intent, FocusNext) and intent.backward)
                or (isinstance(intent, Navigate) and (intent.dx < 0 or intent.dy < 0))
                else 1
            )
            index = keys.index(self.focus) + step if self.focus in keys else (0 if step > 0 else len(keys) - 1)
            self.focus = keys[index % len(keys)]
            return True
        if isinstance(intent, Confirm) and self.focus in keys:
            self.on_button(self.focus)
            return True
        return False

    def draw_buttons(self, surface: pygame.Surface) -> None:
        """Draw every button in its state."""
        for button in self.buttons():
            button.draw(
                surface,
                self.ctx.fonts,
                enabled=self.button_enabled(button.key),
                focused=button.key == self.focus,
                hovered=button.key == self.hover,
            )
