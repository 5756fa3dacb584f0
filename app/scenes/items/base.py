"""What every item view of a questionnaire page shares: its frame, the keyboard and mouse state inside items, replies.

An item view is one question on a page, laid out from its top edge: it knows its
height (for pagination), its widget, how to draw itself with the form's answers,
what its own keys and clicks do, how it reads on the review and where a scripted
participant clicks it. Views keep no answers (``app.forms.FormState`` does) and
drawing changes nothing. The scene owns the page flow (pages, focus between
items and buttons, messages, submit) and talks to items only through
``ItemView``.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from enum import Enum
from functools import cached_property
from typing import ClassVar

import pygame

from app import theme
from app.clock import WallTime
from app.forms import FormState
from app.intents import Intent, PointerMoved, PointerPressed, PointerReleased
from app.theme import Colour, FontBook
from app.widgets.form_fields import ChoiceRow
from app.widgets.scales import BoxScale, TickScale
from app.widgets.text import draw_line, draw_paragraph, fit, paragraph_height
from questionnaires import Item
from study_protocol import texts

Point = tuple[int, int]


@dataclass(frozen=True)
class Frame:
    """Where a page's items go: the fonts, the content's left edge and width, whether questions are numbered."""

    fonts: FontBook
    left: int
    width: int
    numbered: bool
    """Questions carry their number ("3. ..."), unless the form has a single item."""


@dataclass
class Interaction:
    """What the keyboard and the mouse are doing inside the page's items (not answers: those are the form's)."""

    decline_focus: bool = False
    """The focused item's "prefer not to say" box has the focus (not its text field)."""
    grabbed: str | None = None
    """The ranking item whose highlighted entry is picked up (moved by Up / Down)."""
    rank_cursor: dict[str, int] = field(default_factory=dict)
    """The highlighted entry of each ranking item."""
    drag: tuple[str, int] | None = None
    """A ranking entry held by the mouse: (item, its index now)."""

    def ranking_cursor(self, item_id: str) -> int:
        """The highlighted entry of a ranking item (0 = rank 1)."""
        return self.rank_cursor.get(item_id, 0)

    def leave_item(self) -> None:
        """The focus moves to another target: the decline box and a picked-up entry let go."""
        self.decline_focus, self.grabbed = False, None


class Reply(Enum):
    """What an item view did with an intent, and so what the scene does next."""

    PASS = "pass"
    """Not the item's: the scene's own keys (focus, the cursor, buttons) get it, or a click goes to the next item."""
    TAKEN = "taken"
    """Used; nothing more to do."""
    TYPED = "typed"
    """Text was typed or erased: the scene's message becomes the item's ``problem``."""
    NEXT = "next"
    """Used; the focus moves on to the next target (Enter in a typed field)."""
    FOCUS = "focus"
    """A press on the item: it takes the focus."""


def draw_anchors(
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


@dataclass(frozen=True)
class ItemView:
    """One item on a page, from ``top``; subclasses are the item kinds' views (``app.scenes.items.VIEWS``)."""

    item: Item
    frame: Frame
    top: int = 0
    """The top edge of the item's question (its focus highlight starts 4 pixels above)."""

    gap: ClassVar[int] = 18
    """Space below the item before the next one."""
    header_height: ClassVar[int] = 0
    """Height of the column labels a page of these items has above its first item (the SUS's anchors, box numbers)."""

    @classmethod
    def variant(cls, item: Item) -> type[ItemView]:
        """The view class for ``item`` (this one; a kind whose items come in two layouts picks one)."""
        return cls

    def placed(self, top: int) -> ItemView:
        """The same view with its top edge at ``top``."""
        return replace(self, top=top)

    # ------------------------------------------------------------------ layout
    @property
    def text_width(self) -> int:
        """Width of the question's paragraph."""
        return self.frame.width

    @property
    def question(self) -> str:
        """The question as drawn: numbered, unless it is the form's only item."""
        item = self.item
        return f"{item.number}. {item.text}" if self.frame.numbered else item.text

    @cached_property
    def text_height(self) -> int:
        """Height of the question's paragraph (0 without a question)."""
        if not self.item.text:
            return 0
        return paragraph_height(self.frame.fonts, self.question, self.text_width, theme.BODY, spacing=1.0)

    @cached_property
    def height(self) -> int:
        """The item's height on the page (its gap not counted)."""
        raise NotImplementedError

    @property
    def rect(self) -> pygame.Rect:
        """The whole item (its focus highlight)."""
        frame = self.frame
        return pygame.Rect(frame.left - 16, self.top - 4, frame.width + 32, self.height + 4)

    @property
    def review_extra(self) -> int:
        """Height the item's review row needs beyond one line."""
        return 0

    # ------------------------------------------------------------------ drawing
    def draw(self, surface: pygame.Surface, form: FormState, ui: Interaction, *, focused: bool) -> None:
        """The item with its answer, cursor and focus (the highlight behind it is the scene's)."""
        raise NotImplementedError

    def draw_header(self, surface: pygame.Surface, y: int) -> None:
        """Column labels at ``y`` above a page whose first item this is (none by default)."""

    def draw_review(self, surface: pygame.Surface, rect: pygame.Rect, text: str, form: FormState) -> None:
        """The item's review row in ``rect``: ``text`` (its number and label) and its answer."""
        raise NotImplementedError

    def review_answer(self, form: FormState) -> str:
        """The answer in words, for the review."""
        if self.item.id not in form.answers:
            return texts.UNANSWERED
        return str(form.answers[self.item.id])

    # ------------------------------------------------------------------ keys and clicks
    def reads_text(self, ui: Interaction) -> bool:
        """Keys are read as text while this item has the focus."""
        return False

    def on_intent(self, intent: Intent, form: FormState, ui: Interaction, now: WallTime) -> Reply:
        """The item's own keys, before the scene's (none by default)."""
        return Reply.PASS

    def problem(self, form: FormState) -> str:
        """Why what is typed is not an answer, as the scene's message ("" when nothing is wrong)."""
        return ""

    def step(self, dx: int, form: FormState, now: WallTime) -> None:
        """Left / Right: move the cursor (an answer moves with it); an item without a cursor ignores them."""
        if self.item.response.values:
            form.move_cursor(self.item.id, dx, now())

    def choose(self, number: int, form: FormState, now: WallTime) -> None:
        """A digit key picks that box or option (when the item has one)."""
        form.choose_number(self.item.id, number, now())

    def commit(self, form: FormState, now: WallTime) -> None:
        """Enter / Space: the cursor becomes the answer."""
        form.commit_cursor(self.item.id, now())

    def on_pointer(
        self, intent: PointerPressed | PointerReleased, form: FormState, ui: Interaction, now: WallTime
    ) -> Reply:
        """A press or release: PASS when it is not on the item."""
        raise NotImplementedError

    def drag_to(self, intent: PointerMoved | PointerReleased, form: FormState, ui: Interaction, now: WallTime) -> None:
        """The mouse moves what it holds of this item (only a ranking's entries can be held)."""

    # ------------------------------------------------------------------ the scripted participant's view
    def targets(self) -> dict[int, Point]:
        """Screen point of each answer: value -> (x, y)."""
        raise NotImplementedError


class PickView(ItemView):
    """An item answered by picking a value on its widget (boxes, ticks, chips): a press there selects it."""

    @property
    def widget(self) -> BoxScale | TickScale | ChoiceRow:
        """The widget the values are picked on (its ``values``, ``centre(value)`` and ``value_at(pos)``)."""
        raise NotImplementedError

    def on_pointer(
        self, intent: PointerPressed | PointerReleased, form: FormState, ui: Interaction, now: WallTime
    ) -> Reply:
        value = self.widget.value_at(intent.pos)
        if value is None:
            return Reply.PASS
        if isinstance(intent, PointerPressed):
            form.select(self.item.id, value, now())
            return Reply.FOCUS
        return Reply.TAKEN

    def targets(self) -> dict[int, Point]:
        widget = self.widget
        return {v: widget.centre(v) for v in widget.values}


class QuestionView(ItemView):
    """An item of the study's other forms: its question, then its widget below (choices, a field, a ranking)."""

    @cached_property
    def widget_height(self) -> int:
        """Height of the widget under the question."""
        raise NotImplementedError

    @cached_property
    def height(self) -> int:
        return self.text_height + 10 + self.widget_height

    @property
    def widget_top(self) -> int:
        """The top edge of the widget."""
        return self.top + self.text_height + 10

    def draw_question(self, surface: pygame.Surface) -> None:
        """The question's paragraph."""
        frame = self.frame
        rect = pygame.Rect(frame.left, self.rect.top + 4, frame.width, 80)
        draw_paragraph(surface, frame.fonts, self.question, rect, theme.BODY, spacing=1.0)

    def draw_review(self, surface: pygame.Surface, rect: pygame.Rect, text: str, form: FormState) -> None:
        """The answer in words beside a shorter question."""
        fonts = self.frame.fonts
        left = self.frame.left
        question = fit(fonts, text, theme.SMALL, 440)
        draw_line(surface, fonts, question, (left, rect.centery), theme.SMALL, anchor="midleft")
        shown = fit(fonts, self.review_answer(form), theme.SMALL, rect.right - 100 - (left + 460))
        draw_line(surface, fonts, shown, (left + 460, rect.centery), theme.SMALL, theme.ACCENT, anchor="midleft")
