"""Text pages with buttons: the layout shared by consent, instructions, breaks and the end.

``PageScene`` draws a title, a wrapped body and a row of buttons at the bottom
right; ``MessageScene`` is a page with one button (the end of the study, a
withdrawal, a participant who has finished already).
"""

from __future__ import annotations

import pygame

from app import theme
from app.intents import Cancel, Intent
from app.scenes.base import ButtonScene, Outcome, SceneContext
from app.widgets.button import Button, button_row
from app.widgets.text import draw_line, draw_paragraph
from study_protocol import texts

MARGIN = 80


class PageScene(ButtonScene):
    """Title, body text and buttons; the main (primary) button has the keyboard focus when the page opens."""

    title: str = ""
    body: str = ""
    focus_main_button: bool = True
    """Enter presses the main button at once (the consent form turns this off)."""

    def on_enter(self) -> None:
        if self.focus_main_button and self.focus is None:
            self.focus = next((key for key, _, primary in self.button_specs() if primary), None)

    def content_rect(self) -> pygame.Rect:
        """Where the body goes."""
        width, height = self.ctx.size
        return pygame.Rect(MARGIN, 130, width - 2 * MARGIN, height - 130 - 120)

    def button_specs(self) -> list[tuple[str, str, bool]]:
        """(key, label, primary) of the buttons, left to right."""
        return [("continue", texts.CONTINUE, True)]

    def buttons(self) -> list[Button]:
        width, height = self.ctx.size
        return button_row(self.button_specs(), right=width - MARGIN, y=height - 96, fonts=self.ctx.fonts)

    def on_draw(self, surface: pygame.Surface) -> None:
        draw_line(surface, self.ctx.fonts, self.title, (MARGIN, 52), theme.TITLE, bold=True)
        pygame.draw.line(surface, theme.PANEL_EDGE, (MARGIN, 108), (self.ctx.size[0] - MARGIN, 108), 2)
        self.draw_body(surface, self.content_rect())
        self.draw_buttons(surface)

    def draw_body(self, surface: pygame.Surface, rect: pygame.Rect) -> None:
        """The body; pages with more than text override this."""
        draw_paragraph(surface, self.ctx.fonts, self.body, rect, theme.BODY)


class MessageScene(PageScene):
    """A page with a message and one button that ends the scene with ``outcome``."""

    name = "message"

    def __init__(
        self,
        ctx: SceneContext,
        title: str,
        body: str,
        *,
        button: str = texts.CLOSE,
        outcome: Outcome = Outcome.DONE,
        confirm_close: bool = False,
        name: str = "message",
    ) -> None:
        super().__init__(ctx)
        self.title = title
        self.body = body
        self._button = button
        self._outcome = outcome
        self.confirm_close = confirm_close  # an instance setting: the end screen closes without asking
        self.name = name

    def button_specs(self) -> list[tuple[str, str, bool]]:
        return [("close", self._button, True)]

    def on_button(self, key: str) -> None:
        self.finish(self._outcome)

    def on_intent(self, intent: Intent) -> None:
        if isinstance(intent, Cancel) and not self.confirm_close:
            self.finish(self._outcome)
            return
        super().on_intent(intent)
