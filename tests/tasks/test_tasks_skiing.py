"""Tests of the Skiing task and its gate-aiming expert."""

import numpy as np
import pytest

from tasks.skiing import GATE_TYPE, LEFT, NOOP, RIGHT, SkiingOracle, desired_heading, next_gate


def ram_with(heading=8, skier_x=75, gates=()):
    """A synthetic RAM: skier heading and x, and gates given as (object y, object x)."""
    ram = np.zeros(128, np.uint8)
    ram[15] = heading
    ram[25] = skier_x
    ram[86:94] = 178 + 60  # far behind (y = -60) unless set below
    for i, (y, x) in enumerate(gates):
        ram[62 + i] = x
        ram[70 + i] = GATE_TYPE
        ram[86 + i] = 178 - y
    return ram


def test_next_gate_is_the_nearest_one_still_ahead():
    ram = ram_with(gates=[(10, 40), (150, 60), (90, 20)])
    assert next_gate(ram) == (90, 39)  # y 10 is behind the skier; centre = x + 19
    assert next_gate(ram_with()) is None


def test_desired_heading_known_answers():
    # Gate centre straight below the skier (75 + 5 = 61 + 19): keep going straight.
    assert desired_heading(ram_with(heading=8, gates=[(120, 61)])) == 8
    assert desired_heading(ram_with(heading=7, gates=[(120, 61)])) == 7
    assert desired_heading(ram_with(heading=10, gates=[(120, 61)])) == 8
    # 20 px right over 80 rows needs a ratio 0.25: one step right of straight.
    assert desired_heading(ram_with(gates=[(120, 81)])) == 9
    # 60 px left over 80 rows needs 0.75: four steps left (ratio 0.76).
    assert desired_heading(ram_with(gates=[(120, 1)])) == 3
    # Unreachable: the steepest heading the expert uses (5 steps).
    assert desired_heading(ram_with(gates=[(45, 150)])) == 13
    assert desired_heading(ram_with(heading=3)) == 7  # no gate ahead: straight


def test_oracle_turns_one_step_towards_the_desired_heading(fake_atari):
    oracle = SkiingOracle()
    assert oracle.act(fake_atari(ram=ram_with(heading=8, gates=[(120, 81)])), None) == RIGHT
    assert oracle.act(fake_atari(ram=ram_with(heading=12, gates=[(120, 81)])), None) == LEFT
    assert oracle.act(fake_atari(ram=ram_with(heading=9, gates=[(120, 81)])), None) == NOOP


def test_expert_passes_all_gates_better_than_minus_4500(rollout):
    result = rollout("skiing", seed=0)
    assert result.terminated
    assert result.last_info["gates_remaining"] == 0
    assert result.episode_return > -4500
    assert result.steps < 700


@pytest.mark.parametrize("random_seed", range(3))
def test_expert_recovers_after_a_learner_steered_badly(rollout, random_seed):
    result = rollout("skiing", seed=0, random_steps=100, random_seed=random_seed)
    assert result.terminated  # finished the course within the cap
    assert result.last_info["gates_remaining"] <= 4  # mostly gates missed during the random steps


def test_skiing_is_deterministic_for_people_and_simulated_runs(rollout):
    simulated = rollout("skiing", seed=0, max_steps=300)
    assert simulated == rollout("skiing", seed=5, max_steps=300)  # no sticky actions: seed irrelevant
    assert simulated == rollout("skiing", seed=0, max_steps=300, for_people=True)
