"""Colours, type sizes and fonts of every screen, in one place.

Fonts: DejaVu Sans when the system has it (clear at small sizes, with arrows
and accents), else pygame's bundled default font, so the app runs anywhere.
``FontBook`` caches fonts by size and rendered lines by their text and colour;
the cache is invisible to scenes (drawing the same screen twice gives the same
pixels).
"""

from __future__ import annotations

from collections import OrderedDict

import pygame

Colour = tuple[int, int, int]

BACKGROUND: Colour = (24, 26, 33)
PANEL: Colour = (36, 39, 48)
PANEL_EDGE: Colour = (62, 66, 80)
QUERY_WINDOW: Colour = (8, 8, 10)
"""The dark window beside the game (Fig. 4)."""
TEXT: Colour = (232, 234, 240)
MUTED: Colour = (150, 156, 172)
ACCENT: Colour = (94, 162, 255)
ACCENT_DARK: Colour = (48, 92, 160)
FOCUS: Colour = (255, 200, 64)
GOOD: Colour = (92, 200, 120)
BAD: Colour = (236, 96, 96)
WARNING: Colour = (240, 170, 60)
SMILEY: Colour = (255, 212, 40)
SMILEY_EDGE: Colour = (180, 130, 0)
KEYCAP: Colour = (58, 62, 76)
KEYCAP_EDGE: Colour = (110, 116, 134)
DISABLED: Colour = (80, 84, 96)
OVERLAY: tuple[int, int, int, int] = (10, 10, 14, 200)

TITLE = 34
HEADING = 26
BODY = 21
SMALL = 17
TINY = 14

_FONT_NAMES = "dejavusans,freesans,liberationsans,arial"


class FontBook:
    """Fonts by (size, bold) and rendered text lines, cached."""

    def __init__(self, max_lines: int = 2048) -> None:
        self._fonts: dict[tuple[int, bool], pygame.font.Font] = {}
        self._lines: OrderedDict[tuple[str, int, bool, Colour], pygame.Surface] = OrderedDict()
        self._max_lines = max_lines
        path = pygame.font.match_font(_FONT_NAMES)
        self._path: str | None = path
        self._bold_path: str | None = pygame.font.match_font(_FONT_NAMES, bold=True) or path

    def font(self, size: int, bold: bool = False) -> pygame.font.Font:
        """The font of ``size`` pixels."""
        key = (size, bold)
        if key not in self._fonts:
            path = self._bold_path if bold else self._path
            font = pygame.font.Font(path, size)
            if path is None and bold:
                font.set_bold(True)
            self._fonts[key] = font
        return self._fonts[key]

    def render(self, text: str, size: int, colour: Colour = TEXT, bold: bool = False) -> pygame.Surface:
        """One line of text as a surface (anti-aliased, transparent background)."""
        key = (text, size, bold, colour)
        surface = self._lines.get(key)
        if surface is None:
            surface = self.font(size, bold).render(text, True, colour)
            self._lines[key] = surface
            if len(self._lines) > self._max_lines:
                self._lines.popitem(last=False)
        else:
            self._lines.move_to_end(key)
        return surface

    def width(self, text: str, size: int, bold: bool = False) -> int:
        """Pixel width of ``text``."""
        return self.font(size, bold).size(text)[0]

    def line_height(self, size: int) -> int:
        """Distance between lines of ``size``."""
        return self.font(size).get_linesize()
