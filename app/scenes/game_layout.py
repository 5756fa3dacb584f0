"""The layout of the game screens (practice and teaching): header, game view, side column, banners.

At 1280x720 the game takes the left 640x630 box (Skiing's 160x210 image at
three times its size), the right column holds the dark query window, the
feedback confirmation and the key legend (Fig. 4 of the paper: the game beside
a dark window that shows a smiley when the agent asks).
"""

from __future__ import annotations

from dataclasses import dataclass

import pygame

from app import theme
from app.theme import FontBook
from app.widgets.button import Button
from app.widgets.text import draw_line, draw_paragraph


@dataclass(frozen=True)
class GameLayout:
    """Rectangles of a game screen of ``size``."""

    size: tuple[int, int]

    @property
    def header(self) -> pygame.Rect:
        return pygame.Rect(0, 0, self.size[0], 56)

    @property
    def game_box(self) -> pygame.Rect:
        """Where the game's image is fitted (centred)."""
        width, height = self.size
        box_width = min(640, width // 2)
        return pygame.Rect(40, 68, box_width, height - 68 - 22)

    @property
    def column(self) -> pygame.Rect:
        """The right column."""
        left = self.game_box.right + 40
        return pygame.Rect(left, 68, self.size[0] - left - 40, self.size[1] - 68 - 22)

    @property
    def query_window(self) -> pygame.Rect:
        """The dark window of the smiley."""
        column = self.column
        return pygame.Rect(column.left, column.top, column.width, min(300, column.height // 2 - 40))

    @property
    def confirmation(self) -> pygame.Rect:
        """The line of the feedback confirmation, under the query window."""
        window = self.query_window
        return pygame.Rect(window.left, window.bottom + 10, window.width, 40)

    @property
    def legend_top(self) -> int:
        """Where the legend starts."""
        return self.confirmation.bottom + 14

    def game_rect(self, image_size: tuple[int, int]) -> pygame.Rect:
        """The game image's rectangle, centred in the game box."""
        rect = pygame.Rect((0, 0), image_size)
        rect.center = self.game_box.center
        return rect

    def card(self, width: int = 620, height: int = 300) -> pygame.Rect:
        """A centred card (intro, end of session)."""
        rect = pygame.Rect(0, 0, width, height)
        rect.center = (self.size[0] // 2, self.size[1] // 2)
        return rect

    def card_button(self, key: str, label: str, card: pygame.Rect) -> Button:
        """The card's button, bottom centre."""
        rect = pygame.Rect(0, 0, 220, 54)
        rect.midbottom = (card.centerx, card.bottom - 24)
        return Button(key, label, rect, primary=True)


def draw_header(surface: pygame.Surface, fonts: FontBook, layout: GameLayout, title: str, right: str) -> None:
    """The header bar: a title on the left, time (or state) on the right."""
    pygame.draw.rect(surface, theme.PANEL, layout.header)
    draw_line(surface, fonts, title, (40, layout.header.centery), theme.HEADING, bold=True, anchor="midleft")
    draw_line(
        surface, fonts, right, (layout.size[0] - 40, layout.header.centery), theme.BODY, theme.MUTED, anchor="midright"
    )


def draw_game(surface: pygame.Surface, layout: GameLayout, image: pygame.Surface | None) -> pygame.Rect:
    """The game's frame and image; the image's rectangle."""
    box = layout.game_box
    pygame.draw.rect(surface, (0, 0, 0), box)
    if image is None:
        return box
    rect = layout.game_rect(image.get_size())
    surface.blit(image, rect)
    pygame.draw.rect(surface, theme.PANEL_EDGE, rect.inflate(4, 4), width=2)
    return rect


def draw_banner(surface: pygame.Surface, fonts: FontBook, rect: pygame.Rect, text: str) -> None:
    """A translucent banner across the middle of ``rect`` (between episodes, end of session)."""
    band = pygame.Rect(rect.left, rect.centery - 40, rect.width, 80)
    shade = pygame.Surface(band.size, pygame.SRCALPHA)
    shade.fill((10, 10, 14, 190))
    surface.blit(shade, band)
    draw_line(surface, fonts, text, band.center, theme.HEADING, bold=True, anchor="center")


def draw_card(
    surface: pygame.Surface,
    fonts: FontBook,
    card: pygame.Rect,
    title: str,
    body: str,
    button: Button | None,
    *,
    focused: bool,
    hovered: bool,
) -> None:
    """A modal card over a dimmed screen."""
    shade = pygame.Surface(surface.get_size(), pygame.SRCALPHA)
    shade.fill(theme.OVERLAY)
    surface.blit(shade, (0, 0))
    pygame.draw.rect(surface, theme.PANEL, card, border_radius=16)
    pygame.draw.rect(surface, theme.PANEL_EDGE, card, width=2, border_radius=16)
    draw_line(surface, fonts, title, (card.centerx, card.top + 28), theme.HEADING, bold=True, anchor="midtop")
    draw_paragraph(
        surface,
        fonts,
        body,
        pygame.Rect(card.left + 36, card.top + 80, card.width - 72, card.height - 170),
        theme.BODY,
        align="center",
    )
    if button is not None:
        button.draw(surface, fonts, focused=focused, hovered=hovered)
