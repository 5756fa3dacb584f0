"""Check a participant's answers against a form: every item required, each value in its format.

SUS boxes are integers 1-5, TLX ticks multiples of 5 in 0-100, acceptance boxes
positions 1-5 (left to right, whether or not the item is mirrored). Booleans and
floats are refused even when they look integral (a 37.0 or True is a coding bug
upstream, not an answer).

This is the one place answers are checked: ``check_answers`` returns a
``CheckedAnswers``, which the app's forms hand on and the study store trusts
without checking again.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from numbers import Integral

from questionnaires.errors import AnswerError
from questionnaires.instrument import Instrument, Item

Answers = Mapping[str, int] | Sequence[int]


def answer_problem(item: Item, value: object) -> str | None:
    """Why ``value`` is not a valid answer to ``item`` ("expected ..., got ..."), or None if it is."""
    expected = item.response.expected()
    if isinstance(value, bool) or not isinstance(value, Integral):
        return f"expected {expected}, got {value!r}"
    if not item.response.accepts(int(value)):
        return f"expected {expected}, got {int(value)}"
    return None


def validate_answer(instrument: Instrument, item_id: str, value: object) -> int:
    """The answer to one item as an int; raises ``AnswerError`` if the item is unknown or the value invalid."""
    if item_id not in instrument.item_ids:
        raise AnswerError(instrument.key, ((item_id, f"unknown item (items: {', '.join(instrument.item_ids)})"),))
    problem = answer_problem(instrument.item(item_id), value)
    if problem:
        raise AnswerError(instrument.key, ((item_id, problem),))
    return int(value)  # type: ignore[call-overload]


def as_answer_mapping(instrument: Instrument, answers: Answers) -> Mapping[str, object]:
    """Accept a mapping item id -> value, or a sequence of values in form order."""
    if isinstance(answers, Mapping):
        return answers
    if isinstance(answers, str | bytes) or not isinstance(answers, Sequence):
        raise AnswerError(
            instrument.key, (("*", f"expected a mapping item id -> value or a sequence of values, got {answers!r}"),)
        )
    if len(answers) != len(instrument.items):
        raise AnswerError(
            instrument.key,
            (("*", f"expected {len(instrument.items)} values in form order, got {len(answers)}"),),
        )
    return dict(zip(instrument.item_ids, answers, strict=True))


def validate_answers(instrument: Instrument, answers: Answers) -> dict[str, int]:
    """All answers of a form, checked, as ``{item_id: int}`` in form order.

    Raises one ``AnswerError`` listing every missing, unknown or invalid item.
    """
    mapping = as_answer_mapping(instrument, answers)
    problems: list[tuple[str, str]] = []
    for item in instrument.items:
        if item.id not in mapping:
            problems.append((item.id, f"missing: every item is required ({item.response.expected()})"))
            continue
        problem = answer_problem(item, mapping[item.id])
        if problem:
            problems.append((item.id, problem))
    for item_id in mapping:
        if item_id not in instrument.item_ids:
            problems.append((str(item_id), f"unknown item (items: {', '.join(instrument.item_ids)})"))
    if problems:
        raise AnswerError(instrument.key, tuple(problems))
    return {item.id: int(mapping[item.id]) for item in instrument.items}  # type: ignore[call-overload]


@dataclass(frozen=True, slots=True, eq=False)
class CheckedAnswers(Mapping[str, int]):
    """A completed form whose answers passed ``validate_answers``: item id -> int, in form order.

    Build it with ``check_answers``. It compares equal to a dict of the same
    answers (it is a read-only mapping).
    """

    instrument: Instrument = field(repr=False)
    values: tuple[int, ...]
    """One value per item of ``instrument``, in form order."""

    def __post_init__(self) -> None:
        if len(self.values) != len(self.instrument.items):
            raise AnswerError(
                self.instrument.key,
                (("*", f"expected {len(self.instrument.items)} checked values in form order, got {len(self.values)}"),),
            )

    def __getitem__(self, item_id: str) -> int:
        if item_id not in self.instrument.item_ids:
            raise KeyError(item_id)
        return self.values[self.instrument.item_ids.index(item_id)]

    def __iter__(self) -> Iterator[str]:
        return iter(self.instrument.item_ids)

    def __len__(self) -> int:
        return len(self.values)


def check_answers(instrument: Instrument, answers: Answers) -> CheckedAnswers:
    """The answers of a completed form, checked once (``validate_answers``), as ``CheckedAnswers``."""
    return CheckedAnswers(instrument, tuple(validate_answers(instrument, answers).values()))
