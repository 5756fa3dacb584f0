"""A questionnaire or form on screen (SUS, raw TLX, acceptance, demographics...): pages of items, a review, submit.

Mouse: click a box or a tick to answer, click the buttons. Keyboard: Up / Down
or Tab move between the items and the buttons, Left / Right move the cursor
(a hollow mark, not an answer) or change an answer, Enter / Space commits the
cursor, digits 1-5 pick a box. Nothing is pre-selected, every item is required
(a page must be complete before the next), and a review of all answers comes
before Submit; any answer can be changed from there. The TLX uses one widget
for all six scales: a line of 21 ticks, 0 to 100 in steps of 5.

The study's other forms use more widgets (``app.widgets.form_fields``): a single
choice is a row of chips (click, Left / Right and Enter, or a digit); a number and
a free text are typed while focused (the scene reads keys as text then:
Backspace erases, Tab / Up / Down / Enter go on; "Prefer not to say" is a
checkbox after the field); a ranking is a list whose highlighted entry Enter picks
up, Up / Down move and Enter puts down (or a digit moves it to that rank), and
which the mouse drags.

The logic of answering lives in ``app.forms.FormState``; this module lays the
items out and draws them.
"""

from __future__ import annotations

from dataclasses import dataclass

import pygame

from app import theme
from app.forms import FormState, paginate
from app.intents import (
    Choose,
    Confirm,
    Erase,
    FocusNext,
    InputContext,
    Intent,
    Navigate,
    PointerMoved,
    PointerPressed,
    PointerReleased,
    TextTyped,
)
from app.scenes.base import ButtonScene, Outcome, SceneContext
from app.theme import Colour, FontBook
from app.widgets.button import Button, button_row
from app.widgets.form_fields import (
    CHIP_GAP,
    CHIP_HEIGHT,
    ROW_HEIGHT,
    Checkbox,
    ChoiceRow,
    RankingList,
    TextBox,
    chip_rows,
)
from app.widgets.scales import BoxScale, TickScale
from app.widgets.text import draw_line, draw_paragraph, fit, paragraph_height
from questionnaires import (
    BipolarResponse,
    FreeTextResponse,
    Instrument,
    Item,
    RankingResponse,
    SingleChoiceResponse,
    TickScaleResponse,
)
from study_protocol import texts

MARGIN = 80
TOP = 160
FOOTER = 100
MATRIX_WIDTH = 400
"""Width of the box column of a matrix (SUS) row."""
MATRIX_HEADER = 44
"""The column labels above a matrix page: the two anchors and the box numbers."""
NUMBER_WIDTH = 160
REVIEW_LINE = 26
"""The height of each further entry of a ranking on the review."""
TYPED_KINDS = ("number", "text")
"""Items read as typed text while focused."""
_WIDGET_KINDS = {"single_choice": "choice", "number": "number", "free_text": "text", "ranking": "ranking"}

Widget = BoxScale | TickScale | ChoiceRow | TextBox | RankingList


@dataclass(frozen=True)
class ItemLayout:
    """Where an item is drawn on its page."""

    item: Item
    rect: pygame.Rect
    """The whole item (its focus highlight)."""
    scale: Widget
    decline: Checkbox | None = None
    """The "prefer not to say" box of a free-text item that offers it."""


def _kind(item: Item) -> str:
    """'tick' (TLX), 'matrix' (a statement with boxes: SUS), 'bipolar' (two adjectives: acceptance),
    or the other forms' 'choice', 'number', 'text' and 'ranking'."""
    if item.kind in _WIDGET_KINDS:
        return _WIDGET_KINDS[item.kind]
    if isinstance(item.response, TickScaleResponse):
        return "tick"
    return "matrix" if item.text else "bipolar"


def _text_lines(response: FreeTextResponse) -> int:
    """Lines of a free-text box: one for a short answer, more for a comment."""
    return 1 if response.max_length <= 80 else 3 if response.max_length <= 800 else 4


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
        about: str = texts.ABOUT_SYSTEM,
        heading: str | None = None,
    ) -> None:
        super().__init__(ctx)
        self.instrument = instrument
        self.number = number
        self.total = total
        self.about = about
        self.heading = heading or texts.questionnaire_heading(number, total, about)
        """The small line above the title ("Questionnaire 2 of 3 - about the system you just taught")."""
        width, height = ctx.size
        self.content_width = width - 2 * MARGIN
        self.matrix = any(_kind(item) == "matrix" for item in instrument.items)
        self.items_top = TOP + self._header_extra() + (MATRIX_HEADER if self.matrix else 0)
        available = height - FOOTER - self.items_top
        heights = [self._item_height(item) + self._gap(item) for item in instrument.items]
        self.form = FormState(instrument, paginate(instrument.items, heights, available))
        self.item_focus: int | None = 0 if self.form.page_items else None
        """Index of the focused item on the page, or None (a button or nothing is focused); the first at the start."""
        self.decline_focus = False
        """The focused item's "prefer not to say" box has the focus (not its text field)."""
        self.rank_cursor: dict[str, int] = {}
        """The highlighted entry of each ranking item."""
        self.grabbed: str | None = None
        """The ranking item whose highlighted entry is picked up (moved by Up / Down)."""
        self._drag: tuple[str, int] | None = None
        """A ranking entry held by the mouse: (item, its index now)."""
        self.message = ""
        self._warned: tuple[str, ...] = ()
        """The items the message asks for; it goes once they are answered."""

    @property
    def context(self) -> InputContext:  # type: ignore[override]
        """Keys are read as text while a number or free-text field has the focus."""
        item = self.focused_layout_item()
        if item is not None and _kind(item) in TYPED_KINDS and not self.decline_focus:
            return InputContext.TEXT
        return InputContext.FORM

    def focused_layout_item(self) -> Item | None:
        """The item with the focus on the page shown (None on the review or when a button has it)."""
        if self.item_focus is None or self.form.on_review:
            return None
        return self.form.page_items[self.item_focus]

    # ------------------------------------------------------------------ layout
    def _header_extra(self) -> int:
        text = self.instrument.instructions
        extra = paragraph_height(self.ctx.fonts, text, self.content_width, theme.BODY) - 28
        if self.instrument.stem:
            extra += 34
        return max(0, extra)

    def _text_width(self, item: Item) -> int:
        return self.content_width - MATRIX_WIDTH - 40 if _kind(item) == "matrix" else self.content_width

    def _item_text(self, item: Item) -> str:
        """The question as drawn: numbered, unless it is a scale's own heading or the form's only item."""
        if _kind(item) == "tick" or len(self.instrument.items) == 1:
            return item.text
        return f"{item.number}. {item.text}"

    def _text_height(self, item: Item) -> int:
        if not item.text:
            return 0
        return paragraph_height(self.ctx.fonts, self._item_text(item), self._text_width(item), theme.BODY, spacing=1.0)

    @staticmethod
    def _gap(item: Item) -> int:
        return {"tick": 14, "matrix": 12, "bipolar": 6, "choice": 18, "number": 18, "text": 18, "ranking": 14}[
            _kind(item)
        ]

    def _widget_height(self, item: Item) -> int:
        """Height of the widget under a new-kind item's question."""
        response = item.response
        if isinstance(response, SingleChoiceResponse):
            rows = chip_rows(self.ctx.fonts, response.options, self.content_width)
            return rows * (CHIP_HEIGHT + CHIP_GAP) - CHIP_GAP
        if isinstance(response, FreeTextResponse):
            return _text_lines(response) * self.ctx.fonts.line_height(theme.BODY) + 20 + 18
        if isinstance(response, RankingResponse):
            return max(len(response.options), 1) * ROW_HEIGHT
        return 46  # a number

    def _item_height(self, item: Item) -> int:
        kind = _kind(item)
        if kind == "tick":
            return 34 + self._text_height(item) + 46
        if kind == "matrix":
            return max(self._text_height(item), 40) + 8
        if kind == "bipolar":
            return 40
        return self._text_height(item) + 10 + self._widget_height(item)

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
            elif kind == "bipolar":
                centre = MARGIN + self.content_width // 2
                scale = BoxScale(tuple(response.values), pygame.Rect(centre - 170, y, 340, 36), box=36)
            else:
                layouts.append(self._widget_layout(item, rect, y + self._text_height(item) + 10))
                y += height + self._gap(item)
                continue
            layouts.append(ItemLayout(item, rect, scale))
            y += height + self._gap(item)
        return layouts

    def _widget_layout(self, item: Item, rect: pygame.Rect, top: int) -> ItemLayout:
        response = item.response
        width = self.content_width
        if isinstance(response, SingleChoiceResponse):
            return ItemLayout(
                item, rect, ChoiceRow(response.options, pygame.Rect(MARGIN, top, width, 0), self.ctx.fonts)
            )
        if isinstance(response, RankingResponse):
            box = pygame.Rect(MARGIN, top, min(width, 720), len(response.options) * ROW_HEIGHT)
            return ItemLayout(item, rect, RankingList(len(response.options), box))
        if isinstance(response, FreeTextResponse):
            lines = _text_lines(response)
            box_width = width - 260 if response.decline_label else width
            box = pygame.Rect(MARGIN, top, box_width, lines * self.ctx.fonts.line_height(theme.BODY) + 20)
            decline = None
            if response.decline_label:
                decline = Checkbox(pygame.Rect(box.right + 30, box.top, 230, box.height), response.decline_label)
            return ItemLayout(item, rect, TextBox(box, response.max_length, lines), decline)
        box = pygame.Rect(MARGIN, top, NUMBER_WIDTH, 44)  # a number
        return ItemLayout(item, rect, TextBox(box, 12, 1))

    def review_rows(self) -> list[tuple[Item, pygame.Rect]]:
        """The review's rows, one per item, each clickable to change it."""
        rows = []
        top = TOP + 16
        available = self.ctx.size[1] - FOOTER - top
        height = min(44, available // max(len(self.instrument.items), 1))
        for item in self.instrument.items:
            extra = REVIEW_LINE * (len(item.response.options) - 1) if isinstance(item.response, RankingResponse) else 0
            rows.append((item, pygame.Rect(MARGIN - 16, top, self.content_width + 32, height - 4 + extra)))
            top += height + extra
        return rows

    # ------------------------------------------------------------------ buttons
    def buttons(self) -> list[Button]:
        width, height = self.ctx.size
        specs: list[tuple[str, str, bool]] = []
        if self.form.on_review:
            specs = [("back", texts.BACK, False), ("submit", texts.SUBMIT, True)]
        else:
            if self.form.page > 0:
                specs.append(("back", texts.BACK, False))
            last = self.form.page == len(self.form.pages) - 1
            if last or self.form.complete:
                specs.append(("review", texts.REVIEW, True))
            else:
                specs.append(("next", texts.NEXT, True))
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
        self.message = texts.unanswered_message(numbers)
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
        """The "unanswered: ..." message goes once its items are answered (other messages, e.g. a range error, stay)."""
        if self.message and self._warned and all(item_id in self.form.answers for item_id in self._warned):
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
        self.decline_focus, self.grabbed = False, None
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
        if self._drag is not None and isinstance(intent, PointerMoved | PointerReleased):
            self._drag_to(intent)
            return
        if isinstance(intent, PointerPressed | PointerReleased) and self._pointer(intent):
            return
        focused = self.focused_layout_item()
        kind = _kind(focused) if focused is not None else None
        if isinstance(intent, TextTyped | Erase) and kind in TYPED_KINDS and not self.decline_focus:
            self._typed(focused, intent, now())
            return
        if kind == "ranking" and self._ranking_key(focused, intent, now()):
            return
        if kind == "text" and focused.response.decline_label and self._decline_key(focused, intent, now()):
            return
        if isinstance(intent, Confirm) and kind in TYPED_KINDS:
            self._move_focus(1)
            return
        if isinstance(intent, FocusNext):
            self._move_focus(-1 if intent.backward else 1)
            return
        if isinstance(intent, Navigate):
            if intent.dy:
                self._move_focus(intent.dy)
            elif self.item_focus is not None and not form.on_review:
                item = form.page_items[self.item_focus]
                if item.response.values:  # a text, number or ranking has no cursor to move sideways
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

    # ------------------------------------------------------------------ the other forms' widgets
    def _typed(self, item: Item, intent: TextTyped | Erase, when: float) -> None:
        if isinstance(intent, Erase):
            self.form.erase(item.id, when)
        elif item.kind == "number":
            self.form.type_number(item.id, intent.text, when)
        else:
            self.form.type_text(item.id, intent.text, when)
        problem = self.form.number_problem(item.id) if item.kind == "number" else ""
        self.message = texts.item_problem(item.number, problem) if problem else ""

    def _decline_key(self, item: Item, intent: Intent, when: float) -> bool:
        """Tab moves between a free-text field and its "prefer not to say" box; Enter / Space toggles the box."""
        if isinstance(intent, FocusNext) and intent.backward == self.decline_focus:
            self.decline_focus = not self.decline_focus
            return True
        if isinstance(intent, Confirm) and self.decline_focus:
            self.form.toggle_decline(item.id, when)
            return True
        if isinstance(intent, Navigate | FocusNext):
            self.decline_focus = False
        return False

    def ranking_cursor(self, item_id: str) -> int:
        """The highlighted entry of a ranking item (0 = rank 1)."""
        return self.rank_cursor.get(item_id, 0)

    def _ranking_key(self, item: Item, intent: Intent, when: float) -> bool:
        """Up / Down move the highlight (or the picked-up entry), Enter picks up and puts down, digits move to a rank."""
        n = len(self.form.order(item.id))
        cursor = self.ranking_cursor(item.id)
        if isinstance(intent, Confirm):
            if self.grabbed == item.id:
                self.grabbed = None
                self.form.confirm_ranking(item.id, when)
            else:
                self.grabbed = item.id
            return True
        if isinstance(intent, Choose) and 1 <= intent.number <= n:
            self.rank_cursor[item.id] = self.form.move_entry(item.id, cursor, intent.number - 1 - cursor, when)
            return True
        if isinstance(intent, Navigate) and intent.dy:
            if self.grabbed == item.id:
                self.rank_cursor[item.id] = self.form.move_entry(item.id, cursor, intent.dy, when)
                return True
            if 0 <= cursor + intent.dy < n:
                self.rank_cursor[item.id] = cursor + intent.dy
                return True
        if isinstance(intent, FocusNext | Navigate):
            self.grabbed = None
        return False

    def _drag_to(self, intent: PointerMoved | PointerReleased) -> None:
        """The held ranking entry follows the pointer from row to row; released, it stays there."""
        item_id, index = self._drag
        layout = next(layout for layout in self.page_layout() if layout.item.id == item_id)
        assert isinstance(layout.scale, RankingList)
        target = layout.scale.slot_at(intent.pos[1])
        if target != index:
            self.form.place(item_id, index, target, self.ctx.wall_time())
        self.rank_cursor[item_id] = target
        self._drag = None if isinstance(intent, PointerReleased) else (item_id, target)
        if isinstance(intent, PointerReleased):
            self.form.confirm_ranking(item_id, self.ctx.wall_time())

    def _widget_pointer(self, index: int, layout: ItemLayout, intent: PointerPressed | PointerReleased) -> bool:
        """Clicks on a text field (focus it), a "prefer not to say" box (toggle it) or a ranking entry (drag it)."""
        widget = layout.scale
        pressed = isinstance(intent, PointerPressed)
        if layout.decline is not None and layout.decline.contains(intent.pos):
            if pressed:
                self.form.toggle_decline(layout.item.id, self.ctx.wall_time())
                self.item_focus, self.focus, self.decline_focus = index, None, True
            return True
        if isinstance(widget, TextBox) and widget.rect.collidepoint(intent.pos):
            if pressed:
                self.item_focus, self.focus, self.decline_focus = index, None, False
            return True
        if isinstance(widget, RankingList):
            row = widget.index_at(intent.pos)
            if row is None:
                return False
            if pressed:
                self.item_focus, self.focus, self.grabbed = index, None, None
                self.rank_cursor[layout.item.id] = row
                self._drag = (layout.item.id, row)
            return True
        return False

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
            if isinstance(layout.scale, TextBox | RankingList):
                if self._widget_pointer(index, layout, intent):
                    return True
                continue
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
        """Screen point of every answer of every item on the page: item id -> value -> (x, y).

        A free-text or number field maps 0 to its box (and 1 to its "prefer not to
        say" box); a ranking maps each row index to the middle of its row.
        """
        targets: dict[str, dict[int, tuple[int, int]]] = {}
        for layout in self.page_layout():
            widget = layout.scale
            if isinstance(widget, TextBox):
                targets[layout.item.id] = {0: widget.rect.center}
                if layout.decline is not None:
                    targets[layout.item.id][1] = (layout.decline.rect.left + 13, layout.decline.rect.centery)
            elif isinstance(widget, RankingList):
                targets[layout.item.id] = {i: widget.centre(i) for i in range(widget.n)}
            else:
                targets[layout.item.id] = {v: widget.centre(v) for v in widget.values}
        return targets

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
        draw_line(surface, fonts, self.heading, (MARGIN, 26), theme.SMALL, theme.MUTED)
        draw_line(surface, fonts, self.instrument.title, (MARGIN, 50), theme.TITLE, bold=True)
        pages = len(form.pages)
        where = texts.REVIEW_PAGE if form.on_review else texts.page_of(form.page + 1, pages)
        draw_line(surface, fonts, where, (width - MARGIN, 60), theme.BODY, theme.MUTED, anchor="midright")
        pygame.draw.line(surface, theme.PANEL_EDGE, (MARGIN, 100), (width - MARGIN, 100), 2)
        instructions = texts.REVIEW_INSTRUCTIONS if form.on_review else self.instrument.instructions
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
                texts.answered_count(answered, len(self.instrument.items)),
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
        kind = _kind(item)
        if kind in _WIDGET_KINDS.values():
            self._draw_widget_item(surface, layout, focused=focused)
            return
        answer = self.form.answers.get(item.id)
        cursor = self.form.cursor(item.id)
        top = layout.rect.top + 4
        if kind == "tick":
            heading = item.label or texts.item_name(item.number)
            draw_line(surface, fonts, heading, (MARGIN, top), theme.HEADING, bold=True)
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

    def _draw_widget_item(self, surface: pygame.Surface, layout: ItemLayout, *, focused: bool) -> None:
        """A choice, number, free-text or ranking item: its question, then its widget."""
        fonts = self.ctx.fonts
        item = layout.item
        width = self.content_width
        draw_paragraph(
            surface,
            fonts,
            self._item_text(item),
            pygame.Rect(MARGIN, layout.rect.top + 4, width, 80),
            theme.BODY,
            spacing=1.0,
        )
        widget, form = layout.scale, self.form
        if isinstance(widget, ChoiceRow):
            widget.draw(surface, selected=form.answers.get(item.id), cursor=form.cursor(item.id), focused=focused)  # type: ignore[arg-type]
        elif isinstance(widget, RankingList):
            response = item.response
            labels = [response.label(option) for option in form.order(item.id)]  # type: ignore[union-attr]
            cursor = self.ranking_cursor(item.id)
            widget.draw(
                surface,
                fonts,
                labels,
                cursor=cursor,
                grabbed=self.grabbed == item.id or bool(self._drag),
                focused=focused,
            )
            if item.id not in form.answers:
                hint = texts.RANKING_NOT_ANSWERED
                draw_line(
                    surface, fonts, hint, (widget.rect.right + 24, widget.rect.top + 10), theme.SMALL, theme.MUTED
                )
        elif isinstance(widget, TextBox):
            declined = form.declined(item.id)
            placeholder = texts.NUMBER_PLACEHOLDER if item.kind == "number" else texts.TEXT_PLACEHOLDER
            widget.draw(
                surface,
                fonts,
                form.text(item.id),
                focused=focused and not self.decline_focus and not declined,
                placeholder=placeholder,
                disabled=declined,
            )
            if item.kind == "number":
                response = item.response
                hint = texts.number_hint(response.minimum, response.maximum)  # type: ignore[union-attr]
                draw_line(
                    surface,
                    fonts,
                    hint,
                    (widget.rect.right + 16, widget.rect.centery),
                    theme.SMALL,
                    theme.MUTED,
                    anchor="midleft",
                )
            if layout.decline is not None:
                layout.decline.draw(surface, fonts, checked=declined, focused=focused and self.decline_focus)

    def review_answer(self, item: Item) -> str:
        """An answer of the other kinds in words, for the review."""
        form = self.form
        if item.id not in form.answers:
            return texts.UNANSWERED
        value = form.answers[item.id]
        response = item.response
        if isinstance(response, SingleChoiceResponse):
            return response.label(value)  # type: ignore[arg-type]
        if isinstance(response, RankingResponse):
            return "   ".join(f"{rank}. {response.label(o)}" for rank, o in enumerate(value, start=1))  # type: ignore[arg-type]
        if isinstance(response, FreeTextResponse):
            if value is None:
                return response.decline_label
            return " ".join(str(value).split()) or texts.LEFT_EMPTY
        return str(value)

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
            answer = self.form.answers.get(item.id)
            mini = pygame.Rect(rect.right - 420, rect.centery - 12, 300, 24)
            response = item.response
            if isinstance(response, RankingResponse):  # the ranking one entry a line, beside the question
                first = rect.top + 20
                question = fit(fonts, text, theme.SMALL, 440)
                draw_line(surface, fonts, question, (MARGIN, first), theme.SMALL, anchor="midleft")
                order = self.form.order(item.id)
                entries = [f"{rank}. {response.label(o)}" for rank, o in enumerate(order, start=1)]
                answered = item.id in self.form.answers
                shown_entries = entries if answered else [texts.UNANSWERED]
                for line, entry in enumerate(shown_entries):
                    where = (MARGIN + 460, first + line * REVIEW_LINE)
                    draw_line(surface, fonts, entry, where, theme.SMALL, theme.ACCENT, anchor="midleft")
            elif _kind(item) in _WIDGET_KINDS.values():  # the answer in words beside a shorter question
                question = fit(fonts, text, theme.SMALL, 440)
                draw_line(surface, fonts, question, (MARGIN, rect.centery), theme.SMALL, anchor="midleft")
                shown = fit(fonts, self.review_answer(item), theme.SMALL, rect.right - 100 - (MARGIN + 460))
                draw_line(
                    surface, fonts, shown, (MARGIN + 460, rect.centery), theme.SMALL, theme.ACCENT, anchor="midleft"
                )
            else:
                shown = fit(fonts, text, theme.SMALL, 620)
                draw_line(surface, fonts, shown, (MARGIN, rect.centery), theme.SMALL, anchor="midleft")
            if isinstance(response, TickScaleResponse):
                TickScale(tuple(response.values), mini).draw(surface, selected=answer, cursor=None, focused=False)
            elif _kind(item) not in _WIDGET_KINDS.values():
                BoxScale(tuple(response.values), mini, box=24).draw(
                    surface, fonts, selected=answer, cursor=None, focused=False
                )
            if isinstance(response, BipolarResponse):
                _draw_anchors(surface, fonts, item, mini, gap=10, size=theme.TINY, colour=theme.MUTED, right=False)
            draw_line(
                surface,
                fonts,
                texts.CHANGE,
                (rect.right - 16, rect.centery),
                theme.TINY,
                theme.ACCENT,
                anchor="midright",
            )

    def screenshot_tags(self) -> tuple[str, ...]:
        page = "review" if self.form.on_review else f"page{self.form.page + 1}"
        tags = [f"questionnaire-{self.instrument.id}-{page}"]
        if any(self.form.texts.get(i) for i in self.instrument.item_ids):
            tags.append(f"questionnaire-{self.instrument.id}-{page}-typed")  # a free text with something typed in it
        return tuple(tags)
