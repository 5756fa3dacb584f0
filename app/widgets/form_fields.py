"""The response widgets of the study's other forms: option chips, a text box, a number field, a ranking list.

Each knows where it is, what a click there means and how to draw a given state;
none keeps the answer (``app.forms.FormState`` does), so drawing changes nothing.

- ``ChoiceRow``: a single choice as labelled chips in rows (the same interface as
  ``scales.BoxScale``: ``values``, ``centre``, ``value_at``, a cursor that is not an answer).
- ``TextBox``: free text, wrapped over its lines, with a character count and a caret;
  ``typed`` / ``erased`` apply keys within the character limit.
- ``Checkbox``: a labelled box ("Prefer not to say").
- ``RankingList``: entries in rank order, one highlighted, one picked up while moved;
  ``index_at`` says which row a point is on (for dragging).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import pygame

from app import theme
from app.theme import FontBook
from app.widgets.text import draw_line, fit, wrap
from study_protocol import texts

CHIP_HEIGHT = 40
CHIP_GAP = 12


def chip_width(fonts: FontBook, label: str) -> int:
    """The width of the chip of ``label`` (a digit key hint, the label, padding)."""
    return fonts.width(label, theme.SMALL) + 58


def chip_rows(fonts: FontBook, labels: Sequence[str], width: int) -> int:
    """How many rows of chips ``labels`` need within ``width`` pixels."""
    rows, x = 1, 0
    for label in labels:
        w = chip_width(fonts, label)
        if x and x + w > width:
            rows, x = rows + 1, 0
        x += w + CHIP_GAP
    return rows


@dataclass(frozen=True)
class ChoiceRow:
    """Options 1..n as chips laid out left to right in ``rect``, wrapping to new rows."""

    labels: tuple[str, ...]
    rect: pygame.Rect
    fonts: FontBook

    @property
    def values(self) -> tuple[int, ...]:
        """The answers (1-based option positions)."""
        return tuple(range(1, len(self.labels) + 1))

    def option_rect(self, value: int) -> pygame.Rect:
        """The chip of option ``value``."""
        x, y = self.rect.left, self.rect.top
        for index, label in enumerate(self.labels, start=1):
            width = chip_width(self.fonts, label)
            if x > self.rect.left and x + width > self.rect.right:
                x, y = self.rect.left, y + CHIP_HEIGHT + CHIP_GAP
            if index == value:
                return pygame.Rect(x, y, width, CHIP_HEIGHT)
            x += width + CHIP_GAP
        raise ValueError(f"expected an option between 1 and {len(self.labels)}, got {value}")

    def centre(self, value: int) -> tuple[int, int]:
        """Screen point of option ``value`` (where a click selects it)."""
        return self.option_rect(value).center

    def value_at(self, pos: tuple[int, int]) -> int | None:
        """The option whose chip contains ``pos``."""
        return next((v for v in self.values if self.option_rect(v).collidepoint(pos)), None)

    def draw(self, surface: pygame.Surface, *, selected: int | None, cursor: int | None, focused: bool) -> None:
        """The chips: the chosen one filled, the cursor outlined (when focused), digit keys as hints."""
        for value, label in zip(self.values, self.labels, strict=True):
            rect = self.option_rect(value)
            chosen = value == selected
            pygame.draw.rect(surface, theme.ACCENT_DARK if chosen else theme.PANEL, rect, border_radius=20)
            edge, width = (theme.FOCUS, 3) if focused and value == cursor else (theme.PANEL_EDGE, 2)
            if chosen and not (focused and value == cursor):
                edge = theme.ACCENT
            pygame.draw.rect(surface, edge, rect, width=width, border_radius=20)
            dot = (rect.left + 20, rect.centery)
            pygame.draw.circle(surface, theme.TEXT if chosen else theme.MUTED, dot, 8, width=0 if chosen else 2)
            draw_line(surface, self.fonts, label, (rect.left + 36, rect.centery), theme.SMALL, anchor="midleft")


@dataclass(frozen=True)
class TextBox:
    """A box for free text of at most ``max_length`` characters, wrapped over ``lines`` lines."""

    rect: pygame.Rect
    max_length: int
    lines: int = 1

    def typed(self, text: str, typed: str) -> str:
        """``text`` after typing ``typed``, cut at the character limit (what does not fit is not taken)."""
        return (text + typed)[: self.max_length]

    def erased(self, text: str) -> str:
        """``text`` after one backspace."""
        return text[:-1]

    def shown_lines(self, fonts: FontBook, text: str) -> list[str]:
        """The last ``lines`` lines of ``text`` wrapped to the box (the caret's end stays in sight)."""
        wrapped: list[str] = []
        for line in wrap(fonts, text, theme.BODY, self.rect.width - 28):
            while fonts.width(line, theme.BODY) > self.rect.width - 28:  # a word longer than the box: cut it up
                cut = len(line)
                while cut > 1 and fonts.width(line[:cut], theme.BODY) > self.rect.width - 28:
                    cut -= 1
                wrapped.append(line[:cut])
                line = line[cut:]
            wrapped.append(line)
        return wrapped[-self.lines :]

    def draw(
        self,
        surface: pygame.Surface,
        fonts: FontBook,
        text: str,
        *,
        focused: bool,
        placeholder: str = "",
        disabled: bool = False,
    ) -> None:
        """The box, its text (or the greyed placeholder), the caret when focused and the characters left."""
        pygame.draw.rect(surface, theme.PANEL, self.rect, border_radius=8)
        edge = theme.FOCUS if focused else theme.PANEL_EDGE
        pygame.draw.rect(surface, edge, self.rect, width=3 if focused else 1, border_radius=8)
        step = fonts.line_height(theme.BODY)
        top = self.rect.top + 10
        if not text:  # the placeholder stands after the caret
            draw_line(surface, fonts, placeholder, (self.rect.left + 20, top), theme.BODY, theme.MUTED)
            last = pygame.Rect(self.rect.left + 14, top, 0, step)
        else:
            colour = theme.DISABLED if disabled else theme.TEXT
            last = pygame.Rect(self.rect.left + 14, top, 0, step)
            for index, line in enumerate(self.shown_lines(fonts, text)):
                last = draw_line(surface, fonts, line, (self.rect.left + 14, top + index * step), theme.BODY, colour)
        if focused and not disabled:
            x = last.right + 2
            pygame.draw.line(surface, theme.TEXT, (x, last.top + 2), (x, last.top + step - 4), 2)
        count = f"{len(text)} / {self.max_length}"
        draw_line(
            surface, fonts, count, (self.rect.right, self.rect.bottom + 4), theme.TINY, theme.MUTED, anchor="topright"
        )


@dataclass(frozen=True)
class Checkbox:
    """A square box and its label ("Prefer not to say")."""

    rect: pygame.Rect
    """The box and its label together (where a click toggles it)."""
    label: str

    def contains(self, pos: tuple[int, int]) -> bool:
        """Whether ``pos`` toggles the box."""
        return self.rect.collidepoint(pos)

    def draw(self, surface: pygame.Surface, fonts: FontBook, *, checked: bool, focused: bool) -> None:
        """The box (ticked when checked) and its label; a focus ring when focused."""
        box = pygame.Rect(self.rect.left, self.rect.centery - 13, 26, 26)
        pygame.draw.rect(surface, theme.PANEL, box, border_radius=5)
        pygame.draw.rect(
            surface, theme.FOCUS if focused else theme.PANEL_EDGE, box, width=3 if focused else 2, border_radius=5
        )
        if checked:
            pygame.draw.lines(
                surface,
                theme.ACCENT,
                False,
                [(box.left + 6, box.centery), (box.left + 11, box.bottom - 7), (box.right - 5, box.top + 6)],
                4,
            )
        draw_line(surface, fonts, self.label, (box.right + 10, box.centery), theme.SMALL, anchor="midleft")


ROW_HEIGHT = 46


@dataclass(frozen=True)
class RankingList:
    """``n`` entries in rank order, one row each, from ``rect.top``."""

    n: int
    rect: pygame.Rect

    def row_rect(self, index: int) -> pygame.Rect:
        """The row of rank ``index + 1``."""
        return pygame.Rect(self.rect.left, self.rect.top + index * ROW_HEIGHT, self.rect.width, ROW_HEIGHT - 6)

    def index_at(self, pos: tuple[int, int]) -> int | None:
        """The row under ``pos``, or None off the list."""
        for index in range(self.n):
            if self.row_rect(index).collidepoint(pos):
                return index
        return None

    def slot_at(self, y: int) -> int:
        """The row a dragged entry goes to at height ``y`` (clamped to the list)."""
        return min(max((y - self.rect.top) // ROW_HEIGHT, 0), self.n - 1)

    def centre(self, index: int) -> tuple[int, int]:
        """The middle of row ``index`` (where a drag takes or drops an entry)."""
        return self.row_rect(index).center

    def draw(
        self,
        surface: pygame.Surface,
        fonts: FontBook,
        labels: Sequence[str],
        *,
        cursor: int | None,
        grabbed: bool,
        focused: bool,
    ) -> None:
        """Rank numbers and labels; the highlighted row outlined, a picked-up row filled with arrows beside it."""
        for index, label in enumerate(labels):
            rect = self.row_rect(index)
            lifted = grabbed and index == cursor
            pygame.draw.rect(surface, theme.ACCENT_DARK if lifted else theme.PANEL, rect, border_radius=8)
            highlighted = index == cursor and (focused or grabbed)
            edge, width = (theme.FOCUS, 3) if highlighted else (theme.PANEL_EDGE, 1)
            pygame.draw.rect(surface, edge, rect, width=width, border_radius=8)
            draw_line(
                surface,
                fonts,
                f"{index + 1}.",
                (rect.left + 16, rect.centery),
                theme.BODY,
                theme.ACCENT,
                bold=True,
                anchor="midleft",
            )
            shown = fit(fonts, label, theme.BODY, rect.width - 170)
            draw_line(surface, fonts, shown, (rect.left + 60, rect.centery), theme.BODY, anchor="midleft")
            grip = texts.RANKING_MOVING if lifted else texts.RANKING_GRIP
            draw_line(
                surface, fonts, grip, (rect.right - 16, rect.centery), theme.SMALL, theme.MUTED, anchor="midright"
            )
