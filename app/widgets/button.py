"""Buttons: a label in a rounded rectangle that a click or Enter (when focused) activates."""

from __future__ import annotations

from dataclasses import dataclass

import pygame

from app import theme
from app.theme import FontBook
from app.widgets.text import draw_line


@dataclass(frozen=True)
class Button:
    """A button's identity, place and label; whether it is enabled is decided by the scene."""

    key: str
    """What the scene calls it ("next", "submit", "agree"...)."""
    label: str
    rect: pygame.Rect
    primary: bool = False
    """Drawn in the accent colour (the main way forward)."""

    def contains(self, pos: tuple[int, int]) -> bool:
        """Whether ``pos`` is on the button."""
        return self.rect.collidepoint(pos)

    def draw(
        self,
        surface: pygame.Surface,
        fonts: FontBook,
        *,
        enabled: bool = True,
        focused: bool = False,
        hovered: bool = False,
    ) -> None:
        """Draw the button in its state."""
        if not enabled:
            fill, text = theme.PANEL, theme.DISABLED
        elif self.primary:
            fill, text = (theme.ACCENT if hovered else theme.ACCENT_DARK), theme.TEXT
        else:
            fill, text = (theme.PANEL_EDGE if hovered else theme.KEYCAP), theme.TEXT
        pygame.draw.rect(surface, fill, self.rect, border_radius=10)
        edge = theme.FOCUS if focused and enabled else theme.PANEL_EDGE
        pygame.draw.rect(surface, edge, self.rect, width=3 if focused and enabled else 1, border_radius=10)
        draw_line(surface, fonts, self.label, self.rect.center, theme.BODY, text, bold=True, anchor="center")


def button_row(
    keys_labels: list[tuple[str, str, bool]], *, right: int, y: int, height: int = 52, gap: int = 20, fonts: FontBook
) -> list[Button]:
    """Buttons laid out right to left ending at ``right``, each as wide as its label needs."""
    buttons: list[Button] = []
    x = right
    for key, label, primary in reversed(keys_labels):
        width = max(150, fonts.width(label, theme.BODY, bold=True) + 48)
        x -= width
        buttons.append(Button(key, label, pygame.Rect(x, y, width, height), primary))
        x -= gap
    return list(reversed(buttons))


def pair_under(card: pygame.Rect, width: int, margin: int, *, height: int = 54) -> tuple[pygame.Rect, pygame.Rect]:
    """The rects of two buttons side by side at the bottom of ``card`` (a confirmation's two choices).

    Each is ``width`` by ``height``; they stand 10 px either side of the card's centre line,
    their bottoms ``margin`` above the card's.
    """
    left = pygame.Rect(0, 0, width, height)
    left.bottomright = (card.centerx - 10, card.bottom - margin)
    right = pygame.Rect(0, 0, width, height)
    right.bottomleft = (card.centerx + 10, card.bottom - margin)
    return left, right
