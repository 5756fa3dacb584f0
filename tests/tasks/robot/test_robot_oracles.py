"""The rule-based experts reach each robot task's objective (paper Sect. 4.1.3)."""

from __future__ import annotations

import numpy as np
import pytest

from tasks import Oracle, get_task


def _run_episode(task_name: str, seed: int) -> dict:
    """One seeded expert episode through the task's own factory; returns the final info."""
    task = get_task(task_name)
    env = task.make_env(seed=seed)
    oracle = task.make_oracle()
    assert isinstance(oracle, Oracle)
    observation, _ = env.reset()
    oracle.reset(env)
    steps = 0
    while True:
        action = oracle.act(env, observation)
        observation, _, terminated, truncated, info = env.step(action)
        oracle.observe(action)
        steps += 1
        if terminated or truncated:
            break
    env.close()
    info["steps"] = steps
    return info


def _success_rate(task_name: str, seeds: range) -> float:
    return sum(bool(_run_episode(task_name, s).get("is_success")) for s in seeds) / len(seeds)


def test_goalkeeper_expert_intercepts_nearly_every_puck() -> None:
    assert _success_rate("goalkeeper", range(20)) > 0.8


def test_box_pushing_expert_reaches_the_target_pose() -> None:
    assert _success_rate("box_pushing", range(10)) > 0.8


@pytest.mark.slow
def test_box_pushing_expert_success_rate_over_many_seeds() -> None:
    assert _success_rate("box_pushing", range(100, 200)) > 0.9


@pytest.mark.parametrize("task_name", ["pendulum_1d", "pendulum_2d"])
def test_pendulum_expert_stops_the_swing_within_the_episode(task_name: str) -> None:
    limit = get_task(task_name).max_episode_steps
    for seed in range(10):
        info = _run_episode(task_name, seed)
        assert info["is_success"], f"seed {seed}: swing speed {info['swing_speed']:.3f} m/s at the end"
        assert info["steps"] < 0.5 * limit


@pytest.mark.slow
@pytest.mark.parametrize("task_name", ["pendulum_1d", "pendulum_2d", "goalkeeper"])
def test_expert_over_many_seeds(task_name: str) -> None:
    assert _success_rate(task_name, range(100, 200)) >= 0.95


@pytest.mark.parametrize(
    ("task_name", "random_steps"),
    [("box_pushing", 100), ("goalkeeper", 5), ("pendulum_1d", 30), ("pendulum_2d", 30)],
)
def test_expert_recovers_after_a_learner_acted_at_random(task_name: str, random_steps: int) -> None:
    """A simulated teacher corrects states a learner led to, so the expert must cope with them."""
    task = get_task(task_name)
    successes = 0
    for seed in range(5):
        env = task.make_env(seed=seed)
        oracle = task.make_oracle()
        rng = np.random.default_rng(seed)
        observation, _ = env.reset()
        oracle.reset(env)
        for step in range(task.max_episode_steps):
            expert_action = oracle.act(env, observation)
            action = int(rng.integers(task.n_actions)) if step < random_steps else expert_action
            observation, _, terminated, truncated, info = env.step(action)
            oracle.observe(action)
            if terminated or truncated:
                break
        successes += bool(info.get("is_success"))
    assert successes >= 4
