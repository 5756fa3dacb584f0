"""Known-answer and property tests of the scoring rules (docs/instruments.md)."""

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from questionnaires import acceptance_scores, builtin_instrument, raw_tlx, score, score_bounds, sus_score

SUS_BEST = [5, 1, 5, 1, 5, 1, 5, 1, 5, 1]
SUS_WORST = [1, 5, 1, 5, 1, 5, 1, 5, 1, 5]


def test_sus_known_answers_from_the_published_rule():
    assert sus_score([3] * 10) == 50.0
    assert sus_score(SUS_BEST) == 100.0
    assert sus_score(SUS_WORST) == 0.0


def test_sus_hand_computed_mixed_answers():
    # odd items (answer - 1): 3 + 4 + 3 + 4 + 3 = 17; even (5 - answer): 3 + 4 + 3 + 3 + 4 = 17
    assert sus_score([4, 2, 5, 1, 4, 2, 5, 2, 4, 1]) == 85.0
    # only item 1 at its best, everything else neutral: (4 + 9 * 2) * 2.5
    assert sus_score({"q1": 5, **{f"q{i}": 3 for i in range(2, 11)}}) == 55.0


def test_sus_reverses_even_items_only():
    all_fives = sus_score([5] * 10)  # odd: 5 * 4 = 20, even: 5 * 0 = 0
    assert all_fives == 50.0
    assert sus_score([5, 3, 3, 3, 3, 3, 3, 3, 3, 3]) == 55.0
    assert sus_score([3, 5, 3, 3, 3, 3, 3, 3, 3, 3]) == 45.0


def test_raw_tlx_is_the_plain_mean_and_reports_every_scale():
    result = raw_tlx([50, 10, 30, 20, 40, 60])
    assert result == {
        "mean": 35.0,
        "mental_demand": 50.0,
        "physical_demand": 10.0,
        "temporal_demand": 30.0,
        "performance": 20.0,
        "effort": 40.0,
        "frustration": 60.0,
    }


def test_raw_tlx_does_not_reverse_performance():
    answers = {
        "mental_demand": 0,
        "physical_demand": 0,
        "temporal_demand": 0,
        "performance": 100,
        "effort": 0,
        "frustration": 0,
    }
    result = raw_tlx(answers)
    assert result["performance"] == 100.0
    assert result["mean"] == pytest.approx(100 / 6)


def test_raw_tlx_of_the_paper_pl_row_means():
    # Table 5, PL column, used as if it were one participant's ratings (multiples of 5 nearest).
    result = raw_tlx([70, 10, 50, 45, 55, 45])
    assert result["mean"] == pytest.approx(275 / 6)


def test_acceptance_positive_pole_gives_plus_two_on_both_subscales():
    positive = [1, 1, 5, 1, 1, 5, 1, 5, 1]  # left box except the mirrored items 3, 6, 8
    assert acceptance_scores(positive) == {"usefulness": 2.0, "satisfying": 2.0}
    negative = [5, 5, 1, 5, 5, 1, 5, 1, 5]
    assert acceptance_scores(negative) == {"usefulness": -2.0, "satisfying": -2.0}


def test_acceptance_mirrors_items_3_6_8():
    # every answer in the leftmost box: +2 on items 1,2,4,5,7,9 and -2 on the mirrored 3,6,8
    result = acceptance_scores([1] * 9)
    assert result["usefulness"] == pytest.approx((2 - 2 + 2 + 2 + 2) / 5)
    assert result["satisfying"] == pytest.approx((2 + 2 - 2 - 2) / 4)
    assert acceptance_scores([3] * 9) == {"usefulness": 0.0, "satisfying": 0.0}


def test_score_bounds_match_the_published_ranges():
    expected = {
        "sus": {"score": (0, 100)},
        "tlx": {"mean": (0, 100), "effort": (0, 100)},
        "acceptance": {"usefulness": (-2, 2), "satisfying": (-2, 2)},
    }
    for instrument_id, subscales in expected.items():
        instrument = builtin_instrument(instrument_id)
        items = {item.id: item for item in instrument.items}
        for subscale_id, bounds in subscales.items():
            assert score_bounds(instrument.subscale(subscale_id), items) == bounds


def answers_for(instrument_id):
    instrument = builtin_instrument(instrument_id)
    return st.fixed_dictionaries({item.id: st.sampled_from(list(item.response.values)) for item in instrument.items})


@settings(max_examples=200, deadline=None)
@given(answers_for("sus"))
def test_sus_stays_in_0_100_in_steps_of_2_5(answers):
    value = sus_score(answers)
    assert 0.0 <= value <= 100.0
    assert math.isclose(value / 2.5, round(value / 2.5))


@settings(max_examples=200, deadline=None)
@given(answers_for("tlx"))
def test_tlx_mean_stays_between_its_lowest_and_highest_rating(answers):
    result = raw_tlx(answers)
    assert min(answers.values()) - 1e-9 <= result["mean"] <= max(answers.values()) + 1e-9
    assert all(0.0 <= result[scale] <= 100.0 for scale in answers)


@settings(max_examples=200, deadline=None)
@given(answers_for("acceptance"))
def test_acceptance_subscales_stay_in_minus_2_plus_2(answers):
    result = acceptance_scores(answers)
    assert set(result) == {"usefulness", "satisfying"}
    assert all(-2.0 <= value <= 2.0 for value in result.values())


@settings(max_examples=100, deadline=None)
@given(st.sampled_from(["sus", "tlx", "acceptance"]).flatmap(lambda i: st.tuples(st.just(i), answers_for(i))))
def test_every_subscale_stays_within_its_declared_range(case):
    instrument_id, answers = case
    instrument = builtin_instrument(instrument_id)
    for subscale_id, value in score(instrument, answers).items():
        low, high = instrument.subscale(subscale_id).range
        assert low <= value <= high
