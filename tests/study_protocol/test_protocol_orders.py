"""Balanced Latin squares (Williams design): known rows, position and carry-over balance."""

import itertools

import pytest

from study_protocol import (
    PAPER_CONDITIONS,
    AllocationTable,
    ProtocolError,
    balanced_latin_square,
    carryover_counts,
    position_counts,
    williams_design,
    williams_first_row,
)


def test_first_row_follows_1_2_n_3_n_minus_1():
    assert tuple(i + 1 for i in williams_first_row(5)) == (1, 2, 5, 3, 4)
    assert tuple(i + 1 for i in williams_first_row(6)) == (1, 2, 6, 3, 5, 4)
    assert williams_first_row(1) == (0,)


def test_known_square_for_four_conditions():
    assert williams_design(4) == ((0, 1, 3, 2), (1, 2, 0, 3), (2, 3, 1, 0), (3, 0, 2, 1))


def test_five_paper_conditions_give_ten_orders():
    orders = balanced_latin_square(PAPER_CONDITIONS)
    assert len(orders) == 10
    assert orders[0] == ("PL", "EQ", "EAQPR", "AQ", "EAQ")
    assert orders[1] == ("EQ", "AQ", "PL", "EAQ", "EAQPR")
    assert orders[5] == tuple(reversed(orders[0]))
    assert len(set(orders)) == 10


@pytest.mark.parametrize("n", range(2, 10))
def test_every_condition_appears_equally_often_in_every_position(n):
    conditions = [f"c{i}" for i in range(n)]
    orders = balanced_latin_square(conditions)
    assert len(orders) == (2 * n if n % 2 else n)
    assert all(sorted(order) == sorted(conditions) for order in orders)
    expected = 2 if n % 2 else 1
    counts = position_counts(orders)
    assert {(c, p): counts[(c, p)] for c in conditions for p in range(n)} == {
        (c, p): expected for c in conditions for p in range(n)
    }


@pytest.mark.parametrize("n", range(2, 10))
def test_every_ordered_pair_of_neighbours_occurs_equally_often(n):
    conditions = [f"c{i}" for i in range(n)]
    counts = carryover_counts(balanced_latin_square(conditions))
    expected = 2 if n % 2 else 1
    assert dict(counts) == {pair: expected for pair in itertools.permutations(conditions, 2)}


def test_the_allocation_table_cycles_through_the_orders():
    table = AllocationTable.for_conditions(PAPER_CONDITIONS)
    assert table.n_orders == 10
    assert [table.order_id(i) for i in (0, 1, 9, 10, 13, 27)] == [0, 1, 9, 0, 3, 7]
    assert table.order(13) == table.orders[3]
    rows = table.rows(12)
    assert rows[11] == (11, 1, table.orders[1])
    with pytest.raises(ProtocolError, match="expected a participant index >= 0, got -1"):
        table.order_id(-1)


def test_duplicate_conditions_are_refused():
    with pytest.raises(ProtocolError, match="expected distinct conditions"):
        balanced_latin_square(["PL", "EQ", "PL"])
