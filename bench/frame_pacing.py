"""Frame pacing of the live teaching screen as a ratio to a bare paced loop, measured in one run.

The machine's scheduler alone misses deadlines (on a shared, loaded virtual
machine a sleeping loop is woken late now and then), so the app's miss rate
means little on its own. This script measures both in the same run, in
alternating blocks of ``--seconds`` each (bare, app, bare, app, ...), each
measured by the app in a process of its own (``python -m app.pacing``):

* **bare**: the app's pacing (``app.clock.RealTimeClock``: the same frame
  budget, sleeping to the next deadline) doing no work at all;
* **app**: ``icreate play`` (the study's teaching screen) headless under SDL's
  dummy driver in real time (wall clock, 60 frames per second) with the
  scripted participant giving feedback, background episode updates and the
  final evaluation included.

A frame misses when the interval between two frame starts is over 1.5 times
the budget (25 ms at 60 fps). Reported: both miss rates per block and pooled,
the app's excess over the bare loop in percentage points (target: at most 0.5)
for all frames and for frames while training runs, the frames' own work, the
decision latency, and what the store's WAL fsync costs: every ``fsync`` the store
makes (``data.store``: from a worker thread, steps every 0.5 s, other records at
once) is timed, and the frames during which one ran are compared with the
others (with the fsync in the frame loop, as before, such frames missed 4.6% of
their deadlines against 0.6% for the others).

Per task it also reports the longest pause of the game loop (the longest
interval between two frames of the teaching screen) and the longest time the
game waited between episodes for the agent's update beyond the planned pause
(``LiveSession.update_waits``; the session clock holds then). ``icreate play
--task goalkeeper`` showed "The agent is learning..." for 14 s in a window:
goalkeeper episodes last 1-6 s, and when an update outlasts an episode the next
one must wait for it (updates never overlap).

Run: ``python bench/frame_pacing.py`` (``--seconds`` per block, default 30;
``--rounds``, default 2; ``--tasks cartpole,skiing``; ``--dir`` for the stores,
default a temporary folder; it should be on the disk a study would use, as
fsync costs nothing on a RAM disk; ``--decision-rate 15 --update-interval 10``: the
study's settings, decisions at the game's speed and updates within episodes).
CartPole's short episodes keep background training running most of the time;
Skiing is the study's task.
"""

from __future__ import annotations

import argparse
import itertools
import math
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
"""The repository: ``app.pacing`` is run from here."""
_BLOCKS = itertools.count()

RUNNING_EXCESS_PP = 0.2
"""Target: late frames of the running screen, percentage points above the bare paced loop."""
RUNNING_LONGEST_S = 0.05
"""Target: the longest frame interval of the running screen."""
MISS_FACTOR = 1.5
"""A frame misses when its interval is over this many frame budgets."""
TARGET_EXCESS_PP = 0.5
"""The app may miss at most this many percentage points more deadlines than the bare loop."""


def frame_stats(intervals: np.ndarray, budget_s: float) -> dict[str, float]:
    """Count, median and p99 (ms), misses and miss rate of frame intervals (s)."""
    if intervals.size == 0:
        return {"frames": 0, "misses": 0, "median_ms": math.nan, "p99_ms": math.nan, "over_1.5x": math.nan}
    misses = int(np.sum(intervals > MISS_FACTOR * budget_s))
    return {
        "frames": int(intervals.size),
        "misses": misses,
        "median_ms": float(np.median(intervals) * 1e3),
        "p99_ms": float(np.percentile(intervals, 99) * 1e3),
        "over_1.5x": misses / intervals.size,
    }


def rate_interval(misses: int, frames: int) -> tuple[float, float]:
    """Wilson's 95% interval of a miss rate (frames are not independent, so read it as a rough guide)."""
    if frames == 0:
        return math.nan, math.nan
    z, p = 1.96, misses / frames
    centre = (p + z * z / (2 * frames)) / (1 + z * z / frames)
    half = z * math.sqrt(p * (1 - p) / frames + z * z / (4 * frames * frames)) / (1 + z * z / frames)
    return max(0.0, centre - half), min(1.0, centre + half)


def _block(kind: str, seconds: float, fps: float, scratch: Path, *options: str) -> dict:
    """One block measured by the app in a process of its own (``python -m app.pacing``): its figures."""
    out = scratch / f"block-{next(_BLOCKS)}.npz"
    env = dict(os.environ)
    env.setdefault("OMP_NUM_THREADS", "1")
    env.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
    env["PYTHONPATH"] = os.pathsep.join(filter(None, (str(ROOT), env.get("PYTHONPATH"))))
    command = [sys.executable, "-m", "app.pacing", kind, "--seconds", str(seconds), "--fps", str(fps)]
    subprocess.run([*command, *options, "--out", str(out)], check=True, env=env, cwd=ROOT)
    with np.load(out) as saved:
        figures = {name: saved[name] for name in saved.files}
    return {name: value.item() if value.ndim == 0 else value for name, value in figures.items()}


def measure(
    task: str,
    seconds: float,
    fps: float,
    directory: Path,
    block: int,
    *,
    decision_rate_hz: float | None = None,
    update_interval_s: float | None = None,
) -> dict[str, np.ndarray | int | str]:
    """One real-time teaching session of ``task``: per-frame figures of its teaching screen, decisions, fsyncs."""
    options = ["--task", task, "--dir", str(directory), "--block", str(block)]
    if decision_rate_hz is not None:
        options += ["--decision-rate", str(decision_rate_hz)]
    if update_interval_s is not None:
        options += ["--update-interval", str(update_interval_s)]
    return _block("app", seconds, fps, directory, *options)


def bare_loop(seconds: float, fps: float, directory: Path) -> np.ndarray:
    """Frame intervals (s) of the app's pacing loop doing nothing: how precisely this machine wakes it."""
    return _block("bare", seconds, fps, directory)["intervals"]


def _pct(x: float) -> str:
    return f"{100 * x:.2f}%"


def _row(label: str, s: dict[str, float]) -> str:
    return (
        f"  {label:>22} {s['frames']:>7} {s['misses']:>7} {_pct(s['over_1.5x']):>9} "
        f"{s['median_ms']:>10.2f} {s['p99_ms']:>8.2f}"
    )


def _ms(values: np.ndarray) -> str:
    if values.size == 0:
        return "none"
    return (
        f"{values.size} fsyncs, median {1e3 * np.median(values):.2f} ms, p99 {1e3 * np.percentile(values, 99):.2f} ms, "
        f"max {1e3 * np.max(values):.2f} ms"
    )


def _pooled(blocks: list[dict], key: str) -> np.ndarray:
    return np.concatenate([b[key] for b in blocks])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=30.0, help="seconds per block, bare and app (default 30)")
    parser.add_argument("--rounds", type=int, default=2, help="rounds of (bare, app) blocks per task (default 2)")
    parser.add_argument("--fps", type=float, default=60.0)
    parser.add_argument("--tasks", default="cartpole,skiing,goalkeeper", help="comma-separated task names")
    parser.add_argument("--decision-rate", type=float, help="decisions per second (default: the task's)")
    parser.add_argument(
        "--update-interval",
        type=float,
        help="session seconds between updates within an episode (the study's: 10; default: episode ends only)",
    )
    parser.add_argument("--dir", default=None, help="folder for the scratch stores (default: a temporary folder)")
    args = parser.parse_args()
    budget = 1.0 / args.fps
    tasks = args.tasks.split(",")
    load = os.getloadavg()
    print(
        f"{os.cpu_count()} cores, load average {load[0]:.2f} / {load[1]:.2f} / {load[2]:.2f} at the start; "
        f"{args.fps:g} fps (budget {1e3 * budget:.2f} ms, a miss is a frame over {1e3 * MISS_FACTOR * budget:.1f} ms); "
        f"blocks of {args.seconds:g} s, bare and app alternating"
    )
    bare_blocks: list[np.ndarray] = []
    app_blocks: list[dict] = []
    with tempfile.TemporaryDirectory(dir=args.dir) as scratch:
        for round_index in range(args.rounds):
            for task in tasks:
                bare = frame_stats(bare_loop(args.seconds, args.fps, Path(scratch)), budget)
                app = measure(
                    task,
                    args.seconds,
                    args.fps,
                    Path(scratch),
                    len(app_blocks),
                    decision_rate_hz=args.decision_rate,
                    update_interval_s=args.update_interval,
                )
                bare_blocks.append(bare)
                app_blocks.append(app)
                a = frame_stats(app["intervals"], budget)
                t = frame_stats(app["intervals"][app["training"]], budget)
                print(
                    f"round {round_index + 1} {task:>9}: bare {_pct(bare['over_1.5x'])} of {bare['frames']}, "
                    f"app {_pct(a['over_1.5x'])} of {a['frames']} (while training {_pct(t['over_1.5x'])} of "
                    f"{t['frames']}): excess {100 * (a['over_1.5x'] - bare['over_1.5x']):+.2f} pp; "
                    f"{app['episodes']} episodes, {app['updates']} updates"
                )

    bare_misses = sum(b["misses"] for b in bare_blocks)
    bare_frames = sum(b["frames"] for b in bare_blocks)
    bare_rate = bare_misses / bare_frames
    print(f"\npooled over {args.rounds} round(s)")
    print(f"  {'frames':>22} {'n':>7} {'misses':>7} {'> 1.5x':>9} {'median ms':>10} {'p99 ms':>8}")
    print(
        f"  {'bare loop':>22} {bare_frames:>7} {bare_misses:>7} {_pct(bare_rate):>9} "
        f"{np.median([b['median_ms'] for b in bare_blocks]):>10.2f} {max(b['p99_ms'] for b in bare_blocks):>8.2f}"
    )
    excesses = []
    for task in tasks:
        mine = [a for a in app_blocks if a["task"] == task]
        intervals, training = _pooled(mine, "intervals"), _pooled(mine, "training")
        for label, chosen in (("all", slice(None)), ("training", training), ("idle", ~training)):
            stats = frame_stats(intervals[chosen], budget)
            print(_row(f"{task} app, {label}", stats))
            if label != "idle":
                excesses.append((task, label, 100 * (stats["over_1.5x"] - bare_rate)))
    low, high = rate_interval(bare_misses, bare_frames)
    print(f"  (bare loop: 95% interval {_pct(low)} - {_pct(high)}; frames are not independent, read it as a guide)")
    print(f"\napp minus bare loop, percentage points of frames over 1.5x the budget (target <= {TARGET_EXCESS_PP} pp):")
    for task, label, excess in excesses:
        print(f"  {task:>9} {label:>8}: {excess:+.2f} pp ({'met' if excess <= TARGET_EXCESS_PP else 'NOT met'})")

    print("\nframe work, decisions, and the store's WAL fsync in the frame loop")
    for task in tasks:
        mine = [a for a in app_blocks if a["task"] == task]
        work, intervals = _pooled(mine, "work"), _pooled(mine, "intervals")
        decisions, delays = 1e3 * _pooled(mine, "decisions_s"), 1e3 * _pooled(mine, "delays_s")
        print(
            f"  {task}: frame work median {1e3 * np.median(work):.2f} ms, over the budget in "
            f"{_pct(float(np.mean(work > budget)))} of frames; decision compute median {np.median(decisions):.2f} ms, "
            f"p99 {np.percentile(decisions, 99):.2f} ms; key press -> executing decision median "
            f"{np.median(delays):.1f} ms, max {np.max(delays):.1f} ms"
        )
        in_loop = sum(a["main_thread_fsyncs"] for a in mine)
        print(f"    fsyncs: {_ms(_pooled(mine, 'fsync_s'))}; {in_loop} of them in the frame loop's thread")
        fsync_frames, training = _pooled(mine, "fsync_frames"), _pooled(mine, "training")
        groups = (
            ("during an fsync", fsync_frames),
            ("  of them while training", fsync_frames & training),
            ("without an fsync", ~fsync_frames),
            ("  of them while training", ~fsync_frames & training),
        )
        for label, chosen in groups:
            stats = frame_stats(intervals[chosen], budget)
            low, high = rate_interval(stats["misses"], stats["frames"])
            work_median = 1e3 * np.median(work[chosen]) if chosen.any() else math.nan
            work_p99 = 1e3 * np.percentile(work[chosen], 99) if chosen.any() else math.nan
            print(
                f"    frames {label:>22}: {stats['misses']:>4}/{stats['frames']:<6} over 1.5x = "
                f"{_pct(stats['over_1.5x']):>7} (95% {_pct(low)} - {_pct(high)}); own work median "
                f"{work_median:.2f} ms, p99 {work_p99:.2f} ms"
            )
    print("\nlongest pauses per task (the game loop, and the game waiting for the agent's update beyond the pause)")
    for task in tasks:
        mine = [a for a in app_blocks if a["task"] == task]
        intervals, waits = _pooled(mine, "intervals"), _pooled(mine, "update_waits_s")
        longest_wait = f"{np.max(waits):.2f} s" if waits.size else "none"
        print(
            f"  {task:>11}: longest frame interval {1e3 * np.max(intervals):.1f} ms "
            f"(budget {1e3 * budget:.1f} ms); waits for an update: {waits.size}, longest {longest_wait}, "
            f"total {np.sum(waits):.2f} s of {sum(len(a['intervals']) for a in mine) * budget:.0f} s"
        )
    print(
        "\nthe running screen only (what each session stores as its frame timing: the game and the pauses between"
        f" episodes, training included, the final evaluation's card not), against the targets (<= {RUNNING_EXCESS_PP}"
        f" pp over the bare loop, no frame longer than {1e3 * RUNNING_LONGEST_S:.0f} ms)"
    )
    bare_share = bare_misses / bare_frames if bare_frames else 0.0
    for task in tasks:
        running = _pooled([a for a in app_blocks if a["task"] == task], "running_intervals")
        stats = frame_stats(running, budget)
        excess = 100 * (stats["over_1.5x"] - bare_share)
        longest = float(np.max(running)) if running.size else 0.0
        met = excess <= RUNNING_EXCESS_PP and longest <= RUNNING_LONGEST_S
        print(
            f"  {task:>11}: {_pct(stats['over_1.5x'])} of {stats['frames']} late ({excess:+.2f} pp), longest "
            f"{1e3 * longest:.1f} ms: {'met' if met else 'NOT met'}"
        )
    load = os.getloadavg()
    print(f"\nload average at the end {load[0]:.2f} / {load[1]:.2f} / {load[2]:.2f}")


if __name__ == "__main__":
    main()
