"""The questionnaires' response widgets: a row of boxes (SUS, acceptance) and the 21-tick TLX line.

Both know where each answer sits on screen (``centre``), which answer a click
means (``value_at``) and how to draw an item with its answer (filled), the
keyboard cursor (a hollow outline, which is not an answer) and focus. Nothing
is selected until the participant selects it: there are no default answers.
"""

from __future__ import annotations

from dataclasses import dataclass

import pygame

from app import theme
from app.theme import FontBook
from app.widgets.text import draw_line


@dataclass(frozen=True)
class BoxScale:
    """``len(values)`` square boxes spread evenly over ``rect`` (values left to right)."""

    values: tuple[int, ...]
    rect: pygame.Rect
    box: int = 40

    def option_rect(self, value: int) -> pygame.Rect:
        """The box of ``value``."""
        index = self.values.index(value)
        n = len(self.values)
        step = (self.rect.width - self.box) / max(n - 1, 1)
        x = self.rect.left + round(index * step)
        return pygame.Rect(x, self.rect.centery - self.box // 2, self.box, self.box)

    def centre(self, value: int) -> tuple[int, int]:
        """Screen point of ``value`` (where a click selects it)."""
        return self.option_rect(value).center

    def value_at(self, pos: tuple[int, int]) -> int | None:
        """The value whose box (slightly enlarged) contains ``pos``."""
        for value in self.values:
            if self.option_rect(value).inflate(10, 10).collidepoint(pos):
                return value
        return None

    def draw(
        self,
        surface: pygame.Surface,
        fonts: FontBook,
        *,
        selected: int | None,
        cursor: int | None,
        focused: bool,
        numbers: bool = False,
    ) -> None:
        """Boxes, the selected one filled, the cursor outlined, numbers above when asked."""
        for value in self.values:
            rect = self.option_rect(value)
            pygame.draw.rect(surface, theme.PANEL, rect, border_radius=6)
            if value == selected:
                pygame.draw.rect(surface, theme.ACCENT, rect.inflate(-10, -10), border_radius=4)
            edge, width = theme.PANEL_EDGE, 2
            if focused and value == cursor:
                edge, width = theme.FOCUS, 3
            pygame.draw.rect(surface, edge, rect, width=width, border_radius=6)
            if numbers:
                draw_line(
                    surface,
                    fonts,
                    str(value),
                    (rect.centerx, rect.top - 4),
                    theme.TINY,
                    theme.MUTED,
                    anchor="midbottom",
                )


@dataclass(frozen=True)
class TickScale:
    """The TLX line: ticks for ``values`` from ``rect.left`` to ``rect.right`` (21 for 0..100 by 5)."""

    values: tuple[int, ...]
    rect: pygame.Rect

    def centre(self, value: int) -> tuple[int, int]:
        """Screen point of the tick of ``value``."""
        index = self.values.index(value)
        x = self.rect.left + round(index * self.rect.width / (len(self.values) - 1))
        return (x, self.rect.centery)

    def value_at(self, pos: tuple[int, int]) -> int | None:
        """The nearest tick to ``pos`` when it lies on (or close to) the line."""
        band = self.rect.inflate(24, 16)
        if not band.collidepoint(pos):
            return None
        return min(self.values, key=lambda v: abs(self.centre(v)[0] - pos[0]))

    def draw(self, surface: pygame.Surface, *, selected: int | None, cursor: int | None, focused: bool) -> None:
        """The line with its ticks (the middle and the ends longer), the mark and the cursor."""
        y = self.rect.centery
        pygame.draw.line(surface, theme.MUTED, (self.rect.left, y), (self.rect.right, y), 2)
        middle = len(self.values) // 2
        for index, value in enumerate(self.values):
            x, _ = self.centre(value)
            half = 14 if index in (0, middle, len(self.values) - 1) else 9
            pygame.draw.line(surface, theme.MUTED, (x, y - half), (x, y + half), 2)
        if focused and cursor is not None and cursor != selected:
            pygame.draw.circle(surface, theme.FOCUS, self.centre(cursor), 11, width=3)
        if selected is not None:
            centre = self.centre(selected)
            pygame.draw.circle(surface, theme.ACCENT, centre, 10)
            pygame.draw.circle(surface, theme.FOCUS if focused else theme.TEXT, centre, 11, width=2)
