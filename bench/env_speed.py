"""Environment + oracle decisions per second for every registered task (one process, one thread).

Usage: ``python bench/env_speed.py [--steps N] [--tasks cartpole,pong] [--seed S]``

For each task it times, over N decisions (restarting episodes as they end):
the environment alone stepping the oracle's actions replayed from a recording,
and the environment with the oracle choosing every action. Not a test: numbers
depend on the machine and its load.
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")

from tasks import TASKS, get_task  # noqa: E402  (after the thread setting)


def _run(task, steps: int, seed: int, actions: list[int] | None) -> tuple[float, list[int]]:
    env = task.make_env(seed=seed)
    oracle = task.make_oracle()
    obs, _ = env.reset()
    oracle.reset(env)
    chosen: list[int] = []
    start = time.perf_counter()
    for i in range(steps):
        action = actions[i] if actions is not None else oracle.act(env, obs)
        obs, _, terminated, truncated, _ = env.step(action)
        if actions is None:
            oracle.observe(action)
        chosen.append(int(action))
        if terminated or truncated:
            obs, _ = env.reset()
            if actions is None:
                oracle.reset(env)
    elapsed = time.perf_counter() - start
    env.close()
    return steps / elapsed, chosen


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=3000, help="decisions per measurement")
    parser.add_argument("--tasks", default="", help="comma-separated task names (default: all registered)")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    if args.steps <= 0:
        parser.error(f"expected a positive --steps, got {args.steps}")
    names = [n for n in args.tasks.split(",") if n] or list(TASKS)
    print(f"{'task':<14}{'env+oracle/s':>14}{'env only/s':>12}{'oracle us/step':>16}")
    for name in names:
        task = get_task(name)
        with_oracle, actions = _run(task, args.steps, args.seed, None)
        env_only, _ = _run(task, args.steps, args.seed, actions)
        oracle_us = 1e6 * (1.0 / with_oracle - 1.0 / env_only)
        print(f"{name:<14}{with_oracle:>14,.0f}{env_only:>12,.0f}{oracle_us:>16.1f}")


if __name__ == "__main__":
    main()
