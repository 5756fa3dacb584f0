"""What the practice and teaching screens share: the game layout, the cached game image, a
session that starts on enter and is interrupted if the scene is left before it is over, the
Start and Continue buttons, and the game keys that press and release the task's actions."""

from __future__ import annotations

from typing import Any

import pygame

from app.intents import ActionPressed, ActionReleased, Intent
from app.scenes.base import ButtonScene, Outcome, SceneContext
from app.scenes.game_layout import GameLayout
from app.widgets.game_view import image_surface


class GameScene(ButtonScene):
    """A scene that shows a live session's game.

    ``session`` has start, over, interrupt, game, summary, press_action and release_action.
    """

    def __init__(self, ctx: SceneContext, session: Any) -> None:
        super().__init__(ctx)
        self.session = session
        self.layout = GameLayout(ctx.size)
        self.view = "intro"
        self.image: pygame.Surface | None = None
        self._image_version = -1
        self.held_keys: set[str] = set()
        self.focus = "start"

    def on_enter(self) -> None:
        self.session.start()
        self._refresh_image()

    def on_exit(self, reason: str) -> None:
        if not self.session.over:
            self.session.interrupt(reason)

    def _refresh_image(self) -> None:
        """Scale the game's frame once per new environment state, not once per display frame."""
        game = self.session.game
        if not game.closed and game.version != self._image_version:
            self.image = image_surface(game.frame(), self.layout.game_box.size)
            self._image_version = game.version

    def show_running(self) -> None:
        """The game takes the screen and the keys (no button focused)."""
        self.view = "running"
        self.focus = None

    def on_button(self, key: str) -> None:
        """Start shows the running game; Continue ends the scene with the session's summary."""
        if key == "start":
            self.show_running()
        elif key == "continue":
            self.finish(Outcome.DONE, **self.session.summary())

    def handle_action(self, intent: Intent) -> bool:
        """Press or release a game action, lighting its key in the legend; False for any other intent."""
        if isinstance(intent, ActionPressed):
            self.session.press_action(intent.action)
            self.held_keys.add(_key_name(intent.control))
        elif isinstance(intent, ActionReleased):
            self.session.release_action(intent.action)
            self.held_keys.discard(_key_name(intent.control))
        else:
            return False
        return True


def _key_name(control: str) -> str:
    """``key:left`` -> ``left``, ``gamepad:dpad_left`` -> ``dpad_left`` (the legend's names)."""
    return control.split(":", 1)[1]
