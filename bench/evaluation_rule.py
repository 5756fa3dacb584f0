"""How long a greedy evaluation episode of the study's task lasts: the facts behind ``Task.evaluation_cap``.

The study's objective measure is the greedy return of the policy a session left, played off screen
(``session.evaluation``). Its rule is the task's: episodes capped at ``Task.evaluation_cap`` decisions
and started with 0..``Task.evaluation_noop_max`` no-ops (the ALE's no-op starts, Machado et al. 2018,
so that the episodes of a deterministic game and policy differ). This script plays the task's expert,
a random policy and the expert with some of its actions replaced by random ones, from no-op starts,
with no cap short of 20,000 decisions, and prints each episode's decisions, return, whether it ended
with the course and the gates it left unpassed: the cap must lie well past them.

Run: ``python bench/evaluation_rule.py`` (Skiing; ``--task``, ``--episodes``).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from tasks import get_task

UNCAPPED = 20_000


def play(task, policy, seed: int, noops: int) -> tuple[int, float, bool, int | None]:
    """One episode from ``noops`` no-op decisions: (decisions, return, ended with the task, gates remaining)."""
    env = task.make_env(seed=seed, for_people=True, max_episode_steps=UNCAPPED)
    try:
        observation, info = env.reset()
        total, decisions, terminated, truncated = 0.0, 0, False, False
        while decisions < noops and not (terminated or truncated):
            observation, reward, terminated, truncated, info = env.step(task.noop_action)
            total, decisions = total + float(reward), decisions + 1
        policy.reset(env)
        while not (terminated or truncated):
            action = policy.act(env, observation)
            observation, reward, terminated, truncated, info = env.step(action)
            policy.observe(action)
            total, decisions = total + float(reward), decisions + 1
        return decisions, total, bool(terminated), info.get("gates_remaining")
    finally:
        env.close()


class Noisy:
    """The expert with a share of its decisions replaced by a uniformly random action."""

    def __init__(self, task, share: float, rng: np.random.Generator) -> None:
        self.expert, self.share, self.rng, self.n = task.make_oracle(), share, rng, task.n_actions

    def reset(self, env) -> None:
        self.expert.reset(env)

    def act(self, env, observation) -> int:
        action = self.expert.act(env, observation)
        return int(self.rng.integers(self.n)) if self.rng.random() < self.share else action

    def observe(self, action: int) -> None:
        self.expert.observe(action)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--task", default="skiing")
    parser.add_argument("--episodes", type=int, default=5, help="episodes per policy (default 5)")
    args = parser.parse_args()
    task = get_task(args.task)
    rng = np.random.default_rng(0)
    policies = {f"expert, {int(100 * s)}% random actions": s for s in (0.0, 0.3, 0.8, 1.0)}
    print(
        f"{task.name}: evaluation cap {task.evaluation_cap} decisions, no-op starts 0..{task.evaluation_noop_max}; "
        f"episodes from seeds 0..{args.episodes - 1}"
    )
    for name, share in policies.items():
        started = time.perf_counter()
        rows = []
        for seed in range(args.episodes):
            noops = int(rng.integers(0, task.evaluation_noop_max + 1))
            rows.append((noops, *play(task, Noisy(task, share, rng), seed, noops)))
        lengths = [r[1] for r in rows]
        print(f"  {name}: decisions {min(lengths)}-{max(lengths)} ({time.perf_counter() - started:.1f} s)")
        for noops, decisions, total, finished, gates in rows:
            print(f"    {noops:2d} no-ops: {decisions:6d} decisions, return {total:9.0f}, "
                  f"{'ended' if finished else 'not ended'}, gates unpassed {gates}")


if __name__ == "__main__":
    main()
