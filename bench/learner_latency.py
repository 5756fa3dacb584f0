"""Benchmark of the learner: decisions, end-of-episode updates, and a plain torch loop of the same work.

* ``agent.step`` latency (median, p99) for a 4-dim, a 128-byte and a (4, 84, 84)
  observation with every feature on (EAQPR: both queries, passive rewarding,
  feedback every 3rd step);
* the time of one end-of-episode update (300 steps of pi with five heads on their
  own batches of 64, then 300 steps of A) at 1k, 10k and 50k stored samples, which
  should be flat because an update is a bounded number of steps;
* the same work as a plain torch loop (one nn.Sequential per head, a Python loop
  over heads, autograd, torch.optim.Adam), the way one would write it first, to
  compare against.

Nothing here sets torch's thread count: the script measures what a researcher's
script gets under torch's defaults (one thread per core), where the agent bounds
its own threads (``LearnerSettings.torch_threads``). ``--loaded`` starts a second
process that keeps one core busy for the whole run; the plain loop then also runs
under torch's defaults, which is what made an update 15x slower here.

The agent has the settings of a learner profile (``--profile``, default the study's: every feature
of the profile on, e.g. bootstrap masks and out-of-bag mistake targets).

Run: ``python bench/learner_latency.py`` (quiet) and ``python bench/learner_latency.py --loaded``;
``--quick`` for a short run.
"""

from __future__ import annotations

import argparse
import contextlib
import subprocess
import sys
import time

import numpy as np
import torch
from torch import nn

from learner import LEARNER_PROFILES, Agent, Correction, Evaluation, profile_settings
from learner.dataset import SampleSource
from learner.labels import categorical_cross_entropy, feedback_labels
from learner.settings import default_architecture
from learner.training import as_input

SHAPES = (((4,), 2), ((128,), 3), ((4, 84, 84), 3))


@contextlib.contextmanager
def competing_process(enabled: bool):
    """A second process spinning on one core for as long as the block runs."""
    if not enabled:
        yield
        return
    process = subprocess.Popen([sys.executable, "-c", "while True: pass"])
    try:
        time.sleep(0.5)
        yield
    finally:
        process.kill()
        process.wait()


def _observations(shape, n, rng):
    if shape == (4,):
        return rng.normal(size=(n, *shape)).astype(np.float32)
    return rng.integers(0, 256, size=(n, *shape), dtype=np.uint8)


PROFILE = {"name": "expressive"}
"""The learner profile of every agent here (set from ``--profile`` in ``main``)."""


def _agent(shape, n_actions) -> Agent:
    return Agent(shape, n_actions, "EAQPR", seed=0, **profile_settings(PROFILE["name"]))


def step_latency(shape, n_actions, steps, rng) -> tuple[float, float]:
    agent = _agent(shape, n_actions)
    observations = _observations(shape, min(steps, 2_000), rng)
    times = np.empty(steps)
    for i in range(steps):
        feedback = Correction(i % n_actions) if i % 6 == 0 else (Evaluation(1) if i % 6 == 3 else None)
        start = time.perf_counter()
        agent.step(observations[i % len(observations)], feedback, now=i * 0.1)
        times[i] = time.perf_counter() - start
    times = times[100:] * 1e3
    return float(np.median(times)), float(np.percentile(times, 99))


def _filled_agent(shape, n_actions, samples, rng) -> Agent:
    """An EAQPR agent whose D holds ``samples`` random triples (frames stored as their encoding)."""
    agent = _agent(shape, n_actions)
    actions = rng.integers(0, n_actions, size=samples)
    h = np.where(actions % 2 == 1, 1, -1)
    for start in range(0, samples, 500):
        observations = _observations(shape, min(500, samples - start), rng)
        if agent._net.encoder is not None:
            with torch.no_grad():
                observations = agent._net.encode(as_input(observations)).numpy()
        for obs, action, sign in zip(observations, actions[start:], h[start:], strict=False):
            agent._aggregate(obs, int(action), int(sign), SampleSource.CORRECTION)
    return agent


def update_time(shape, n_actions, samples, rng, repeats) -> float:
    agent = _filled_agent(shape, n_actions, samples, rng)
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        agent.end_episode()
        best = min(best, time.perf_counter() - start)
    return best


def plain_loop_update_time(shape, n_actions, samples, rng, *, steps=300, batch=64) -> float:
    """The same work written plainly: per-head modules, a loop over heads, autograd, torch.optim.Adam.

    Frames are taken as their encoding here too, so that both do the same arithmetic.
    """
    architecture = default_architecture(shape, 5)
    n_in = architecture.encoding_width if architecture.convolutional else int(np.prod(shape))
    width = architecture.trunk_width
    trunk = nn.Sequential(nn.Linear(n_in, width), nn.Tanh())
    heads = nn.ModuleList()
    for hidden in architecture.head_layers:
        layers, w = [], width
        for size in hidden:
            layers += [nn.Linear(w, size), nn.Tanh()]
            w = size
        heads.append(nn.Sequential(*layers, nn.Linear(w, n_actions)))
    mistake = nn.Sequential(nn.Linear(width, 64), nn.Tanh(), nn.Linear(64, 1))
    policy_optimizer = torch.optim.Adam([*trunk.parameters(), *heads.parameters()], lr=1e-3, weight_decay=1e-2)
    mistake_optimizer = torch.optim.Adam(mistake.parameters(), lr=1e-3, weight_decay=1e-2)
    data = torch.randn(samples, n_in)
    actions = rng.integers(0, n_actions, size=samples)
    labels = torch.from_numpy(feedback_labels(actions, np.where(actions % 2 == 1, 1, -1), n_actions))
    start = time.perf_counter()
    for _ in range(steps):
        index = torch.from_numpy(rng.integers(0, samples, size=(5, batch)))
        loss = sum(
            categorical_cross_entropy(head(trunk(data[index[k]])).log_softmax(-1), labels[index[k]])
            for k, head in enumerate(heads)
        )
        policy_optimizer.zero_grad()
        loss.backward()
        policy_optimizer.step()
    for _ in range(steps):
        index = torch.from_numpy(rng.integers(0, samples, size=batch))
        with torch.no_grad():
            features = trunk(data[index])
            votes = torch.stack([head(features).softmax(-1) for head in heads]).mean(0).argmax(-1)
        targets = (votes != torch.from_numpy(actions)[index]).float()
        loss = nn.functional.binary_cross_entropy_with_logits(mistake(features).squeeze(-1), targets)
        mistake_optimizer.zero_grad()
        loss.backward()
        mistake_optimizer.step()
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="fewer steps and repeats")
    parser.add_argument("--loaded", action="store_true", help="a second process keeps one core busy throughout")
    parser.add_argument(
        "--profile", choices=sorted(LEARNER_PROFILES), help="the learner profile (default: the study's)"
    )
    args = parser.parse_args()
    from study_protocol import default_config

    PROFILE["name"] = args.profile or default_config().learner_profile
    rng = np.random.default_rng(0)
    steps = 2_000 if args.quick else 20_000
    repeats = 1 if args.quick else 3
    with competing_process(args.loaded):
        print(
            f"torch {torch.__version__}, torch's default threads {torch.get_num_threads()} (not changed here), "
            f"{'a competing process on one core' if args.loaded else 'quiet machine'}, "
            f"learner profile '{PROFILE['name']}' {dict(profile_settings(PROFILE['name']))}"
        )
        print("agent.step latency, EAQPR, feedback on 1/3 of steps")
        for shape, n_actions in SHAPES:
            median, p99 = step_latency(shape, n_actions, steps // 4 if len(shape) == 3 else steps, rng)
            print(f"  obs {shape!s:12}  median {median:.3f} ms   p99 {p99:.3f} ms")
        print("end-of-episode update (300 steps of pi, five heads on own batches of 64, then 300 of A)")
        for shape, n_actions in SHAPES:
            sizes = (1_000, 10_000) if len(shape) == 3 else (1_000, 10_000, 50_000)
            figures = [update_time(shape, n_actions, n, rng, repeats) for n in sizes]
            listed = "   ".join(f"|D| = {n:>6}: {s:.3f} s" for n, s in zip(sizes, figures, strict=True))
            print(f"  obs {shape!s:12}  {listed}")
        print("the same work as a plain torch loop (per-head modules, autograd, torch.optim.Adam), |D| = 10,000")
        for threads in (None, 1):
            if threads is not None:
                torch.set_num_threads(threads)
            label = "torch default threads" if threads is None else "one thread set by hand"
            for shape, n_actions in SHAPES:
                seconds = plain_loop_update_time(shape, n_actions, 10_000, rng)
                print(f"  obs {shape!s:12}  {label:24} {seconds:.3f} s")


if __name__ == "__main__":
    main()
