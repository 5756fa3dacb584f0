"""A questionnaire being filled in, without pygame: pages, answers, the keyboard cursor, the review.

Rules (instruments.md): every item is required and nothing is pre-selected.
An unanswered item has only a keyboard cursor (starting in the middle of the
scale); the cursor is not an answer until the participant commits it. Each page
must be complete before the next one; after the last page a review lists every
answer, from where any item can be changed, and only a complete form can be
submitted. Each answer keeps the time it was (last) given.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

from questionnaires import CheckedAnswers, Instrument, Item, check_answers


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
    answers: dict[str, int] = field(default_factory=dict)
    answered_at: dict[str, float] = field(default_factory=dict)
    """Wall time at which each answer was (last) given."""
    cursors: dict[str, int] = field(default_factory=dict)
    changes: int = 0
    """Answers replaced by another value (on the page or from the review)."""

    def __post_init__(self) -> None:
        flat = [item_id for page in self.pages for item_id in page]
        if flat != list(self.instrument.item_ids):
            raise ValueError(
                f"{self.instrument.key}: expected the pages to hold every item once in form order, got {flat}"
            )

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
        """The keyboard cursor of an item: its answer, else where it was moved, else the middle."""
        if item_id in self.answers:
            return self.answers[item_id]
        if item_id in self.cursors:
            return self.cursors[item_id]
        values = self.instrument.item(item_id).response.values
        return values[len(values) // 2]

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

    def submit(self) -> CheckedAnswers:
        """The checked answers of a complete form (``questionnaires.AnswerError`` otherwise), for the ledger to store."""
        return check_answers(self.instrument, self.answers)
