"""Text on screen: word wrapping, aligned single lines and paragraphs."""

from __future__ import annotations

from typing import Literal

import pygame

from app.theme import TEXT, Colour, FontBook

Anchor = Literal["topleft", "midtop", "topright", "center", "midleft", "midright", "midbottom"]


def wrap(fonts: FontBook, text: str, size: int, width: int, bold: bool = False) -> list[str]:
    """``text`` broken into lines no wider than ``width`` (a single word wider than that stays whole)."""
    lines: list[str] = []
    for paragraph in text.split("\n"):
        words = paragraph.split()
        if not words:
            lines.append("")
            continue
        line = words[0]
        for word in words[1:]:
            candidate = f"{line} {word}"
            if fonts.width(candidate, size, bold) <= width:
                line = candidate
            else:
                lines.append(line)
                line = word
        lines.append(line)
    return lines


def fit(fonts: FontBook, text: str, size: int, width: int, bold: bool = False) -> str:
    """``text`` cut (with "...") to fit ``width`` pixels."""
    if fonts.width(text, size, bold) <= width:
        return text
    while text and fonts.width(text + "...", size, bold) > width:
        text = text[:-1]
    return text.rstrip() + "..."


def draw_line(
    surface: pygame.Surface,
    fonts: FontBook,
    text: str,
    pos: tuple[int, int],
    size: int,
    colour: Colour = TEXT,
    *,
    bold: bool = False,
    anchor: Anchor = "topleft",
) -> pygame.Rect:
    """Draw one line with ``anchor`` at ``pos``; the rectangle it covers."""
    rendered = fonts.render(text, size, colour, bold)
    rect = rendered.get_rect(**{anchor: pos})
    surface.blit(rendered, rect)
    return rect


def draw_paragraph(
    surface: pygame.Surface,
    fonts: FontBook,
    text: str,
    rect: pygame.Rect,
    size: int,
    colour: Colour = TEXT,
    *,
    bold: bool = False,
    align: Literal["left", "center"] = "left",
    spacing: float = 1.15,
) -> int:
    """Draw wrapped ``text`` inside ``rect`` from its top; the y just below the last line."""
    step = int(fonts.line_height(size) * spacing)
    y = rect.top
    for line in wrap(fonts, text, size, rect.width, bold):
        if line:
            if align == "center":
                draw_line(surface, fonts, line, (rect.centerx, y), size, colour, bold=bold, anchor="midtop")
            else:
                draw_line(surface, fonts, line, (rect.left, y), size, colour, bold=bold)
        y += step
    return y


def paragraph_height(
    fonts: FontBook, text: str, width: int, size: int, *, bold: bool = False, spacing: float = 1.15
) -> int:
    """Height ``draw_paragraph`` needs for ``text`` at ``width``."""
    return len(wrap(fonts, text, size, width, bold)) * int(fonts.line_height(size) * spacing)
