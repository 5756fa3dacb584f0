"""Overlays over the current scene: the experimenter's pause and the confirmation of closing the window.

While an overlay is open the scene underneath gets no intents and no time
(its session clock stops), but it is still drawn.
"""

from __future__ import annotations

import pygame

from app import theme
from app.intents import Cancel, Intent
from app.scenes.base import ButtonScene, Outcome, SceneContext
from app.widgets.button import Button, pair_under
from app.widgets.text import draw_line, draw_paragraph
from study_protocol import texts


def _shade(surface: pygame.Surface) -> None:
    shade = pygame.Surface(surface.get_size(), pygame.SRCALPHA)
    shade.fill(theme.OVERLAY)
    surface.blit(shade, (0, 0))


class PauseOverlay(ButtonScene):
    """ "Paused by the experimenter"; the pause combination (or Resume) ends it."""

    name = "pause"
    opaque = False

    def __init__(self, ctx: SceneContext, pause_keys: str = "Ctrl+P") -> None:
        super().__init__(ctx)
        self.pause_keys = pause_keys
        self.focus = "resume"

    def buttons(self) -> list[Button]:
        rect = pygame.Rect(0, 0, 220, 54)
        rect.center = (self.ctx.size[0] // 2, self.ctx.size[1] // 2 + 70)
        return [Button("resume", texts.RESUME, rect, primary=True)]

    def on_button(self, key: str) -> None:
        self.finish(Outcome.DONE)

    def on_draw(self, surface: pygame.Surface) -> None:
        _shade(surface)
        centre = (self.ctx.size[0] // 2, self.ctx.size[1] // 2)
        draw_line(
            surface,
            self.ctx.fonts,
            texts.PAUSED_TITLE,
            (centre[0], centre[1] - 60),
            theme.TITLE,
            bold=True,
            anchor="center",
        )
        draw_line(
            surface,
            self.ctx.fonts,
            texts.pause_hint(self.pause_keys),
            (centre[0], centre[1] - 10),
            theme.BODY,
            theme.MUTED,
            anchor="center",
        )
        self.draw_buttons(surface)

    def screenshot_tags(self) -> tuple[str, ...]:
        return ("pause",)


class ConfirmCloseOverlay(ButtonScene):
    """Closing the window: Keep going (or Escape) returns, Close leaves; nothing recorded is lost either way."""

    name = "confirm-close"
    opaque = False

    def __init__(self, ctx: SceneContext, detail: str) -> None:
        super().__init__(ctx)
        self.detail = detail
        self.focus = "stay"

    def _card(self) -> pygame.Rect:
        rect = pygame.Rect(0, 0, 680, 300)
        rect.center = (self.ctx.size[0] // 2, self.ctx.size[1] // 2)
        return rect

    def buttons(self) -> list[Button]:
        card = self._card()
        stay, leave = pair_under(card, 240, 26)
        return [Button("stay", texts.KEEP_GOING, stay, primary=True), Button("close", texts.CLOSE_APP, leave)]

    def on_intent(self, intent: Intent) -> None:
        if isinstance(intent, Cancel):
            self.finish(Outcome.BACK)
            return
        self.handle_buttons(intent)

    def on_button(self, key: str) -> None:
        self.finish(Outcome.QUIT if key == "close" else Outcome.BACK)

    def on_draw(self, surface: pygame.Surface) -> None:
        _shade(surface)
        card = self._card()
        pygame.draw.rect(surface, theme.PANEL, card, border_radius=16)
        pygame.draw.rect(surface, theme.PANEL_EDGE, card, width=2, border_radius=16)
        draw_line(
            surface,
            self.ctx.fonts,
            texts.CLOSE_APP_TITLE,
            (card.centerx, card.top + 28),
            theme.HEADING,
            bold=True,
            anchor="midtop",
        )
        draw_line(
            surface,
            self.ctx.fonts,
            texts.CLOSE_APP_NOTE,
            (card.centerx, card.top + 66),
            theme.SMALL,
            theme.MUTED,
            anchor="midtop",
        )
        draw_paragraph(
            surface,
            self.ctx.fonts,
            self.detail,
            pygame.Rect(card.left + 40, card.top + 98, card.width - 80, 110),
            theme.BODY,
            align="center",
        )
        self.draw_buttons(surface)

    def screenshot_tags(self) -> tuple[str, ...]:
        return ("confirm-close",)
