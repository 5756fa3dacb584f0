"""A questionnaire being filled in, without pygame: pages, answers, the keyboard cursor, the review.

Rules (docs/instruments.md): every item is required and nothing is pre-selected.
An unanswered item has only a keyboard cursor (starting in the middle of the
scale); the cursor is not an answer until the participant commits it. Each page
must be complete before the next one; after the last page a review lists every
answer, from where any item can be changed, and only a complete form can be
submitted. Each answer keeps the time it was (last) given.

The other item kinds follow the same rules:

- single choice: as a box scale (the cursor starts on the first option);
- number: typed digits (``type_number``); it is answered while the text is a
  whole number in range, and ``number_problem`` says why it is not;
- free text: typed text within the character limit (``type_text``, ``erase``);
  an optional item is answered (with ``""``) from the start; "prefer not to say"
  (``toggle_decline``) answers None and keeps the typed text aside;
- ranking: shown in the order the options were met; the order is not an answer
  until the participant moves an entry (``move_entry``, ``place``) or keeps the
  order (``confirm_ranking``), as a cursor is not an answer.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

from questionnaires import Answer, CheckedAnswers, FreeTextResponse, Instrument, Item, RankingResponse, check_answers

INT_TEXT = "-0123456789"


def paginate(items: Sequence[Item], heights: Sequence[int], available: int) -> tuple[tuple[str, ...], ...]:
    """Items in order onto as few pages of ``available`` pixels as possible, balanced in length.

    The number of pages is the greedy one; the items are then spread as evenly as
    that number allows (10 SUS items on two pages: 5 and 5, not 8 and 2). An item
    taller than a page gets a page of its own.
    """
    if len(items) != len(heights):
        raise ValueError(f"expected one height per item, got {len(heights)} heights for {len(items)} items")
    if not items:
        return ()
    greedy: list[list[int]] = []
    used = available + 1
    for index, height in enumerate(heights):
        if used + height > available:
            greedy.append([])
            used = 0
        greedy[-1].append(index)
        used += height
    n_pages = len(greedy)
    per_page = -(-len(items) // n_pages)
    balanced = [list(range(start, min(start + per_page, len(items)))) for start in range(0, len(items), per_page)]
    fits = len(balanced) == n_pages and all(
        sum(heights[i] for i in page) <= available or len(page) == 1 for page in balanced
    )
    chosen = balanced if fits else greedy
    return tuple(tuple(items[i].id for i in page) for page in chosen)


@dataclass
class FormState:
    """One instrument's form in progress."""

    instrument: Instrument
    pages: tuple[tuple[str, ...], ...]
    page: int = 0
    """Index of the page shown; ``len(pages)`` is the review."""
    answers: dict[str, Answer] = field(default_factory=dict)
    answered_at: dict[str, float] = field(default_factory=dict)
    """Wall time at which each answer was (last) given."""
    cursors: dict[str, int] = field(default_factory=dict)
    changes: int = 0
    """Answers replaced by another value (on the page or from the review)."""
    texts: dict[str, str] = field(default_factory=dict)
    """What is typed in each free-text and number item (kept while "prefer not to say" is ticked)."""
    orders: dict[str, list[str]] = field(default_factory=dict)
    """The order shown of each ranking item (option ids, rank 1 first)."""

    def __post_init__(self) -> None:
        flat = [item_id for page in self.pages for item_id in page]
        if flat != list(self.instrument.item_ids):
            raise ValueError(
                f"{self.instrument.key}: expected the pages to hold every item once in form order, got {flat}"
            )
        for item in self.instrument.items:
            response = item.response
            if isinstance(response, RankingResponse):
                self.orders[item.id] = list(response.option_ids)
            elif isinstance(response, FreeTextResponse) and response.optional:
                self.answers[item.id] = ""

    # ------------------------------------------------------------------ where we are
    @property
    def on_review(self) -> bool:
        """The review page is shown."""
        return self.page == len(self.pages)

    @property
    def page_items(self) -> tuple[Item, ...]:
        """The items of the page shown (none on the review)."""
        if self.on_review:
            return ()
        return tuple(self.instrument.item(item_id) for item_id in self.pages[self.page])

    def missing(self, page: int | None = None) -> tuple[str, ...]:
        """Unanswered items of ``page`` (all pages when None)."""
        ids = self.instrument.item_ids if page is None else self.pages[page]
        return tuple(item_id for item_id in ids if item_id not in self.answers)

    @property
    def complete(self) -> bool:
        """Every item is answered."""
        return not self.missing()

    def page_of(self, item_id: str) -> int:
        """The page holding ``item_id``."""
        for index, page in enumerate(self.pages):
            if item_id in page:
                return index
        raise KeyError(f"{self.instrument.key} has no item {item_id!r}")

    # ------------------------------------------------------------------ answering
    def cursor(self, item_id: str) -> int:
        """The keyboard cursor of an item: its answer, else where it was moved, else the middle (a choice: the first)."""
        if item_id in self.answers:
            return self.answers[item_id]  # type: ignore[return-value]
        if item_id in self.cursors:
            return self.cursors[item_id]
        item = self.instrument.item(item_id)
        values = item.response.values
        if not values:
            raise ValueError(f"{self.instrument.key} item {item_id!r}: a {item.kind} item has no cursor")
        return values[0] if item.kind == "single_choice" else values[len(values) // 2]

    def select(self, item_id: str, value: int, when: float) -> None:
        """Answer ``item_id`` with ``value`` (a click, a digit, a committed cursor)."""
        item = self.instrument.item(item_id)
        if value not in item.response.values:
            raise ValueError(
                f"{self.instrument.key} item {item_id!r}: expected {item.response.expected()}, got {value!r}"
            )
        if item_id in self.answers and self.answers[item_id] != value:
            self.changes += 1
        self.answers[item_id] = value
        self.answered_at[item_id] = when
        self.cursors[item_id] = value

    def move_cursor(self, item_id: str, steps: int, when: float) -> None:
        """Arrow keys: move the cursor; an item already answered changes its answer with it."""
        values = list(self.instrument.item(item_id).response.values)
        index = min(max(values.index(self.cursor(item_id)) + steps, 0), len(values) - 1)
        if item_id in self.answers:
            self.select(item_id, values[index], when)
        else:
            self.cursors[item_id] = values[index]

    def commit_cursor(self, item_id: str, when: float) -> None:
        """Enter / Space on an item: the cursor becomes the answer."""
        self.select(item_id, self.cursor(item_id), when)

    def choose_number(self, item_id: str, number: int, when: float) -> bool:
        """Digit key ``number`` picks box ``number`` (1-based) of a box item; False if it has no such box."""
        values = list(self.instrument.item(item_id).response.values)
        if len(values) > 9 or not 1 <= number <= len(values):
            return False
        self.select(item_id, values[number - 1], when)
        return True

    # ------------------------------------------------------------------ pages
    def next_page(self) -> tuple[str, ...]:
        """Go on if the page is complete; the unanswered items that keep it (empty when it moved on)."""
        if self.on_review:
            return ()
        missing = self.missing(self.page)
        if not missing:
            self.page += 1
        return missing

    def previous_page(self) -> None:
        """Go back one page (from the review: to the last page)."""
        self.page = max(0, self.page - 1)

    def go_to_item(self, item_id: str) -> None:
        """Show the page of ``item_id`` (from the review, to change it)."""
        self.page = self.page_of(item_id)

    def go_to_review(self) -> None:
        """Jump to the review (allowed when the form is complete)."""
        if not self.complete:
            raise ValueError(f"{self.instrument.key}: cannot review with unanswered items {list(self.missing())}")
        self.page = len(self.pages)

    # ------------------------------------------------------------------ typed answers
    def text(self, item_id: str) -> str:
        """What is typed in a free-text or number item."""
        return self.texts.get(item_id, "")

    def declined(self, item_id: str) -> bool:
        """Whether "prefer not to say" is ticked for a free-text item."""
        return item_id in self.answers and self.answers[item_id] is None

    def _free_text(self, item_id: str) -> FreeTextResponse:
        response = self.instrument.item(item_id).response
        if not isinstance(response, FreeTextResponse):
            raise ValueError(
                f"{self.instrument.key} item {item_id!r}: expected a free-text item, got a {response.kind} item"
            )
        return response

    def _set_text(self, item_id: str, text: str, when: float) -> None:
        response = self._free_text(item_id)
        self.texts[item_id] = text
        if text.strip() or response.optional:
            self.answers[item_id] = text
            self.answered_at[item_id] = when
        else:
            self.answers.pop(item_id, None)

    def type_text(self, item_id: str, typed: str, when: float) -> None:
        """Typing in a free-text item (cut at its character limit); it un-ticks "prefer not to say"."""
        limit = self._free_text(item_id).max_length
        self._set_text(item_id, (self.text(item_id) + typed)[:limit], when)

    def erase(self, item_id: str, when: float) -> None:
        """Backspace in a free-text or number item."""
        if self.instrument.item(item_id).kind == "number":
            self.type_number(item_id, "", when, erase=True)
        else:
            self._set_text(item_id, self.text(item_id)[:-1], when)

    def toggle_decline(self, item_id: str, when: float) -> None:
        """Tick or un-tick "prefer not to say" (the typed text comes back when un-ticked)."""
        if not self._free_text(item_id).decline_label:
            raise ValueError(f"{self.instrument.key} item {item_id!r} offers no 'prefer not to say'")
        if self.declined(item_id):
            self.answers.pop(item_id)
            self._set_text(item_id, self.text(item_id), when)
        else:
            self.answers[item_id] = None
            self.answered_at[item_id] = when

    def type_number(self, item_id: str, typed: str, when: float, *, erase: bool = False) -> None:
        """Digits (and a minus) typed into a number item; other characters are not taken."""
        item = self.instrument.item(item_id)
        text = self.text(item_id)[:-1] if erase else self.text(item_id) + "".join(c for c in typed if c in INT_TEXT)
        text = text[:12]
        self.texts[item_id] = text
        try:
            value = int(text)
        except ValueError:
            self.answers.pop(item_id, None)
            return
        if value in item.response.values:
            if item_id in self.answers and self.answers[item_id] != value:
                self.changes += 1
            self.answers[item_id] = value
            self.answered_at[item_id] = when
        else:
            self.answers.pop(item_id, None)

    def number_problem(self, item_id: str) -> str:
        """Why a number item with something typed is not answered ("" when it is, or nothing is typed)."""
        if item_id in self.answers or not self.text(item_id):
            return ""
        item = self.instrument.item(item_id)
        return f"expected {item.response.expected()}, got {self.text(item_id)!r}"

    # ------------------------------------------------------------------ rankings
    def order(self, item_id: str) -> list[str]:
        """The order shown of a ranking item (option ids, rank 1 first)."""
        return list(self.orders[item_id])

    def _ranked(self, item_id: str, order: list[str], when: float) -> None:
        if item_id in self.answers and tuple(order) != self.answers[item_id]:
            self.changes += 1
        self.orders[item_id] = order
        self.answers[item_id] = tuple(order)
        self.answered_at[item_id] = when

    def place(self, item_id: str, from_index: int, to_index: int, when: float) -> None:
        """Move the entry at ``from_index`` to ``to_index`` (a drag); the order becomes the answer."""
        order = self.order(item_id)
        if not (0 <= from_index < len(order) and 0 <= to_index < len(order)):
            raise ValueError(f"expected ranks 1..{len(order)}, got a move from {from_index + 1} to {to_index + 1}")
        order.insert(to_index, order.pop(from_index))
        self._ranked(item_id, order, when)

    def move_entry(self, item_id: str, index: int, steps: int, when: float) -> int:
        """Move the entry at ``index`` up (negative) or down by ``steps`` ranks; its new index."""
        target = min(max(index + steps, 0), len(self.orders[item_id]) - 1)
        self.place(item_id, index, target, when)
        return target

    def confirm_ranking(self, item_id: str, when: float) -> None:
        """Keep the order shown as the answer."""
        self._ranked(item_id, self.order(item_id), when)

    def submit(self) -> CheckedAnswers:
        """The checked answers of a complete form (``questionnaires.AnswerError`` otherwise), for the ledger to store."""
        return check_answers(self.instrument, self.answers)
