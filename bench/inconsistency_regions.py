"""Measure every task's inconsistency region: the feature over the states its oracle visits, the 25% threshold.

Usage: ``python bench/inconsistency_regions.py [--tasks cartpole,skiing] [--share 0.25]``

A regional simulated teacher (``session.simulated``; Sect. 3.2.2: a person is inconsistent in
some situations) errs more often inside its task's ``inconsistency_region``. The rule for every
task: one scalar a person sees, thresholded at the quantile that puts 25% of the states the
task's oracle visits in its own greedy episodes from seeds 0, 1, ... inside (among the states
where the feature is defined: Pong's ball in play). The episodes per task are ``PLANS`` (20, or
the first 20,000 decisions of the long Atari games, or 100 of the short robot episodes).

For each task it prints the feature's range, the measured threshold and the share it gives,
and the constant in the code that the measurement backs, with the share the committed
threshold gives (the ``share`` the task's ``StateRegion`` records). Not a test; the numbers
are deterministic (seeded episodes) but take about a minute for every task together.
"""

from __future__ import annotations

import argparse
import importlib
import os
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from tasks import TASKS, get_task  # noqa: E402  (after the thread setting)
from tasks.regions import oracle_feature_values, share_inside, threshold_for_share  # noqa: E402

PLANS: dict[str, dict[str, int]] = {
    "cartpole": {"episodes": 20},
    "skiing": {"episodes": 20},
    "pong": {"episodes": 20, "max_decisions": 20_000},
    "pong_decoded": {"episodes": 20, "max_decisions": 20_000},
    "enduro": {"episodes": 20, "max_decisions": 20_000},
    "box_pushing": {"episodes": 20},
    "goalkeeper": {"episodes": 100},
    "pendulum_1d": {"episodes": 100},
    "pendulum_2d": {"episodes": 100},
}
"""How many of the oracle's episodes (from seeds 0, 1, ...) each task's measurement runs; others: 20."""

CONSTANTS: dict[str, str] = {
    "cartpole": "tasks.cartpole.FAST_POLE_THRESHOLD",
    "skiing": "tasks.skiing.RIGHT_SIDE_THRESHOLD",
    "pong": "tasks.pong.BALL_NEAR_PADDLE_THRESHOLD",
    "pong_decoded": "tasks.pong.BALL_NEAR_PADDLE_DECODED_THRESHOLD",
    "enduro": "tasks.enduro.FAST_CAR_THRESHOLD",
    "box_pushing": "tasks.robot.catalog.BOX_NEAR_TARGET_THRESHOLD",
    "goalkeeper": "tasks.robot.catalog.PUCK_NEAR_LINE_THRESHOLD",
    "pendulum_1d": "tasks.robot.catalog.FAST_BALL_1D_THRESHOLD",
    "pendulum_2d": "tasks.robot.catalog.FAST_BALL_2D_THRESHOLD",
}
"""The constant each task's threshold is committed as (module.NAME)."""


def constant(path: str) -> float:
    """The value of ``module.NAME``."""
    module, _, name = path.rpartition(".")
    return float(getattr(importlib.import_module(module), name))


def measure(name: str, share: float) -> str:
    """One task's measurement, as a few lines of text."""
    task = get_task(name)
    region = task.inconsistency_region
    if region is None:
        return f"{name}: no inconsistency_region"
    plan = {"episodes": 20} | PLANS.get(name, {})
    started = time.perf_counter()
    values = oracle_feature_values(task, region.feature, **plan)
    seconds = time.perf_counter() - started
    defined = np.isfinite(values)
    measured = threshold_for_share(values, share, region.above)
    sign = ">=" if region.above else "<="
    committed_path = CONSTANTS.get(name)
    committed = constant(committed_path) if committed_path else region.threshold
    lines = [
        f"{name}: region {region.name!r} ({region.description}): {region.feature.__name__} {sign} threshold",
        f"  states: {values.size:,} ({plan}; {seconds:.1f} s), feature defined at {defined.mean():.1%}, "
        f"range {np.min(values[defined]):.4g} .. {np.max(values[defined]):.4g}, "
        f"quartiles {', '.join(f'{q:.4g}' for q in np.percentile(values[defined], [25, 50, 75]))}",
        f"  measured threshold {measured:.4g}: {share_inside(values[defined], measured, region.above):.1%} "
        f"of the defined states, {share_inside(values, measured, region.above):.1%} of all inside",
        f"  backs {committed_path or '(no constant listed)'} = {committed:g}: "
        f"{share_inside(values[defined], committed, region.above):.1%} of the defined states, "
        f"{share_inside(values, committed, region.above):.1%} of all inside (StateRegion.share = {region.share:g})",
    ]
    if committed != region.threshold:
        lines.append(f"  WARNING: the task's region uses {region.threshold:g}, not the constant {committed:g}")
    if abs(share_inside(values, committed, region.above) - region.share) > 0.005:
        lines.append(f"  WARNING: the region records share {region.share:g}; update it (or the threshold)")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tasks", default="", help="comma-separated task names (default: every registered task)")
    parser.add_argument("--share", type=float, default=0.25, help="share of visited states inside (default 0.25)")
    args = parser.parse_args()
    if not 0.0 < args.share < 1.0:
        parser.error(f"--share: expected a number strictly between 0 and 1, got {args.share}")
    names = [n for n in args.tasks.split(",") if n] or list(TASKS)
    for name in names:
        print(measure(name, args.share), flush=True)


if __name__ == "__main__":
    main()
