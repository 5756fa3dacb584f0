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

The logic of answering lives in ``app.forms.FormState``; each item kind's layout,
drawing, keys and clicks live in its view (``app.scenes.items``); this module
holds the page flow: the header, pagination, focus between items and buttons,
the messages, the review and submit.
"""

from __future__ import annotations

import pygame

from app import theme
from app.forms import FormState, paginate
from app.intents import (
    Choose,
    Confirm,
    FocusNext,
    InputContext,
    Intent,
    Navigate,
    PointerMoved,
    PointerPressed,
    PointerReleased,
)
from app.scenes.base import ButtonScene, Outcome, SceneContext
from app.scenes.items import Frame, Interaction, ItemView, Reply, draw_review_header, view_for
from app.widgets.button import Button, button_row
from app.widgets.text import draw_line, draw_paragraph, paragraph_height
from questionnaires import Instrument, Item
from study_protocol import texts

MARGIN = 80
TOP = 160
FOOTER = 100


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
        frame = Frame(ctx.fonts, MARGIN, self.content_width, numbered=len(instrument.items) != 1)
        self.views: dict[str, ItemView] = {item.id: view_for(item, frame) for item in instrument.items}
        """Each item's view (laid out from the top of the screen; ``page_layout`` places them)."""
        self.header_height = max((view.header_height for view in self.views.values()), default=0)
        """The column labels above the items (a matrix form's anchors and box numbers)."""
        self.items_top = TOP + self._header_extra() + self.header_height
        available = height - FOOTER - self.items_top
        heights = [view.height + view.gap for view in self.views.values()]
        self.form = FormState(instrument, paginate(instrument.items, heights, available))
        self.item_focus: int | None = 0 if self.form.page_items else None
        """Index of the focused item on the page, or None (a button or nothing is focused); the first at the start."""
        self.interaction = Interaction()
        """The keyboard and mouse inside the items: the decline box's focus, the ranking's highlight and drag."""
        self.message = ""
        self._warned: tuple[str, ...] = ()
        """The items the message asks for; it goes once they are answered."""

    @property
    def decline_focus(self) -> bool:
        """The focused item's "prefer not to say" box has the focus (not its text field)."""
        return self.interaction.decline_focus

    @property
    def grabbed(self) -> str | None:
        """The ranking item whose highlighted entry is picked up (moved by Up / Down)."""
        return self.interaction.grabbed

    def ranking_cursor(self, item_id: str) -> int:
        """The highlighted entry of a ranking item (0 = rank 1)."""
        return self.interaction.ranking_cursor(item_id)

    @property
    def context(self) -> InputContext:  # type: ignore[override]
        """Keys are read as text while a number or free-text field has the focus."""
        view = self.focused_view()
        if view is not None and view.reads_text(self.interaction):
            return InputContext.TEXT
        return InputContext.FORM

    def focused_layout_item(self) -> Item | None:
        """The item with the focus on the page shown (None on the review or when a button has it)."""
        if self.item_focus is None or self.form.on_review:
            return None
        return self.form.page_items[self.item_focus]

    def focused_view(self) -> ItemView | None:
        """The view of the item with the focus on the page shown (None on the review or when a button has it)."""
        item = self.focused_layout_item()
        return None if item is None else self.views[item.id]

    # ------------------------------------------------------------------ layout
    def _header_extra(self) -> int:
        text = self.instrument.instructions
        extra = paragraph_height(self.ctx.fonts, text, self.content_width, theme.BODY) - 28
        if self.instrument.stem:
            extra += 34
        return max(0, extra)

    def page_layout(self) -> list[ItemView]:
        """The views of the page shown, placed one below the other."""
        layouts = []
        y = self.items_top
        for item in self.form.page_items:
            view = self.views[item.id].placed(y)
            layouts.append(view)
            y += view.height + view.gap
        return layouts

    def review_rows(self) -> list[tuple[Item, pygame.Rect]]:
        """The review's rows, one per item, each clickable to change it."""
        rows = []
        top = TOP + 16
        available = self.ctx.size[1] - FOOTER - top
        height = min(44, available // max(len(self.instrument.items), 1))
        for item in self.instrument.items:
            extra = self.views[item.id].review_extra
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
            self.item_focus, self.focus = page_ids.index(missing[0]), None
        else:
            self._go_to(missing[0])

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
        self.interaction.leave_item()
        targets = self._targets()
        current = self._current_target()
        index = targets.index(current) + step if current in targets else (0 if step > 0 else len(targets) - 1)
        target, position = targets[index % len(targets)]
        if target in ("item", "row"):
            self.item_focus, self.focus = position, None
        else:
            self.item_focus, self.focus = None, target

    def on_intent(self, intent: Intent) -> None:
        self._on_intent(intent)
        self._forget_answered_warning()  # no stale "unanswered: ..." on a page answered since

    def _on_intent(self, intent: Intent) -> None:
        now = self.ctx.wall_time
        form, ui = self.form, self.interaction
        if ui.drag is not None and isinstance(intent, PointerMoved | PointerReleased):
            held = next((view for view in self.page_layout() if view.item.id == ui.drag[0]), None)
            if held is not None:
                held.drag_to(intent, form, ui, now)
                return
            ui.drag = None  # keys left the page while the mouse held an entry: the drag ends, the order stays
        if isinstance(intent, PointerPressed | PointerReleased) and self._pointer(intent):
            return
        view = self.focused_view()
        if view is not None:
            reply = view.on_intent(intent, form, ui, now)
            if reply is Reply.TYPED:
                self.message = view.problem(form)
            if reply is Reply.NEXT:
                self._move_focus(1)
            if reply is not Reply.PASS:
                return
        if isinstance(intent, FocusNext):
            self._move_focus(-1 if intent.backward else 1)
            return
        if isinstance(intent, Navigate):
            if intent.dy:
                self._move_focus(intent.dy)
            elif view is not None:
                view.step(intent.dx, form, now)
            elif self.focus is not None:
                self._move_focus(intent.dx)
            return
        if isinstance(intent, Choose) and view is not None:
            view.choose(intent.number, form, now)
            return
        if isinstance(intent, Confirm) and self.item_focus is not None:
            if form.on_review:
                self._go_to(self.instrument.items[self.item_focus].id)
            else:
                view.commit(form, now)
            return
        self.handle_buttons(intent)

    def _pointer(self, intent: PointerPressed | PointerReleased) -> bool:
        """Clicks on items (answer them) and review rows (change them); True if used."""
        if self.form.on_review:
            if isinstance(intent, PointerReleased):
                for item, rect in self.review_rows():
                    if rect.collidepoint(intent.pos):
                        self._go_to(item.id)
                        return True
            return False
        for index, view in enumerate(self.page_layout()):
            reply = view.on_pointer(intent, self.form, self.interaction, self.ctx.wall_time)
            if reply is Reply.FOCUS:
                self.item_focus, self.focus = index, None
            if reply is not Reply.PASS:
                return True
        return False

    def _go_to(self, item_id: str) -> None:
        """Show the page of ``item_id`` with the focus on it (to change it, or to answer it)."""
        self.form.go_to_item(item_id)
        self.item_focus, self.focus = self.form.pages[self.form.page].index(item_id), None

    # ------------------------------------------------------------------ the scripted participant's view
    def item_targets(self) -> dict[str, dict[int, tuple[int, int]]]:
        """Screen point of every answer of every item on the page: item id -> value -> (x, y).

        A free-text or number field maps 0 to its box (and 1 to its "prefer not to
        say" box); a ranking maps each row index to the middle of its row.
        """
        return {view.item.id: view.targets() for view in self.page_layout()}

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
            views = self.page_layout()
            if views:
                views[0].draw_header(surface, self.items_top - self.header_height)
            for index, view in enumerate(views):
                focused = index == self.item_focus
                if focused:
                    _draw_focus_band(surface, view.rect)
                view.draw(surface, form, self.interaction, focused=focused)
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

    def review_answer(self, item: Item) -> str:
        """An answer in words, for the review."""
        return self.views[item.id].review_answer(self.form)

    def _draw_review(self, surface: pygame.Surface) -> None:
        fonts = self.ctx.fonts
        rows = self.review_rows()
        if self.header_height and rows:
            draw_review_header(surface, fonts, *rows[0])
        for index, (item, rect) in enumerate(rows):
            if index == self.item_focus:
                pygame.draw.rect(surface, theme.PANEL, rect, border_radius=8)
                pygame.draw.rect(surface, theme.FOCUS, rect, width=2, border_radius=8)
            label = item.label or item.text or f"{item.left_anchor} - {item.right_anchor}"
            self.views[item.id].draw_review(surface, rect, f"{item.number}. {label}", self.form)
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


def _draw_focus_band(surface: pygame.Surface, rect: pygame.Rect) -> None:
    """The focused item's highlight: a panel behind it with a bar at its left edge."""
    pygame.draw.rect(surface, theme.PANEL, rect, border_radius=10)
    pygame.draw.rect(surface, theme.FOCUS, pygame.Rect(rect.left, rect.top, 5, rect.height), border_radius=3)
