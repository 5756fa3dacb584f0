"""Counterbalanced condition orders: the balanced Latin square (Williams design) and the allocation table.

Williams (1949): the first row is 1, 2, n, 3, n-1, 4, ...; row i is the first row
plus i (mod n). For an even n these n rows are balanced for position and for
first-order carry-over (each ordered pair of neighbours occurs once); for an odd
n the n reversed rows are added, giving 2n orders in which each condition appears
twice in each position and each ordered pair of neighbours occurs twice.
Participants are assigned orders from a table fixed before the study:
participant index mod the number of orders (docs/instruments.md, "Counterbalancing").
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass

from study_protocol.errors import ProtocolError


def check_participant_index(participant_index: int) -> None:
    """A 0-based participant index: an int >= 0 (a ``ProtocolError`` otherwise)."""
    if isinstance(participant_index, bool) or not isinstance(participant_index, int) or participant_index < 0:
        raise ProtocolError(f"expected a participant index >= 0, got {participant_index!r}")


def williams_first_row(n: int) -> tuple[int, ...]:
    """0-based first row 0, 1, n-1, 2, n-2, ... (the paper-style 1, 2, n, 3, n-1, ... minus one)."""
    if n < 1:
        raise ProtocolError(f"expected at least one condition, got {n}")
    row = [0]
    low, high = 1, n - 1
    take_low = True
    while len(row) < n:
        if take_low:
            row.append(low)
            low += 1
        else:
            row.append(high)
            high -= 1
        take_low = not take_low
    return tuple(row)


def williams_design(n: int) -> tuple[tuple[int, ...], ...]:
    """The Williams design for ``n`` treatments as rows of 0-based indices (n rows, 2n when n is odd)."""
    first = williams_first_row(n)
    rows = [tuple((symbol + i) % n for symbol in first) for i in range(n)]
    if n % 2 == 1 and n > 1:
        rows += [tuple(reversed(row)) for row in rows]
    return tuple(rows)


def balanced_latin_square(conditions: Sequence[str]) -> tuple[tuple[str, ...], ...]:
    """The Williams design with condition names; order ``k`` is row ``k``."""
    if len(set(conditions)) != len(conditions):
        raise ProtocolError(f"expected distinct conditions, got {list(conditions)}")
    return tuple(tuple(conditions[i] for i in row) for row in williams_design(len(conditions)))


def position_counts(orders: Sequence[Sequence[str]]) -> Counter[tuple[str, int]]:
    """How often each condition appears at each 0-based position."""
    return Counter((condition, position) for order in orders for position, condition in enumerate(order))


def carryover_counts(orders: Sequence[Sequence[str]]) -> Counter[tuple[str, str]]:
    """How often each ordered pair (a, b) appears with b immediately after a."""
    return Counter((a, b) for order in orders for a, b in zip(order, order[1:], strict=False))


@dataclass(frozen=True, slots=True)
class AllocationTable:
    """Participant index -> order id (index mod the number of orders) -> condition order."""

    orders: tuple[tuple[str, ...], ...]

    @classmethod
    def for_conditions(cls, conditions: Sequence[str]) -> AllocationTable:
        """The table of the balanced Latin square of ``conditions``."""
        return cls(balanced_latin_square(conditions))

    @property
    def n_orders(self) -> int:
        """Number of distinct orders (n, or 2n for an odd number of conditions)."""
        return len(self.orders)

    def order_id(self, participant_index: int) -> int:
        """The order assigned to the participant with 0-based ``participant_index``."""
        check_participant_index(participant_index)
        return participant_index % self.n_orders

    def order(self, participant_index: int) -> tuple[str, ...]:
        """The condition order of the participant with 0-based ``participant_index``."""
        return self.orders[self.order_id(participant_index)]

    def rows(self, n_participants: int) -> tuple[tuple[int, int, tuple[str, ...]], ...]:
        """``(participant_index, order_id, order)`` for the first ``n_participants`` (for printing)."""
        return tuple((i, self.order_id(i), self.order(i)) for i in range(n_participants))
