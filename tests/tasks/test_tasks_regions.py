"""Inconsistency regions (`tasks.StateRegion`, Sect. 3.2.2): validation, known answers, one per registered task."""

import math
import pickle

import numpy as np
import pytest

from tasks import TASKS, StateRegion, TaskDefinitionError, get_task
from tasks.regions import oracle_feature_values, share_inside, threshold_for_share


def first_entry(env, observation):
    """A feature for the tests: the observation's first entry."""
    return float(observation[0])


def region(**overrides):
    settings = dict(
        name="high", description="the value is high", feature=first_entry, threshold=2.0, above=True, share=0.25
    )
    return StateRegion(**(settings | overrides))


# ---------------------------------------------------------------------- the region itself
def test_contains_is_the_threshold_rule_inclusive_either_way():
    above, below = region(), region(above=False)
    assert [above.contains(None, [v]) for v in (1.9, 2.0, 2.1)] == [False, True, True]
    assert [below.contains(None, [v]) for v in (1.9, 2.0, 2.1)] == [True, True, False]
    assert not above.contains(None, [math.nan]) and not below.contains(None, [math.nan])  # undefined: outside


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        ({"name": "two words"}, "expected a short region name without spaces, got 'two words'"),
        ({"name": ""}, "expected a short region name"),
        ({"description": " "}, "expected a one-sentence description, got ' '"),
        ({"feature": lambda env, obs: 0.0}, "expected a module-level .picklable. function as the feature"),
        ({"feature": 3}, "expected a module-level"),
        ({"threshold": math.nan}, "expected a finite number as the threshold, got nan"),
        ({"threshold": True}, "expected a finite number as the threshold, got True"),
        ({"above": 1}, "expected above to be True or False, got 1"),
        ({"share": 1.5}, "expected a share between 0 and 1, got 1.5"),
    ],
)
def test_bad_regions_are_refused_with_what_was_expected(overrides, message):
    with pytest.raises(TaskDefinitionError, match=message):
        region(**overrides)


def test_a_task_refuses_anything_but_a_region():
    import dataclasses

    with pytest.raises(TaskDefinitionError, match="expected a StateRegion or None as inconsistency_region, got 'x'"):
        dataclasses.replace(get_task("cartpole"), inconsistency_region="x")


# ---------------------------------------------------------------------- the measurement's known answers
def test_threshold_for_share_is_the_quantile_of_continuous_values():
    values = np.arange(1, 101, dtype=float)  # 1..100
    assert threshold_for_share(values, 0.25, above=True) == 76.0  # 76..100: 25 of 100
    assert threshold_for_share(values, 0.25, above=False) == 25.0  # 1..25
    assert share_inside(values, 76.0, above=True) == 0.25


def test_threshold_for_share_picks_the_nearest_share_with_ties_and_skips_undefined_values():
    values = np.array([0.0] * 65 + [1.0] * 30 + [2.0] * 5)
    assert threshold_for_share(values, 0.25, above=True) == 1.0  # >= 1: 35%, >= 2: 5%; 35% is nearer 25%
    assert threshold_for_share(values, 0.25, above=False) == 0.0  # <= 0: 65%, the nearest there is
    with_nan = np.concatenate([np.arange(1, 101, dtype=float), [math.nan] * 100])
    assert threshold_for_share(with_nan, 0.25, above=True) == 76.0  # among the defined values
    assert share_inside(with_nan, 76.0, above=True) == 0.125  # of all, NaN outside
    with pytest.raises(ValueError, match="strictly between 0 and 1, got 1.0"):
        threshold_for_share(values, 1.0, above=True)
    with pytest.raises(ValueError, match="at least one finite feature value"):
        threshold_for_share(np.array([math.nan]), 0.25, above=True)


@pytest.mark.parametrize(("name", "episodes"), [("cartpole", 5), ("skiing", 2)])
def test_a_quarter_of_the_oracles_states_lie_in_the_committed_region(name, episodes):
    """Known answer with a tolerance, on other seeds than the measurement's (bench/inconsistency_regions.py)."""
    task = get_task(name)
    values = oracle_feature_values(task, task.inconsistency_region.feature, episodes=episodes, first_seed=100)
    share = share_inside(values, task.inconsistency_region.threshold, task.inconsistency_region.above)
    assert 0.15 <= share <= 0.35


def test_the_measurement_stops_after_max_decisions():
    task = get_task("cartpole")
    values = oracle_feature_values(task, task.inconsistency_region.feature, episodes=3, max_decisions=250)
    assert values.shape == (250,) and np.all(values >= 0)


# ---------------------------------------------------------------------- every registered task
@pytest.mark.parametrize("name", list(TASKS))
def test_every_task_has_a_region_that_reads_a_real_observation(name):
    task = get_task(name)
    found = task.inconsistency_region
    assert isinstance(found, StateRegion)
    assert 0.15 <= found.share <= 0.35 and found.description and found.name
    assert pickle.loads(pickle.dumps(found)) == found  # a sweep's workers get it by pickling
    env = task.make_env(seed=0)
    try:
        observation, _ = env.reset()
        for _ in range(3):
            assert isinstance(found.contains(env, observation), bool)
            observation, *_ = env.step(env.action_space.sample())
    finally:
        env.close()
