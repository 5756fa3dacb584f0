"""A one-line text field (the participant id): typed text, erase, a caret when focused."""

from __future__ import annotations

from dataclasses import dataclass

import pygame

from app import theme
from app.theme import FontBook
from app.widgets.text import draw_line


@dataclass(frozen=True)
class TextField:
    """Where the field is and how long its text may be."""

    rect: pygame.Rect
    max_length: int = 32

    def typed(self, text: str, typed: str) -> str:
        """``text`` after typing ``typed`` (cut at ``max_length``)."""
        return (text + typed)[: self.max_length]

    def erased(self, text: str) -> str:
        """``text`` after one backspace."""
        return text[:-1]

    def draw(
        self, surface: pygame.Surface, fonts: FontBook, text: str, *, focused: bool, placeholder: str = ""
    ) -> None:
        """The field with its text (or the greyed placeholder) and a caret when focused."""
        pygame.draw.rect(surface, theme.PANEL, self.rect, border_radius=8)
        pygame.draw.rect(
            surface, theme.FOCUS if focused else theme.PANEL_EDGE, self.rect, width=3 if focused else 1, border_radius=8
        )
        shown, colour = (text, theme.TEXT) if text else (placeholder, theme.MUTED)
        rect = draw_line(
            surface, fonts, shown, (self.rect.left + 14, self.rect.centery), theme.HEADING, colour, anchor="midleft"
        )
        if focused:
            x = rect.right + 2 if text else self.rect.left + 14
            pygame.draw.line(surface, theme.TEXT, (x, self.rect.top + 10), (x, self.rect.bottom - 10), 2)
