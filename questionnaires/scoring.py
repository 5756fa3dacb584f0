"""The generic scorer: each item's answer goes through its affine transform, subscales sum or average.

The rules themselves are data (see the ``[scoring]`` tables of the instrument
files); for the three published instruments they are:

- SUS (Brooke 1996): odd items ``answer - 1``, even items ``5 - answer``, sum times 2.5 -> 0..100.
- Raw TLX (Hart 2006): the plain mean of the six ratings, and each rating on its own, 0..100.
- Acceptance (Van der Laan et al. 1997): boxes score +2..-2 left to right, mirrored items
  3, 6, 8 score -2..+2; Usefulness = mean of items 1, 3, 5, 7, 9, Satisfying = mean of 2, 4, 6, 8.
"""

from __future__ import annotations

from collections.abc import Mapping

from questionnaires.instrument import Instrument, Item, Subscale
from questionnaires.validation import Answers, validate_answers


def item_score(item: Item, answer: int) -> float:
    """The score an answer contributes (its transform applied)."""
    return item.transform(answer)


def subscale_score(subscale: Subscale, items: Mapping[str, Item], answers: Mapping[str, int]) -> float:
    """``multiplier * sum`` or ``multiplier * mean`` of the subscale's item scores (answers pre-validated)."""
    total = sum(item_score(items[item_id], answers[item_id]) for item_id in subscale.items)
    if subscale.aggregate == "mean":
        total /= len(subscale.items)
    return subscale.multiplier * total


def score_bounds(subscale: Subscale, items: Mapping[str, Item]) -> tuple[float, float]:
    """The lowest and highest score the subscale can produce from valid answers."""
    low = high = 0.0
    for item_id in subscale.items:
        item = items[item_id]
        values = item.response.values
        ends = (item_score(item, values[0]), item_score(item, values[-1]))  # affine: extremes at the ends
        low += min(ends)
        high += max(ends)
    if subscale.aggregate == "mean":
        low, high = low / len(subscale.items), high / len(subscale.items)
    low, high = subscale.multiplier * low, subscale.multiplier * high
    return (min(low, high), max(low, high))


def score(instrument: Instrument, answers: Answers) -> dict[str, float]:
    """Every subscale score of a completed form, ``{subscale_id: score}`` in file order.

    Raises ``AnswerError`` if any item is missing or invalid.
    """
    checked = validate_answers(instrument, answers)
    items = {item.id: item for item in instrument.items}
    return {subscale.id: subscale_score(subscale, items, checked) for subscale in instrument.subscales}
