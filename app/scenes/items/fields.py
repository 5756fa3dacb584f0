"""The item views of the study's other forms that are chosen or typed: a single choice, a number, a free text.

- ``ChoiceView``: options as chips in rows; a click, Left / Right and Enter, or a
  digit choose one (the cursor starts on the first option).
- ``NumberView``: a short field read as typed text while focused (digits and a
  minus; its range beside it); Enter goes on to the next item.
- ``FreeTextView``: a box of one to four lines with a character count; an item
  that offers "Prefer not to say" has a checkbox after the field, which Tab
  reaches and Enter / Space ticks.
"""

from __future__ import annotations

from functools import cached_property

import pygame

from app import theme
from app.clock import WallTime
from app.forms import FormState
from app.intents import Confirm, Erase, FocusNext, Intent, Navigate, PointerPressed, PointerReleased, TextTyped
from app.scenes.items.base import Interaction, PickView, Point, QuestionView, Reply
from app.widgets.form_fields import CHIP_GAP, CHIP_HEIGHT, Checkbox, ChoiceRow, TextBox, chip_rows
from app.widgets.text import draw_line
from questionnaires import FreeTextResponse
from study_protocol import texts

NUMBER_WIDTH = 160
"""Width of a number's field."""


class ChoiceView(QuestionView, PickView):
    """A single choice: its question, then its options as chips."""

    @cached_property
    def widget_height(self) -> int:
        rows = chip_rows(self.frame.fonts, self.item.response.options, self.frame.width)
        return rows * (CHIP_HEIGHT + CHIP_GAP) - CHIP_GAP

    @cached_property
    def widget(self) -> ChoiceRow:
        frame = self.frame
        return ChoiceRow(
            self.item.response.options, pygame.Rect(frame.left, self.widget_top, frame.width, 0), frame.fonts
        )

    def draw(self, surface: pygame.Surface, form: FormState, ui: Interaction, *, focused: bool) -> None:
        self.draw_question(surface)
        item = self.item
        self.widget.draw(surface, selected=form.answers.get(item.id), cursor=form.cursor(item.id), focused=focused)

    def review_answer(self, form: FormState) -> str:
        if self.item.id not in form.answers:
            return texts.UNANSWERED
        return self.item.response.label(form.answers[self.item.id])


class _FieldView(QuestionView):
    """A typed item: a text box that reads keys as text while focused (unless its decline box has the focus)."""

    @property
    def placeholder(self) -> str:
        """The greyed text of the empty box."""
        return ""

    @cached_property
    def widget(self) -> TextBox:
        """The text box."""
        raise NotImplementedError

    @property
    def decline(self) -> Checkbox | None:
        """The "prefer not to say" box, when the item offers one."""
        return None

    def reads_text(self, ui: Interaction) -> bool:
        return not ui.decline_focus

    def draw(self, surface: pygame.Surface, form: FormState, ui: Interaction, *, focused: bool) -> None:
        self.draw_question(surface)
        item, fonts = self.item, self.frame.fonts
        declined = form.declined(item.id)
        self.widget.draw(
            surface,
            fonts,
            form.text(item.id),
            focused=focused and not ui.decline_focus and not declined,
            placeholder=self.placeholder,
            disabled=declined,
        )
        self.draw_beside(surface)
        if self.decline is not None:
            self.decline.draw(surface, fonts, checked=declined, focused=focused and ui.decline_focus)

    def draw_beside(self, surface: pygame.Surface) -> None:
        """What stands right of the box (nothing by default)."""

    def on_intent(self, intent: Intent, form: FormState, ui: Interaction, now: WallTime) -> Reply:
        """Text and Backspace edit the field; Enter goes on to the next target."""
        if isinstance(intent, TextTyped | Erase) and not ui.decline_focus:
            when = now()
            if isinstance(intent, Erase):
                form.erase(self.item.id, when)
            else:
                self.type(intent.text, form, when)
            return Reply.TYPED
        reply = self.box_keys(intent, form, ui, now)
        if reply is not Reply.PASS:
            return reply
        return Reply.NEXT if isinstance(intent, Confirm) else Reply.PASS

    def type(self, text: str, form: FormState, when: float) -> None:
        """``text`` typed into the field."""
        raise NotImplementedError

    def box_keys(self, intent: Intent, form: FormState, ui: Interaction, now: WallTime) -> Reply:
        """Keys of the decline box (none by default)."""
        return Reply.PASS

    def on_pointer(
        self, intent: PointerPressed | PointerReleased, form: FormState, ui: Interaction, now: WallTime
    ) -> Reply:
        """A press on the decline box toggles it and focuses it; on the field it focuses the field."""
        pressed = isinstance(intent, PointerPressed)
        if self.decline is not None and self.decline.contains(intent.pos):
            if pressed:
                form.toggle_decline(self.item.id, now())
                ui.decline_focus = True
                return Reply.FOCUS
            return Reply.TAKEN
        if self.widget.rect.collidepoint(intent.pos):
            if pressed:
                ui.decline_focus = False
                return Reply.FOCUS
            return Reply.TAKEN
        return Reply.PASS

    def targets(self) -> dict[int, Point]:
        """0: the field; 1: the "prefer not to say" box, when there is one."""
        targets = {0: self.widget.rect.center}
        if self.decline is not None:
            targets[1] = (self.decline.rect.left + 13, self.decline.rect.centery)
        return targets


class NumberView(_FieldView):
    """A whole number typed into a short field, its range beside it."""

    @property
    def placeholder(self) -> str:
        return texts.NUMBER_PLACEHOLDER

    @cached_property
    def widget_height(self) -> int:
        return 46

    @cached_property
    def widget(self) -> TextBox:
        return TextBox(pygame.Rect(self.frame.left, self.widget_top, NUMBER_WIDTH, 44), 12, 1)

    def draw_beside(self, surface: pygame.Surface) -> None:
        response, box = self.item.response, self.widget.rect
        hint = texts.number_hint(response.minimum, response.maximum)
        draw_line(
            surface, self.frame.fonts, hint, (box.right + 16, box.centery), theme.SMALL, theme.MUTED, anchor="midleft"
        )

    def type(self, text: str, form: FormState, when: float) -> None:
        form.type_number(self.item.id, text, when)

    def problem(self, form: FormState) -> str:
        problem = form.number_problem(self.item.id)
        return texts.item_problem(self.item.number, problem) if problem else ""


def _text_lines(response: FreeTextResponse) -> int:
    """Lines of a free-text box: one for a short answer, more for a comment."""
    return 1 if response.max_length <= 80 else 3 if response.max_length <= 800 else 4


class FreeTextView(_FieldView):
    """Free text in a box of one to four lines, with "Prefer not to say" after it when the item offers that."""

    @property
    def placeholder(self) -> str:
        return texts.TEXT_PLACEHOLDER

    @property
    def _box_height(self) -> int:
        return _text_lines(self.item.response) * self.frame.fonts.line_height(theme.BODY) + 20

    @cached_property
    def widget_height(self) -> int:
        return self._box_height + 18

    @cached_property
    def widget(self) -> TextBox:
        response, frame = self.item.response, self.frame
        width = frame.width - 260 if response.decline_label else frame.width
        box = pygame.Rect(frame.left, self.widget_top, width, self._box_height)
        return TextBox(box, response.max_length, _text_lines(response))

    @cached_property
    def decline(self) -> Checkbox | None:
        label = self.item.response.decline_label
        if not label:
            return None
        box = self.widget.rect
        return Checkbox(pygame.Rect(box.right + 30, box.top, 230, box.height), label)

    def type(self, text: str, form: FormState, when: float) -> None:
        form.type_text(self.item.id, text, when)

    def box_keys(self, intent: Intent, form: FormState, ui: Interaction, now: WallTime) -> Reply:
        """Tab moves between the field and its "prefer not to say" box; Enter / Space toggles the box."""
        if not self.item.response.decline_label:
            return Reply.PASS
        when = now()
        if isinstance(intent, FocusNext) and intent.backward == ui.decline_focus:
            ui.decline_focus = not ui.decline_focus
            return Reply.TAKEN
        if isinstance(intent, Confirm) and ui.decline_focus:
            form.toggle_decline(self.item.id, when)
            return Reply.TAKEN
        if isinstance(intent, Navigate | FocusNext):
            ui.decline_focus = False
        return Reply.PASS

    def review_answer(self, form: FormState) -> str:
        item_id = self.item.id
        if item_id not in form.answers:
            return texts.UNANSWERED
        value = form.answers[item_id]
        if value is None:
            return self.item.response.decline_label
        return " ".join(str(value).split()) or texts.LEFT_EMPTY
