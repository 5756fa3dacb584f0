"""Determinism: an environment and its oracle replay exactly from the same seed."""

import pytest

from tasks import get_task

STEPS = {"cartpole": None, "skiing": 300, "pong": 600, "enduro": 300}


@pytest.mark.parametrize("name", sorted(STEPS))
def test_same_seed_same_rollout(rollout, name):
    first = rollout(name, seed=123, max_steps=STEPS[name])
    second = rollout(name, seed=123, max_steps=STEPS[name])
    assert first == second


@pytest.mark.parametrize("name", ["cartpole", "pong", "enduro"])
def test_the_seed_matters_where_the_environment_is_random(rollout, name):
    # CartPole's start state and the ALE's sticky actions come from the seed.
    first = rollout(name, seed=1, max_steps=STEPS[name])
    other = rollout(name, seed=2, max_steps=STEPS[name])
    assert first.observation_digest != other.observation_digest


@pytest.mark.parametrize("name", sorted(STEPS))
def test_a_reused_oracle_behaves_as_a_new_one_after_reset(rollout, name):
    used = get_task(name).make_oracle()
    rollout(name, seed=5, max_steps=150, random_steps=50, oracle=used)
    assert rollout(name, seed=9, max_steps=200, oracle=used) == rollout(name, seed=9, max_steps=200)
