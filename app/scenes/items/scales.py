"""The rating scales' item views: the TLX's tick line, a SUS statement beside its boxes, acceptance's adjective pairs.

- ``TickView``: a raw-TLX scale: its name, its question, and a line of 21 ticks
  (0 to 100 in steps of 5) between its two anchors.
- ``MatrixRowView``: a statement with a row of boxes to its right (SUS); a page of
  them has the anchors and the box numbers above the first.
- ``BipolarView``: a row of boxes between two opposite adjectives (the acceptance
  scale); one that also has a statement is laid out as a matrix row
  (``BipolarRowView``).

On the review each shows its label and a small copy of its scale with the answer.
"""

from __future__ import annotations

from functools import cached_property

import pygame

from app import theme
from app.forms import FormState
from app.scenes.items.base import Interaction, PickView, draw_anchors
from app.theme import FontBook
from app.widgets.scales import BoxScale, TickScale
from app.widgets.text import draw_line, draw_paragraph, fit
from questionnaires import Item
from study_protocol import texts

MATRIX_WIDTH = 400
"""Width of the box column of a matrix (SUS) row."""
MATRIX_HEADER = 44
"""The column labels above a matrix page: the two anchors and the box numbers."""


def _review_mini(rect: pygame.Rect) -> pygame.Rect:
    """Where a review row shows the small copy of its scale."""
    return pygame.Rect(rect.right - 420, rect.centery - 12, 300, 24)


def draw_review_header(surface: pygame.Surface, fonts: FontBook, item: Item, rect: pygame.Rect) -> None:
    """The two anchors of a matrix form above its first review row ``rect`` (over the small scales)."""
    mini = pygame.Rect(rect.right - 420, 0, 300, 24)
    y = rect.top - 16
    draw_line(surface, fonts, item.left_anchor, (mini.left, y), theme.TINY, theme.MUTED, anchor="midleft")
    draw_line(surface, fonts, item.right_anchor, (mini.right, y), theme.TINY, theme.MUTED, anchor="midright")


class _ScaleView(PickView):
    """A rating scale's item: its review row is its label cut short and the small scale with the answer."""

    def draw_review(self, surface: pygame.Surface, rect: pygame.Rect, text: str, form: FormState) -> None:
        fonts = self.frame.fonts
        shown = fit(fonts, text, theme.SMALL, 620)
        draw_line(surface, fonts, shown, (self.frame.left, rect.centery), theme.SMALL, anchor="midleft")
        self._draw_mini(surface, _review_mini(rect), form.answers.get(self.item.id))

    def _draw_mini(self, surface: pygame.Surface, mini: pygame.Rect, answer) -> None:
        """The small scale of the review, with the answer."""
        BoxScale(tuple(self.item.response.values), mini, box=24).draw(
            surface, self.frame.fonts, selected=answer, cursor=None, focused=False
        )


class TickView(_ScaleView):
    """A raw-TLX scale: its name as a heading, its question, the tick line between its anchors."""

    gap = 14

    @property
    def question(self) -> str:
        """The question, never numbered: the scale's name heads it."""
        return self.item.text

    @cached_property
    def height(self) -> int:
        return 34 + self.text_height + 46

    @cached_property
    def widget(self) -> TickScale:
        frame = self.frame
        line_y = self.top + 34 + self.text_height + 22
        return TickScale(
            tuple(self.item.response.values), pygame.Rect(frame.left + 130, line_y - 14, frame.width - 260, 28)
        )

    def draw(self, surface: pygame.Surface, form: FormState, ui: Interaction, *, focused: bool) -> None:
        fonts, item, left = self.frame.fonts, self.item, self.frame.left
        top = self.rect.top + 4
        heading = item.label or texts.item_name(item.number)
        draw_line(surface, fonts, heading, (left, top), theme.HEADING, bold=True)
        draw_paragraph(
            surface, fonts, item.text, pygame.Rect(left, top + 34, self.frame.width, 60), theme.BODY, spacing=1.0
        )
        self.widget.draw(surface, selected=form.answers.get(item.id), cursor=form.cursor(item.id), focused=focused)
        draw_anchors(surface, fonts, item, self.widget.rect, gap=20, size=theme.SMALL, colour=theme.MUTED)

    def _draw_mini(self, surface: pygame.Surface, mini: pygame.Rect, answer) -> None:
        TickScale(tuple(self.item.response.values), mini).draw(surface, selected=answer, cursor=None, focused=False)


class MatrixRowView(_ScaleView):
    """A statement with a row of boxes to its right (SUS); a page of them has column labels above."""

    gap = 12
    header_height = MATRIX_HEADER

    @property
    def text_width(self) -> int:
        return self.frame.width - MATRIX_WIDTH - 40

    @cached_property
    def height(self) -> int:
        return max(self.text_height, 40) + 8

    @property
    def _boxes_left(self) -> int:
        return self.frame.left + self.frame.width - MATRIX_WIDTH

    @cached_property
    def widget(self) -> BoxScale:
        return BoxScale(
            tuple(self.item.response.values),
            pygame.Rect(self._boxes_left, self.top, MATRIX_WIDTH, self.height - 4),
            box=38,
        )

    def draw(self, surface: pygame.Surface, form: FormState, ui: Interaction, *, focused: bool) -> None:
        fonts, item, rect = self.frame.fonts, self.item, self.rect
        text_top = rect.top + 4 + (rect.height - 4 - self.text_height) // 2
        draw_paragraph(
            surface,
            fonts,
            f"{item.number}. {item.text}",
            pygame.Rect(self.frame.left, text_top, self.text_width, 80),
            theme.BODY,
            spacing=1.0,
        )
        self.widget.draw(
            surface, fonts, selected=form.answers.get(item.id), cursor=form.cursor(item.id), focused=focused
        )

    def draw_header(self, surface: pygame.Surface, y: int) -> None:
        """The anchors over the first and last boxes (SUS labels only its two ends) and the box numbers."""
        fonts, item = self.frame.fonts, self.item
        values = item.response.values
        scale = BoxScale(tuple(values), pygame.Rect(self._boxes_left, 0, MATRIX_WIDTH, 40), box=38)
        first, last = values[0], values[-1]
        draw_line(surface, fonts, item.left_anchor, (scale.option_rect(first).left, y), theme.SMALL, theme.MUTED)
        draw_line(
            surface,
            fonts,
            item.right_anchor,
            (scale.option_rect(last).right, y),
            theme.SMALL,
            theme.MUTED,
            anchor="topright",
        )
        for value in values:
            draw_line(
                surface, fonts, str(value), (scale.centre(value)[0], y + 22), theme.TINY, theme.MUTED, anchor="midtop"
            )


def _draw_review_left_anchor(view: _ScaleView, surface: pygame.Surface, rect: pygame.Rect) -> None:
    """A bipolar item's left adjective before its small review scale."""
    draw_anchors(
        surface,
        view.frame.fonts,
        view.item,
        _review_mini(rect),
        gap=10,
        size=theme.TINY,
        colour=theme.MUTED,
        right=False,
    )


class BipolarRowView(MatrixRowView):
    """A bipolar item with a statement: a matrix row whose review also names its left adjective."""

    def draw_review(self, surface: pygame.Surface, rect: pygame.Rect, text: str, form: FormState) -> None:
        super().draw_review(surface, rect, text, form)
        _draw_review_left_anchor(self, surface, rect)


class BipolarView(_ScaleView):
    """A row of boxes in the middle of the page between two opposite adjectives (acceptance)."""

    gap = 6

    @classmethod
    def variant(cls, item: Item) -> type[_ScaleView]:
        """This view, or ``BipolarRowView`` for an item with a statement."""
        return BipolarRowView if item.text else cls

    @cached_property
    def height(self) -> int:
        return 40

    @cached_property
    def widget(self) -> BoxScale:
        centre = self.frame.left + self.frame.width // 2
        return BoxScale(tuple(self.item.response.values), pygame.Rect(centre - 170, self.top, 340, 36), box=36)

    def draw(self, surface: pygame.Surface, form: FormState, ui: Interaction, *, focused: bool) -> None:
        fonts, item = self.frame.fonts, self.item
        self.widget.draw(
            surface, fonts, selected=form.answers.get(item.id), cursor=form.cursor(item.id), focused=focused
        )
        draw_anchors(surface, fonts, item, self.widget.rect, gap=24, size=theme.BODY)

    def draw_review(self, surface: pygame.Surface, rect: pygame.Rect, text: str, form: FormState) -> None:
        super().draw_review(surface, rect, text, form)
        _draw_review_left_anchor(self, surface, rect)
