"""Frame pacing of the live teaching screen, measured headless on the real application code.

Runs ``icreate play`` (the study's teaching screen) under SDL's dummy driver in
real time (wall clock, 60 frames per second) with the scripted participant
giving feedback, and reports:

* the frame-time distribution (interval between frame starts): median, p99 and
  the share of frames over 1.5 times the frame budget (25 ms at 60 fps),
  separately for frames while a background episode update (or the final
  evaluation) runs and frames without;
* the share of frames whose own work (events, update, drawing, flip) took more
  than the budget: what the app costs, apart from the operating system's
  scheduling;
* a baseline: the same pacing loop doing nothing, which shows how late the
  machine wakes a sleeping loop (on a shared, loaded machine this alone misses
  frames);
* the decision latency: compute time of one decision (agent step, environment
  step, store append) and the delay from a key press to the decision that
  executes it.

CartPole's short episodes keep background training running most of the time;
Skiing is the study's task. Run: ``python bench/frame_pacing.py`` (``--seconds``
per task, default 40; ``--tasks cartpole,skiing``).
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ["SDL_VIDEODRIVER"] = "dummy"
os.environ["SDL_AUDIODRIVER"] = "dummy"

import numpy as np  # noqa: E402

from app.clock import RealTimeClock  # noqa: E402
from app.loop import FrameInfo  # noqa: E402
from app.play import PlayRequest  # noqa: E402
from app.runner import run_play  # noqa: E402
from app.settings import AppSettings, DisplaySettings, LiveSettings, RunSettings, ScriptSettings  # noqa: E402


def frame_stats(intervals: np.ndarray, budget_s: float) -> dict[str, float]:
    """Median, p99 (ms) and the share over 1.5x the budget of frame intervals (s)."""
    if intervals.size == 0:
        return {"frames": 0, "median_ms": float("nan"), "p99_ms": float("nan"), "over_1.5x": float("nan")}
    return {
        "frames": int(intervals.size),
        "median_ms": float(np.median(intervals) * 1e3),
        "p99_ms": float(np.percentile(intervals, 99) * 1e3),
        "over_1.5x": float(np.mean(intervals > 1.5 * budget_s)),
    }


def measure(task: str, seconds: float, fps: float, directory: Path) -> dict[str, object]:
    """One real-time teaching session of ``task``; frame and decision statistics."""
    frames: list[FrameInfo] = []
    settings = AppSettings(
        display=DisplaySettings(fps=fps),
        run=RunSettings(clock="wall", time_scale=1.0, headless=True, frame_limit=int((seconds + 8) * fps)),
        live=LiveSettings(evaluation_episodes=1),
        script=ScriptSettings(seed=1, reading_s=0.5),
    )
    request = PlayRequest(
        "EAQPR", seed=0, minutes=seconds / 60.0, participant_id="bench", store_path=directory / f"{task}.sqlite"
    )
    run = run_play(settings, request, task, observer=frames.append)
    session = run.flow.session
    teaching = [f for f in frames if f.scene == "teaching"]
    starts = np.array([f.real_start for f in teaching])
    intervals = np.diff(starts)
    training = np.array([f.training_active for f in teaching[1:]], dtype=bool)
    budget = 1.0 / fps
    decisions = np.asarray(session.decision_seconds) * 1e3
    delays = np.asarray(session.feedback_delays) * 1e3
    work = np.array([f.work_s for f in teaching[1:]])
    return {
        "task": task,
        "work_over_budget": float(np.mean(work > budget)),
        "work_over_budget_training": float(np.mean(work[training] > budget)) if training.any() else float("nan"),
        "work_median_ms": float(np.median(work) * 1e3),
        "all": frame_stats(intervals, budget),
        "training": frame_stats(intervals[training], budget),
        "idle": frame_stats(intervals[~training], budget),
        "decisions": int(decisions.size),
        "decision_median_ms": float(np.median(decisions)),
        "decision_p99_ms": float(np.percentile(decisions, 99)),
        "press_to_decision_median_ms": float(np.median(delays)) if delays.size else float("nan"),
        "press_to_decision_max_ms": float(np.max(delays)) if delays.size else float("nan"),
        "episodes": len(session.returns),
        "updates": len(session.summaries),
    }


def baseline(seconds: float, fps: float) -> dict[str, float]:
    """The pacing loop alone (no work): how precisely this machine wakes it."""
    clock = RealTimeClock(fps)
    starts = []
    for _ in range(int(seconds * fps)):
        clock.begin_frame()
        starts.append(time.perf_counter())
        clock.end_frame()
    return frame_stats(np.diff(starts), 1.0 / fps)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=40.0, help="teaching seconds per task (default 40)")
    parser.add_argument("--fps", type=float, default=60.0)
    parser.add_argument("--tasks", default="cartpole,skiing")
    args = parser.parse_args()
    base = baseline(min(args.seconds, 20.0), args.fps)
    print(
        f"baseline (pacing loop alone): {base['frames']} frames, median {base['median_ms']:.2f} ms, "
        f"p99 {base['p99_ms']:.2f} ms, over 1.5x budget {100 * base['over_1.5x']:.2f}%"
    )
    with tempfile.TemporaryDirectory() as directory:
        for task in args.tasks.split(","):
            result = measure(task, args.seconds, args.fps, Path(directory))
            print(
                f"\n{task}: {result['episodes']} episodes, {result['updates']} episode updates, "
                f"{result['decisions']} decisions"
            )
            print(f"  {'frames':>10} {'n':>6} {'median ms':>10} {'p99 ms':>8} {'> 1.5x budget':>14}")
            for label in ("all", "training", "idle"):
                s = result[label]
                print(
                    f"  {label:>10} {s['frames']:>6} {s['median_ms']:>10.2f} {s['p99_ms']:>8.2f} "
                    f"{100 * s['over_1.5x']:>13.2f}%"
                )
            print(
                f"  frame work (events, update, draw, flip): median {result['work_median_ms']:.2f} ms; over the "
                f"budget in {100 * result['work_over_budget']:.2f}% of frames "
                f"({100 * result['work_over_budget_training']:.2f}% while training)"
            )
            print(
                f"  decision compute: median {result['decision_median_ms']:.2f} ms, "
                f"p99 {result['decision_p99_ms']:.2f} ms"
            )
            print(
                f"  key press -> executing decision: median {result['press_to_decision_median_ms']:.1f} ms, "
                f"max {result['press_to_decision_max_ms']:.1f} ms (decision period "
                f"{1000 / 10:.0f} ms at 10 Hz)"
            )


if __name__ == "__main__":
    main()
