"""Complete blocks and dropouts, the best condition of a row, Table 5 and the tests of a small hand-made table."""

import math
import statistics

import numpy as np
import pandas as pd
import pytest

from data.analysis.errors import AnalysisError
from data.analysis.measures import MEASURES, Direction, Measure, available_measures, complete_blocks
from data.analysis.table5 import best_conditions, table5
from data.analysis.within import condition_tests, dropouts_frame, friedman_frame, position_means, wilcoxon_frame

SUS = Measure("sus_score", "SUS", "subjective", Direction.HIGHER)
TLX = Measure("tlx_mean", "Raw TLX (mean)", "subjective", Direction.LOWER)


def long_table():
    """Three conditions; A and B complete, C misses 'Z', D misses everything."""
    rows = []
    values = {"A": (80.0, 70.0, 60.0), "B": (75.0, 72.5, 50.0), "C": (90.0, 85.0, None), "E": (60.0, 65.0, 55.0)}
    for pid, triple in values.items():
        for position, (condition, value) in enumerate(zip(("X", "Y", "Z"), triple, strict=True), start=1):
            rows.append(
                {
                    "participant_id": pid,
                    "condition": condition,
                    "position": position,
                    "sus_score": value,
                    "tlx_mean": None if value is None else 100.0 - value,
                }
            )
    return pd.DataFrame(rows)


def test_complete_blocks_keep_complete_participants_and_name_the_others():
    blocks = complete_blocks(long_table(), "sus_score", ["X", "Y", "Z"], participants=["A", "B", "C", "D", "E"])
    assert blocks.participants == ("A", "B", "E")
    np.testing.assert_array_equal(blocks.values, [[80, 70, 60], [75, 72.5, 50], [60, 65, 55]])
    assert [(d.participant_id, d.missing) for d in blocks.dropouts] == [("C", ("Z",)), ("D", ("X", "Y", "Z"))]
    by_position = complete_blocks(long_table(), "sus_score", [1, 2, 3], by="position")
    assert by_position.levels == ("1", "2", "3") and by_position.n == 3


def test_complete_blocks_say_which_column_is_missing():
    with pytest.raises(AnalysisError, match="expected a column 'performance'"):
        complete_blocks(long_table(), "performance", ["X"])


@pytest.mark.parametrize(
    ("means", "direction", "best"),
    [
        ({"X": 1.0, "Y": 3.0, "Z": 2.0}, Direction.HIGHER, ("Y",)),
        ({"X": 1.0, "Y": 3.0, "Z": 1.0}, Direction.LOWER, ("X", "Z")),
        ({"X": 1.0, "Y": math.nan}, Direction.HIGHER, ()),
        ({"X": 1.0, "Y": 2.0}, Direction.NONE, ()),
    ],
)
def test_best_conditions(means, direction, best):
    assert best_conditions(means, direction) == best


def test_table5_cells_are_the_mean_and_sd_of_the_values_present():
    t5 = table5(long_table(), ["X", "Y", "Z"], [SUS, TLX])
    sus, tlx = t5.rows
    assert [c.n for c in sus.cells] == [4, 4, 3]
    assert sus.cells[0].mean == pytest.approx(statistics.mean([80, 75, 90, 60]))
    assert sus.cells[0].sd == pytest.approx(statistics.stdev([80, 75, 90, 60]))
    assert sus.cells[2].mean == pytest.approx(statistics.mean([60, 50, 55]))
    # 60, 75, 80, 90: median 77.5; type-7 quartiles at positions 0.75 and 2.25 of the sorted values
    assert (sus.cells[0].median, sus.cells[0].q1, sus.cells[0].q3) == pytest.approx((77.5, 71.25, 82.5))
    assert sus.cells[0].iqr == pytest.approx(11.25)
    assert (sus.cells[2].median, sus.cells[2].q1, sus.cells[2].q3) == pytest.approx((55.0, 52.5, 57.5))
    assert sus.best == ("X",) and tlx.best == ("X",)  # the highest SUS has the lowest 100 - SUS
    frame = t5.frame()
    assert list(frame.columns) == [
        *("measure", "label", "group", "direction", "condition", "n", "mean", "sd", "median", "q1", "q3", "best")
    ]
    assert frame.loc[frame["best"], ["measure", "condition"]].values.tolist() == [["sus_score", "X"], ["tlx_mean", "X"]]


def test_available_measures_follow_the_table_and_the_paper_order():
    assert available_measures(["tlx_mean", "sus_score", "other"]) == (SUS, TLX)
    assert [m.column for m in MEASURES[:3]] == ["sus_score", "acceptance_usefulness", "acceptance_satisfying"]


def test_tests_of_a_small_table_report_the_dropouts():
    tests = condition_tests(long_table(), ["X", "Y", "Z"], [SUS], ["A", "B", "C", "D", "E"])
    friedman = friedman_frame(tests).iloc[0]
    assert (friedman["n"], friedman["k"], friedman["dropped"]) == (3, 3, 2)
    assert dropouts_frame(tests)["participant_id"].tolist() == ["C", "D"]
    assert len(wilcoxon_frame(tests)) == 3


def test_a_measure_with_one_complete_participant_gets_no_test_and_says_why():
    table = long_table()
    tests = condition_tests(table, ["X", "Y", "Z"], [SUS], ["A"])
    assert tests[0].friedman is None and tests[0].pairwise == ()
    assert tests[0].note == "needs at least 2 complete participants, got 1"


def test_position_means_by_hand():
    means = position_means(long_table(), 3, [SUS]).set_index("position")
    assert means.loc[3, "n"] == 3
    assert means.loc[1, "mean"] == pytest.approx(statistics.mean([80, 75, 90, 60]))
    assert means.loc[3, "sd"] == pytest.approx(statistics.stdev([60, 50, 55]))
