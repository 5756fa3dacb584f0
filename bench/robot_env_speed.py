"""Steps per second of each MuJoCo robot task driven by its rule-based expert.

Usage: ``OMP_NUM_THREADS=1 python bench/robot_env_speed.py [--steps 3000] [--seed 0] [--render]``

For every robot task it builds the environment through the task registry (as
the app and the experiments do), runs the expert for `--steps` decisions
(resetting at episode ends) and prints decisions per second of the
environment alone, of environment plus expert, and, with `--render`, of the
rgb_array view on top; plus the simulated seconds per wall second.
"""

from __future__ import annotations

import argparse
import time
from dataclasses import dataclass

import numpy as np

import tasks.robot  # noqa: F401  (registers the robot tasks)
from tasks import get_task
from tasks.robot import ROBOT_TASKS


@dataclass(frozen=True)
class BenchConfig:
    """What to measure."""

    steps: int = 3000
    """Decisions per task and measurement."""
    seed: int = 0
    """Seed of the first episode."""
    render: bool = False
    """Also time env + expert + one rgb_array frame per decision."""


def _parse() -> BenchConfig:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=BenchConfig.steps)
    parser.add_argument("--seed", type=int, default=BenchConfig.seed)
    parser.add_argument("--render", action="store_true")
    args = parser.parse_args()
    if args.steps <= 0:
        parser.error(f"expected a positive --steps, got {args.steps}")
    return BenchConfig(steps=args.steps, seed=args.seed, render=args.render)


def _time_env_only(task_name: str, config: BenchConfig) -> float:
    """Decisions per second with actions drawn uniformly at random (no expert)."""
    task = get_task(task_name)
    env = task.make_env(seed=config.seed)
    rng = np.random.default_rng(config.seed)
    actions = rng.integers(task.n_actions, size=config.steps)
    env.reset()
    start = time.perf_counter()
    for action in actions:
        _, _, terminated, truncated, _ = env.step(int(action))
        if terminated or truncated:
            env.reset()
    elapsed = time.perf_counter() - start
    env.close()
    return config.steps / elapsed


def _time_with_expert(task_name: str, config: BenchConfig, render: bool) -> tuple[float, float]:
    """(decisions per second, episodes finished) with the task's expert choosing every action."""
    task = get_task(task_name)
    env = task.make_env(seed=config.seed, render_mode="rgb_array" if render else None)
    oracle = task.make_oracle()
    observation, _ = env.reset()
    oracle.reset(env)
    episodes = 0
    start = time.perf_counter()
    for _ in range(config.steps):
        action = oracle.act(env, observation)
        observation, _, terminated, truncated, _ = env.step(action)
        oracle.observe(action)
        if render:
            env.render()
        if terminated or truncated:
            episodes += 1
            observation, _ = env.reset()
            oracle.reset(env)
    elapsed = time.perf_counter() - start
    env.close()
    return config.steps / elapsed, episodes


def main() -> None:
    config = _parse()
    header = f"{'task':<13}{'env only':>12}{'env+expert':>12}"
    if config.render:
        header += f"{'+render':>12}"
    header += f"{'sim s / s':>11}{'episodes':>10}"
    print(f"decisions per second over {config.steps} decisions (one process, one thread)")
    print(header)
    for task in ROBOT_TASKS:
        env_only = _time_env_only(task.name, config)
        with_expert, episodes = _time_with_expert(task.name, config, render=False)
        line = f"{task.name:<13}{env_only:>12.0f}{with_expert:>12.0f}"
        if config.render:
            rendered, _ = _time_with_expert(task.name, config, render=True)
            line += f"{rendered:>12.0f}"
        line += f"{with_expert * task.step_seconds:>11.0f}{episodes:>10d}"
        print(line)


if __name__ == "__main__":
    main()
