"""A questionnaire on screen (SUS, raw TLX, acceptance): pages of items, a review, then submit.

Mouse: click a box or a tick to answer, click the buttons. Keyboard: Up / Down
or Tab move between the items and the buttons, Left / Right move the cursor
(a hollow mark, not an answer) or change an answer, Enter / Space commits the
cursor, digits 1-5 pick a box. Nothing is pre-selected, every item is required
(a page must be complete before the next), and a review of all answers comes
before Submit; any answer can be changed from there. The TLX uses one widget
for all six scales: a line of 21 ticks, 0 to 100 in steps of 5.

The logic of answering lives in ``app.forms.FormState``; this module lays the
items out and draws them.
"""

from __future__ import annotations

from dataclasses import dataclass

import pygame

from app import theme
from app.forms import FormState, paginate
from app.intents import Choose, Confirm, FocusNext, Intent, Navigate, PointerPressed, PointerReleased
from app.scenes.base import ButtonScene, Outcome, SceneContext
from app.theme import Colour, FontBook
from app.widgets.button import Button, button_row
from app.widgets.scales import BoxScale, TickScale
from app.widgets.text import draw_line, draw_paragraph, fit, paragraph_height
from questionnaires import BipolarResponse, Instrument, Item, TickScaleResponse

MARGIN = 80
TOP = 160
FOOTER = 100
MATRIX_WIDTH = 400
"""Width of the box column of a matrix (SUS) row."""
MATRIX_HEADER = 44
"""The column labels above a matrix page: the two anchors and the box numbers."""


@dataclass(frozen=True)
class ItemLayout:
    """Where an item is drawn on its page."""

    item: Item
    rect: pygame.Rect
    """The whole item (its focus highlight)."""
    scale: BoxScale | TickScale


def _kind(item: Item) -> str:
    """'tick' (TLX), 'matrix' (a statement with boxes: SUS) or 'bipolar' (two adjectives: acceptance)."""
    if isinstance(item.response, TickScaleResponse):
        return "tick"
    return "matrix" if item.text else "bipolar"


def _draw_anchors(
    surface: pygame.Surface,
    fonts: FontBook,
    item: Item,
    scale: pygame.Rect,
    *,
    gap: int,
    size: int,
    colour: Colour = theme.TEXT,
    right: bool = True,
) -> None:
    """The item's left anchor ``gap`` pixels left of ``scale`` and (with ``right``) its right anchor right of it."""
    draw_line(surface, fonts, item.left_anchor, (scale.left - gap, scale.centery), size, colour, anchor="midright")
    if right:
        draw_line(surface, fonts, item.right_anchor, (scale.right + gap, scale.centery), size, colour, anchor="midleft")


class QuestionnaireScene(ButtonScene):
    """One instrument's form, as one phase of the plan."""

    name = "questionnaire"

    def __init__(
        self,
        ctx: SceneContext,
        instrument: Instrument,
        *,
        number: int,
        total: int,
        about: str = "the system you just taught",
    ) -> None:
        super().__init__(ctx)
        self.instrument = instrument
        self.number = number
        self.total = total
        self.about = about
        width, height = ctx.size
        self.content_width = width - 2 * MARGIN
        self.matrix = any(_kind(item) == "matrix" for item in instrument.items)
        self.items_top = TOP + self._header_extra() + (MATRIX_HEADER if self.matrix else 0)
        available = height - FOOTER - self.items_top
        heights = [self._item_height(item) + self._gap(item) for item in instrument.items]
        self.form = FormState(instrument, paginate(instrument.items, heights, available))
        self.item_focus: int | None = 0 if self.form.page_items else None
        """Index of the focused item on the page, or None (a button or nothing is focused); the first at the start."""
        self.message = ""
        self._warned: tuple[str, ...] = ()
        """The items the message asks for; it goes once they are answered."""

    # ------------------------------------------------------------------ layout
    def _header_extra(self) -> int:
        text = self.instrument.instructions
        extra = paragraph_height(self.ctx.fonts, text, self.content_width, theme.BODY) - 28
        if self.instrument.stem:
            extra += 34
        return max(0, extra)

    def _text_width(self, item: Item) -> int:
        return self.content_width - MATRIX_WIDTH - 40 if _kind(item) == "matrix" else self.content_width

    def _text_height(self, item: Item) -> int:
        if not item.text:
            return 0
        text = item.text if _kind(item) == "tick" else f"{item.number}. {item.text}"
        return paragraph_height(self.ctx.fonts, text, self._text_width(item), theme.BODY, spacing=1.0)

    @staticmethod
    def _gap(item: Item) -> int:
        return {"tick": 14, "matrix": 12, "bipolar": 6}[_kind(item)]

    def _item_height(self, item: Item) -> int:
        kind = _kind(item)
        if kind == "tick":
            return 34 + self._text_height(item) + 46
        if kind == "matrix":
            return max(self._text_height(item), 40) + 8
        return 40

    def page_layout(self) -> list[ItemLayout]:
        """The items of the page shown, with their rectangles and widgets."""
        layouts = []
        y = self.items_top
        for item in self.form.page_items:
            height = self._item_height(item)
            rect = pygame.Rect(MARGIN - 16, y - 4, self.content_width + 32, height + 4)
            response = item.response
            kind = _kind(item)
            if kind == "tick":
                line_y = y + 34 + self._text_height(item) + 22
                scale: BoxScale | TickScale = TickScale(
                    tuple(response.values), pygame.Rect(MARGIN + 130, line_y - 14, self.content_width - 260, 28)
                )
            elif kind == "matrix":
                left = MARGIN + self.content_width - MATRIX_WIDTH
                scale = BoxScale(tuple(response.values), pygame.Rect(left, y, MATRIX_WIDTH, height - 4), box=38)
            else:
                centre = MARGIN + self.content_width // 2
                scale = BoxScale(tuple(response.values), pygame.Rect(centre - 170, y, 340, 36), box=36)
            layouts.append(ItemLayout(item, rect, scale))
            y += height + self._gap(item)
        return layouts

    def review_rows(self) -> list[tuple[Item, pygame.Rect]]:
        """The review's rows, one per item, each clickable to change it."""
        rows = []
        top = TOP + 16
        available = self.ctx.size[1] - FOOTER - top
        height = min(44, available // max(len(self.instrument.items), 1))
        for index, item in enumerate(self.instrument.items):
            rows.append((item, pygame.Rect(MARGIN - 16, top + index * height, self.content_width + 32, height - 4)))
        return rows

    # ------------------------------------------------------------------ buttons
    def buttons(self) -> list[Button]:
        width, height = self.ctx.size
        specs: list[tuple[str, str, bool]] = []
        if self.form.on_review:
            specs = [("back", "Back", False), ("submit", "Submit", True)]
        else:
            if self.form.page > 0:
                specs.append(("back", "Back", False))
            last = self.form.page == len(self.form.pages) - 1
            if last or self.form.complete:
                specs.append(("review", "Review answers", True))
            else:
                specs.append(("next", "Next", True))
        return button_row(specs, right=width - MARGIN, y=height - 84, fonts=self.ctx.fonts)

    def button_enabled(self, key: str) -> bool:
        if key == "submit":
            return self.form.complete
        return True

    def on_button(self, key: str) -> None:
        form = self.form
        if key == "back":
            form.previous_page()
            self._focus_first()
        elif key == "next":
            missing = form.next_page()
            if missing:
                self._warn_missing(missing)
                return
            self.message = ""
            self._focus_first()
        elif key == "review":
            if not form.complete:
                self._warn_missing(form.missing(form.page) or form.missing())
                return
            form.go_to_review()
            self.message = ""
            self._focus_first()
        elif key == "submit":
            answers = form.submit()
            self.finish(Outcome.DONE, answers=answers, item_times=dict(form.answered_at), changes=form.changes)

    def _warn_missing(self, missing: tuple[str, ...]) -> None:
        numbers = ", ".join(str(self.instrument.item(i).number) for i in missing)
        self.message = f"Please answer every item (unanswered: {numbers})."
        self._warned = missing
        page_ids = self.form.pages[self.form.page] if not self.form.on_review else ()
        if missing and missing[0] in page_ids:
            self.item_focus = page_ids.index(missing[0])
            self.focus = None
        else:
            self.form.go_to_item(missing[0])
            self.item_focus = self.form.pages[self.form.page].index(missing[0])
            self.focus = None

    def _focus_first(self) -> None:
        """The page's first item, or on the review its main button (Submit)."""
        if self.form.on_review:
            self.item_focus, self.focus = None, "submit"
        else:
            self.item_focus, self.focus = (0 if self.form.page_items else None), None

    def _forget_answered_warning(self) -> None:
        if self.message and all(item_id in self.form.answers for item_id in self._warned):
            self.message, self._warned = "", ()

    # ------------------------------------------------------------------ intents
    def _targets(self) -> list[tuple[str, int | None]]:
        """Focus order: the page's items (or the review's rows), then the enabled buttons."""
        if self.form.on_review:
            items = [("row", i) for i in range(len(self.instrument.items))]
        else:
            items = [("item", i) for i in range(len(self.form.page_items))]
        return items + [(b.key, None) for b in self.buttons() if self.button_enabled(b.key)]

    def _current_target(self) -> tuple[str, int | None] | None:
        if self.item_focus is not None:
            return ("row" if self.form.on_review else "item", self.item_focus)
        if self.focus is not None:
            return (self.focus, None)
        return None

    def _move_focus(self, step: int) -> None:
        targets = self._targets()
        current = self._current_target()
        index = targets.index(current) + step if current in targets else (0 if step > 0 else len(targets) - 1)
        kind, position = targets[index % len(targets)]
        if kind in ("item", "row"):
            self.item_focus, self.focus = position, None
        else:
            self.item_focus, self.focus = None, kind

    def on_intent(self, intent: Intent) -> None:
        self._on_intent(intent)
        self._forget_answered_warning()  # no stale "unanswered: ..." on a page answered since

    def _on_intent(self, intent: Intent) -> None:
        now = self.ctx.wall_time
        form = self.form
        if isinstance(intent, PointerPressed | PointerReleased) and self._pointer(intent):
            return
        if isinstance(intent, FocusNext):
            self._move_focus(-1 if intent.backward else 1)
            return
        if isinstance(intent, Navigate):
            if intent.dy:
                self._move_focus(intent.dy)
            elif self.item_focus is not None and not form.on_review:
                item = form.page_items[self.item_focus]
                form.move_cursor(item.id, intent.dx, now())
            elif self.focus is not None:
                self._move_focus(intent.dx)
            return
        if isinstance(intent, Choose) and self.item_focus is not None and not form.on_review:
            form.choose_number(form.page_items[self.item_focus].id, intent.number, now())
            return
        if isinstance(intent, Confirm) and self.item_focus is not None:
            if form.on_review:
                self._change(self.instrument.items[self.item_focus])
            else:
                form.commit_cursor(form.page_items[self.item_focus].id, now())
            return
        self.handle_buttons(intent)

    def _pointer(self, intent: PointerPressed | PointerReleased) -> bool:
        """Clicks on items (answer them) and review rows (change them); True if used."""
        if self.form.on_review:
            if isinstance(intent, PointerReleased):
                for item, rect in self.review_rows():
                    if rect.collidepoint(intent.pos):
                        self._change(item)
                        return True
            return False
        for index, layout in enumerate(self.page_layout()):
            value = layout.scale.value_at(intent.pos)
            if value is not None:
                if isinstance(intent, PointerPressed):
                    self.form.select(layout.item.id, value, self.ctx.wall_time())
                    self.item_focus, self.focus = index, None
                return True
        return False

    def _change(self, item: Item) -> None:
        self.form.go_to_item(item.id)
        self.item_focus = self.form.pages[self.form.page].index(item.id)
        self.focus = None

    # ------------------------------------------------------------------ the scripted participant's view
    def item_targets(self) -> dict[str, dict[int, tuple[int, int]]]:
        """Screen point of every answer of every item on the page: item id -> value -> (x, y)."""
        return {
            layout.item.id: {v: layout.scale.centre(v) for v in layout.scale.values} for layout in self.page_layout()
        }

    def review_targets(self) -> dict[str, tuple[int, int]]:
        """Screen point of each review row: item id -> (x, y)."""
        return {item.id: rect.center for item, rect in self.review_rows()}

    @property
    def focused_item(self) -> str | None:
        """The item (or review row) with the keyboard focus."""
        if self.item_focus is None:
            return None
        if self.form.on_review:
            return self.instrument.items[self.item_focus].id
        return self.form.page_items[self.item_focus].id

    # ------------------------------------------------------------------ drawing
    def on_draw(self, surface: pygame.Surface) -> None:
        fonts = self.ctx.fonts
        width, height = self.ctx.size
        form = self.form
        draw_line(
            surface,
            fonts,
            f"Questionnaire {self.number} of {self.total} - about {self.about}",
            (MARGIN, 26),
            theme.SMALL,
            theme.MUTED,
        )
        draw_line(surface, fonts, self.instrument.title, (MARGIN, 50), theme.TITLE, bold=True)
        pages = len(form.pages)
        where = "Review" if form.on_review else f"Page {form.page + 1} of {pages}"
        draw_line(surface, fonts, where, (width - MARGIN, 60), theme.BODY, theme.MUTED, anchor="midright")
        pygame.draw.line(surface, theme.PANEL_EDGE, (MARGIN, 100), (width - MARGIN, 100), 2)
        instructions = (
            "Check your answers. Click an answer (or select it and press Enter) to change it, then Submit."
            if form.on_review
            else self.instrument.instructions
        )
        y = draw_paragraph(
            surface, fonts, instructions, pygame.Rect(MARGIN, 114, self.content_width, 80), theme.BODY, theme.TEXT
        )
        if self.instrument.stem and not form.on_review:
            draw_line(surface, fonts, self.instrument.stem, (MARGIN, y + 4), theme.BODY, theme.ACCENT, bold=True)
        if form.on_review:
            self._draw_review(surface)
        else:
            self._draw_matrix_header(surface)
            for index, layout in enumerate(self.page_layout()):
                self._draw_item(surface, layout, focused=index == self.item_focus)
        if self.message:
            draw_line(surface, fonts, self.message, (MARGIN, height - 58), theme.BODY, theme.WARNING, anchor="midleft")
        else:
            answered = len(form.answers)
            draw_line(
                surface,
                fonts,
                f"{answered} of {len(self.instrument.items)} answered",
                (MARGIN, height - 58),
                theme.SMALL,
                theme.MUTED,
                anchor="midleft",
            )
        self.draw_buttons(surface)

    def _draw_matrix_header(self, surface: pygame.Surface) -> None:
        """Anchors and box numbers above a matrix page (SUS labels only its two ends)."""
        items = self.form.page_items
        if not items or _kind(items[0]) != "matrix":
            return
        fonts = self.ctx.fonts
        item = items[0]
        left = MARGIN + self.content_width - MATRIX_WIDTH
        scale = BoxScale(tuple(item.response.values), pygame.Rect(left, 0, MATRIX_WIDTH, 40), box=38)
        y = self.items_top - MATRIX_HEADER
        first, last = item.response.values[0], item.response.values[-1]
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
        for value in item.response.values:
            draw_line(
                surface, fonts, str(value), (scale.centre(value)[0], y + 22), theme.TINY, theme.MUTED, anchor="midtop"
            )

    def _draw_item(self, surface: pygame.Surface, layout: ItemLayout, *, focused: bool) -> None:
        fonts = self.ctx.fonts
        item = layout.item
        if focused:
            pygame.draw.rect(surface, theme.PANEL, layout.rect, border_radius=10)
            pygame.draw.rect(
                surface,
                theme.FOCUS,
                pygame.Rect(layout.rect.left, layout.rect.top, 5, layout.rect.height),
                border_radius=3,
            )
        answer = self.form.answers.get(item.id)
        cursor = self.form.cursor(item.id)
        top = layout.rect.top + 4
        kind = _kind(item)
        if kind == "tick":
            draw_line(surface, fonts, item.label or f"Item {item.number}", (MARGIN, top), theme.HEADING, bold=True)
            draw_paragraph(
                surface,
                fonts,
                item.text,
                pygame.Rect(MARGIN, top + 34, self.content_width, 60),
                theme.BODY,
                spacing=1.0,
            )
            layout.scale.draw(surface, selected=answer, cursor=cursor, focused=focused)
            _draw_anchors(surface, fonts, item, layout.scale.rect, gap=20, size=theme.SMALL, colour=theme.MUTED)
            return
        scale = layout.scale
        if kind == "matrix":
            text_height = self._text_height(item)
            text_top = layout.rect.top + 4 + (layout.rect.height - 4 - text_height) // 2
            draw_paragraph(
                surface,
                fonts,
                f"{item.number}. {item.text}",
                pygame.Rect(MARGIN, text_top, self._text_width(item), 80),
                theme.BODY,
                spacing=1.0,
            )
            scale.draw(surface, fonts, selected=answer, cursor=cursor, focused=focused)
            return
        scale.draw(surface, fonts, selected=answer, cursor=cursor, focused=focused)
        _draw_anchors(surface, fonts, item, scale.rect, gap=24, size=theme.BODY)

    def _draw_review(self, surface: pygame.Surface) -> None:
        fonts = self.ctx.fonts
        rows = self.review_rows()
        if self.matrix and rows:
            item, rect = rows[0]
            mini = pygame.Rect(rect.right - 420, 0, 300, 24)
            y = rect.top - 16
            draw_line(surface, fonts, item.left_anchor, (mini.left, y), theme.TINY, theme.MUTED, anchor="midleft")
            draw_line(surface, fonts, item.right_anchor, (mini.right, y), theme.TINY, theme.MUTED, anchor="midright")
        for index, (item, rect) in enumerate(rows):
            focused = index == self.item_focus
            if focused:
                pygame.draw.rect(surface, theme.PANEL, rect, border_radius=8)
                pygame.draw.rect(surface, theme.FOCUS, rect, width=2, border_radius=8)
            label = item.label or item.text or f"{item.left_anchor} - {item.right_anchor}"
            text = f"{item.number}. {label}"
            shown = fit(fonts, text, theme.SMALL, 620)
            draw_line(surface, fonts, shown, (MARGIN, rect.centery), theme.SMALL, anchor="midleft")
            answer = self.form.answers.get(item.id)
            mini = pygame.Rect(rect.right - 420, rect.centery - 12, 300, 24)
            response = item.response
            if isinstance(response, TickScaleResponse):
                TickScale(tuple(response.values), mini).draw(surface, selected=answer, cursor=None, focused=False)
            else:
                BoxScale(tuple(response.values), mini, box=24).draw(
                    surface, fonts, selected=answer, cursor=None, focused=False
                )
            if isinstance(response, BipolarResponse):
                _draw_anchors(surface, fonts, item, mini, gap=10, size=theme.TINY, colour=theme.MUTED, right=False)
            draw_line(
                surface, fonts, "change", (rect.right - 16, rect.centery), theme.TINY, theme.ACCENT, anchor="midright"
            )

    def screenshot_tags(self) -> tuple[str, ...]:
        page = "review" if self.form.on_review else f"page{self.form.page + 1}"
        return (f"questionnaire-{self.instrument.id}-{page}",)
