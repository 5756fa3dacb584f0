"""Benchmark of the learner on one CPU thread.

* ``agent.step`` latency (median, p99) for a 4-dim and a 128-byte observation with
  every feature on (EAQPR: both queries, passive rewarding, feedback every 3rd step);
* the time of one end-of-episode update (pi then A) at 1k, 10k and 50k stored
  samples, which should be flat because an update is a bounded number of steps.

Run: ``python bench/learner_latency.py`` (add ``--quick`` for a short run).
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402
import torch  # noqa: E402

from learner import Agent, Correction, Evaluation  # noqa: E402
from learner.dataset import SampleSource  # noqa: E402


def _observations(shape, n, rng):
    if shape == (128,):
        return rng.integers(0, 256, size=(n, *shape), dtype=np.uint8)
    return rng.normal(size=(n, *shape)).astype(np.float32)


def step_latency(shape, n_actions, steps, rng) -> tuple[float, float]:
    agent = Agent(shape, n_actions, "EAQPR", seed=0)
    observations = _observations(shape, steps, rng)
    times = np.empty(steps)
    for i, obs in enumerate(observations):
        feedback = Correction(i % n_actions) if i % 6 == 0 else (Evaluation(1) if i % 6 == 3 else None)
        start = time.perf_counter()
        agent.step(obs, feedback, now=i * 0.1)
        times[i] = time.perf_counter() - start
    times = times[100:] * 1e3
    return float(np.median(times)), float(np.percentile(times, 99))


def update_time(shape, n_actions, samples, rng, repeats=3) -> float:
    agent = Agent(shape, n_actions, "EAQPR", seed=0)
    observations = _observations(shape, samples, rng)
    actions = rng.integers(0, n_actions, size=samples)
    agent.step(observations[0], None, now=0.0)
    agent._aggregate(observations[0], 0, 1, SampleSource.CORRECTION)  # create the data set
    for obs, action in zip(observations[1:], actions[1:], strict=True):
        agent.dataset.aggregate(obs, int(action), 1 if action % 2 else -1, SampleSource.CORRECTION)
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        agent.end_episode()
        best = min(best, time.perf_counter() - start)
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="fewer steps and repeats")
    args = parser.parse_args()
    torch.set_num_threads(1)
    rng = np.random.default_rng(0)
    steps = 2_000 if args.quick else 20_000
    print(f"torch {torch.__version__}, threads {torch.get_num_threads()}")
    print("agent.step latency, EAQPR, feedback on 1/3 of steps")
    for shape, n_actions in (((4,), 2), ((128,), 3)):
        median, p99 = step_latency(shape, n_actions, steps, rng)
        print(f"  obs {shape!s:8}  median {median:.3f} ms   p99 {p99:.3f} ms")
    print("end-of-episode update (300 steps of pi, then 300 of A, batch 64 per head)")
    for shape, n_actions in (((4,), 2), ((128,), 3)):
        for samples in (1_000, 10_000, 50_000):
            seconds = update_time(shape, n_actions, samples, rng, repeats=1 if args.quick else 3)
            print(f"  obs {shape!s:8}  |D| = {samples:>6}: {seconds:.3f} s")


if __name__ == "__main__":
    main()
