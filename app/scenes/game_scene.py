"""What the practice and teaching screens share: the game layout, the cached game image, and a
session that starts on enter and is interrupted if the scene is left before it is over."""

from __future__ import annotations

from typing import Any

import pygame

from app.scenes.base import ButtonScene, SceneContext
from app.scenes.game_layout import GameLayout
from app.widgets.game_view import image_surface


class GameScene(ButtonScene):
    """A scene that shows a live session's game (``session`` has start, over, interrupt and game)."""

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
