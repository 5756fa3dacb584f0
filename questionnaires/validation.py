"""Check a participant's answers against a form: every item required, each value in its format.

SUS boxes are integers 1-5, TLX ticks multiples of 5 in 0-100, acceptance boxes
positions 1-5 (left to right, whether or not the item is mirrored), a single
choice the position of its option, a number an integer in its range. Booleans and
floats are refused even when they look integral (a 37.0 or True is a coding bug
upstream, not an answer). Free text is a str within its length (empty only where
the item is optional; None only where it offers "prefer not to say"); a ranking
is a list or tuple of its option ids in rank order, each exactly once.

This is the one place answers are checked: ``check_answers`` returns a
``CheckedAnswers``, which the app's forms hand on and the study store trusts
without checking again.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from numbers import Integral

from questionnaires.errors import AnswerError
from questionnaires.instrument import Answer, FreeTextResponse, Instrument, Item, RankingResponse

Answers = Mapping[str, object] | Sequence[object]


def _text_problem(response: FreeTextResponse, value: object) -> str | None:
    expected = response.expected()
    if value is None:
        return None if response.decline_label else f"expected {expected}, got None"
    if not isinstance(value, str):
        return f"expected {expected}, got {value!r}"
    if len(value) > response.max_length:
        return f"expected {expected}, got {len(value)} characters"
    if "\x00" in value:
        return f"expected {expected}, got text with a NUL character"
    if not response.optional and not value.strip():
        return f"expected {expected}, got {value!r}"
    return None


def _ranking_problem(response: RankingResponse, value: object) -> str | None:
    expected = response.expected()
    if not response.options:
        return f"expected {expected}, got a ranking of options never shown"
    if isinstance(value, str | bytes) or not isinstance(value, Sequence):
        return f"expected {expected}, got {value!r}"
    given = list(value)
    wanted = response.option_ids
    if sorted(map(str, given)) == sorted(wanted) and all(isinstance(v, str) for v in given):
        return None
    missing = [o for o in wanted if o not in given]
    twice = sorted({str(v) for v in given if given.count(v) > 1})
    unknown = [v for v in given if v not in wanted]
    details = [f"{', '.join(missing)} missing"] if missing else []
    details += [f"{', '.join(twice)} more than once"] if twice else []
    details += [f"unknown {', '.join(map(repr, unknown))}"] if unknown else []
    return f"expected {expected}, got {given!r} ({'; '.join(details)})"


def answer_problem(item: Item, value: object) -> str | None:
    """Why ``value`` is not a valid answer to ``item`` ("expected ..., got ..."), or None if it is."""
    response = item.response
    if isinstance(response, FreeTextResponse):
        return _text_problem(response, value)
    if isinstance(response, RankingResponse):
        return _ranking_problem(response, value)
    expected = response.expected()
    if isinstance(value, bool) or not isinstance(value, Integral):
        return f"expected {expected}, got {value!r}"
    if not response.accepts(int(value)):
        return f"expected {expected}, got {int(value)}"
    return None


def _normalised(item: Item, value: object) -> Answer:
    """A valid answer in its one stored form: int, str or None, or a tuple of option ids."""
    if isinstance(item.response, FreeTextResponse):
        return value  # type: ignore[return-value]
    if isinstance(item.response, RankingResponse):
        return tuple(value)  # type: ignore[arg-type]
    return int(value)  # type: ignore[call-overload]


def validate_answer(instrument: Instrument, item_id: str, value: object) -> Answer:
    """The answer to one item (an int for scales); raises ``AnswerError`` if the item is unknown or the value invalid."""
    if item_id not in instrument.item_ids:
        raise AnswerError(instrument.key, ((item_id, f"unknown item (items: {', '.join(instrument.item_ids)})"),))
    item = instrument.item(item_id)
    problem = answer_problem(item, value)
    if problem:
        raise AnswerError(instrument.key, ((item_id, problem),))
    return _normalised(item, value)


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


def validate_answers(instrument: Instrument, answers: Answers) -> dict[str, Answer]:
    """All answers of a form, checked, as ``{item_id: answer}`` in form order (ints for the scales).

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
    return {item.id: _normalised(item, mapping[item.id]) for item in instrument.items}


@dataclass(frozen=True, slots=True, eq=False)
class CheckedAnswers(Mapping[str, Answer]):
    """A completed form whose answers passed ``validate_answers``: item id -> answer, in form order.

    Build it with ``check_answers``. It compares equal to a dict of the same
    answers (it is a read-only mapping).
    """

    instrument: Instrument = field(repr=False)
    values: tuple[Answer, ...]
    """One value per item of ``instrument``, in form order (see ``questionnaires.instrument.Answer``)."""

    def __post_init__(self) -> None:
        if len(self.values) != len(self.instrument.items):
            raise AnswerError(
                self.instrument.key,
                (("*", f"expected {len(self.instrument.items)} checked values in form order, got {len(self.values)}"),),
            )

    def __getitem__(self, item_id: str) -> Answer:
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
