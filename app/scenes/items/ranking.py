"""The ranking's item view: the options in rank order, moved by keys or dragged with the mouse.

Up / Down move the highlight; Enter picks the highlighted entry up, Up / Down
then move it and Enter puts it down; a digit moves it straight to that rank. The
mouse drags an entry from row to row. The order shown is not an answer until an
entry is moved or the order is kept (Enter twice), as a cursor is not an answer.
"""

from __future__ import annotations

from functools import cached_property

import pygame

from app import theme
from app.clock import WallTime
from app.forms import FormState
from app.intents import Choose, Confirm, FocusNext, Intent, Navigate, PointerMoved, PointerPressed, PointerReleased
from app.scenes.items.base import Interaction, Point, QuestionView, Reply
from app.widgets.form_fields import ROW_HEIGHT, RankingList
from app.widgets.text import draw_line, fit
from study_protocol import texts

REVIEW_LINE = 26
"""The height of each further entry of a ranking on the review."""


class RankingView(QuestionView):
    """A ranking: its question, then one row per option in the order shown."""

    gap = 14

    @cached_property
    def widget_height(self) -> int:
        return max(len(self.item.response.options), 1) * ROW_HEIGHT

    @cached_property
    def widget(self) -> RankingList:
        n = len(self.item.response.options)
        return RankingList(n, pygame.Rect(self.frame.left, self.widget_top, min(self.frame.width, 720), n * ROW_HEIGHT))

    @property
    def review_extra(self) -> int:
        return REVIEW_LINE * (len(self.item.response.options) - 1)

    def draw(self, surface: pygame.Surface, form: FormState, ui: Interaction, *, focused: bool) -> None:
        self.draw_question(surface)
        item, fonts, widget = self.item, self.frame.fonts, self.widget
        labels = [item.response.label(option) for option in form.order(item.id)]
        grabbed = ui.grabbed == item.id or bool(ui.drag)
        widget.draw(surface, fonts, labels, cursor=ui.ranking_cursor(item.id), grabbed=grabbed, focused=focused)
        if item.id not in form.answers:
            where = (widget.rect.right + 24, widget.rect.top + 10)
            draw_line(surface, fonts, texts.RANKING_NOT_ANSWERED, where, theme.SMALL, theme.MUTED)

    def review_answer(self, form: FormState) -> str:
        if self.item.id not in form.answers:
            return texts.UNANSWERED
        label = self.item.response.label
        return "   ".join(f"{rank}. {label(o)}" for rank, o in enumerate(form.answers[self.item.id], start=1))

    def draw_review(self, surface: pygame.Surface, rect: pygame.Rect, text: str, form: FormState) -> None:
        """The question beside the ranking, one entry a line."""
        fonts, left, item = self.frame.fonts, self.frame.left, self.item
        first = rect.top + 20
        draw_line(surface, fonts, fit(fonts, text, theme.SMALL, 440), (left, first), theme.SMALL, anchor="midleft")
        entries = [f"{rank}. {item.response.label(o)}" for rank, o in enumerate(form.order(item.id), start=1)]
        shown = entries if item.id in form.answers else [texts.UNANSWERED]
        for line, entry in enumerate(shown):
            where = (left + 460, first + line * REVIEW_LINE)
            draw_line(surface, fonts, entry, where, theme.SMALL, theme.ACCENT, anchor="midleft")

    def on_intent(self, intent: Intent, form: FormState, ui: Interaction, now: WallTime) -> Reply:
        """Up / Down move the highlight (or the picked-up entry), Enter picks up and puts down, digits move to a rank."""
        when = now()
        item_id = self.item.id
        n = len(form.order(item_id))
        cursor = ui.ranking_cursor(item_id)
        if isinstance(intent, Confirm):
            if ui.grabbed == item_id:
                ui.grabbed = None
                form.confirm_ranking(item_id, when)
            else:
                ui.grabbed = item_id
            return Reply.TAKEN
        if isinstance(intent, Choose) and 1 <= intent.number <= n:
            ui.rank_cursor[item_id] = form.move_entry(item_id, cursor, intent.number - 1 - cursor, when)
            return Reply.TAKEN
        if isinstance(intent, Navigate) and intent.dy:
            if ui.grabbed == item_id:
                ui.rank_cursor[item_id] = form.move_entry(item_id, cursor, intent.dy, when)
                return Reply.TAKEN
            if 0 <= cursor + intent.dy < n:
                ui.rank_cursor[item_id] = cursor + intent.dy
                return Reply.TAKEN
        if isinstance(intent, FocusNext | Navigate):
            ui.grabbed = None
        return Reply.PASS

    def on_pointer(
        self, intent: PointerPressed | PointerReleased, form: FormState, ui: Interaction, now: WallTime
    ) -> Reply:
        """A press on an entry takes hold of it (the mouse then drags it)."""
        row = self.widget.index_at(intent.pos)
        if row is None:
            return Reply.PASS
        if isinstance(intent, PointerPressed):
            ui.grabbed = None
            ui.rank_cursor[self.item.id] = row
            ui.drag = (self.item.id, row)
            return Reply.FOCUS
        return Reply.TAKEN

    def drag_to(self, intent: PointerMoved | PointerReleased, form: FormState, ui: Interaction, now: WallTime) -> None:
        """The held entry follows the pointer from row to row; released, it stays there."""
        item_id, index = ui.drag
        target = self.widget.slot_at(intent.pos[1])
        if target != index:
            form.place(item_id, index, target, now())
        ui.rank_cursor[item_id] = target
        ui.drag = None if isinstance(intent, PointerReleased) else (item_id, target)
        if isinstance(intent, PointerReleased):
            form.confirm_ranking(item_id, now())

    def targets(self) -> dict[int, Point]:
        """Each row index -> the middle of its row."""
        return {i: self.widget.centre(i) for i in range(self.widget.n)}
