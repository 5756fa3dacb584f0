"""The frame loop's pacing measured in one process: a bare paced loop, or ``icreate play`` headless in real time.

What ``bench/frame_pacing.py`` runs for each of its blocks (``python -m app.pacing
bare ...`` or ``python -m app.pacing app ...``), so that the benchmark itself needs no
part of the app:

* **bare**: the app's pacing (``app.clock.RealTimeClock``: the same frame budget,
  sleeping to the next deadline) doing no work at all; saved: the frame intervals;
* **app**: ``icreate play`` (the study's teaching screen) headless under SDL's dummy
  driver in real time (wall clock) with the scripted participant giving feedback,
  background episode updates and the final evaluation included; saved: per frame of
  the teaching screen its interval, whether training ran and its own work, which
  frames overlapped one of the study store's WAL fsyncs (each timed, ``data.store``),
  and the session's decision times, feedback delays, episodes, updates and update waits.

Each block's figures go to ``--out`` as a NumPy ``.npz`` file; the benchmark reads and reports them.
"""

from __future__ import annotations

import argparse
import threading
import time
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path

import numpy as np

import data.store.durability
from app.clock import RealTimeClock
from app.loop import FrameInfo
from app.play import PlayRequest
from app.runner import run_play
from app.settings import AppSettings, DisplaySettings, LiveSettings, RunSettings, ScriptSettings


@contextmanager
def timed_fsyncs() -> Iterator[list[tuple[float, float, bool]]]:
    """Record ``(perf_counter at start, seconds, in the main thread)`` of every fsync the study store makes inside.

    The store's worker thread makes them (``data.store``); one in the main thread
    would be one the frame loop waited for (``flush`` and ``close`` only).
    """
    calls: list[tuple[float, float, bool]] = []
    real = data.store.durability._fsync

    def fsync(fd: int) -> None:
        start = time.perf_counter()
        try:
            real(fd)
        finally:
            calls.append((start, time.perf_counter() - start, threading.current_thread() is threading.main_thread()))

    data.store.durability._fsync = fsync
    try:
        yield calls
    finally:
        data.store.durability._fsync = real


def frames_with_fsync(starts: np.ndarray, syncs: list[tuple[float, float, bool]]) -> np.ndarray:
    """Which frame intervals (one start to the next) overlap an fsync, in whichever thread it ran."""
    marked = np.zeros(max(0, starts.size - 1), dtype=bool)
    for begin, seconds, _ in syncs:
        first = max(0, int(np.searchsorted(starts, begin, side="right")) - 1)
        last = min(marked.size - 1, int(np.searchsorted(starts, begin + seconds, side="right")) - 1)
        marked[first : last + 1] = True
    return marked


def measure(
    task: str,
    seconds: float,
    fps: float,
    directory: Path,
    block: int,
    *,
    decision_rate_hz: float | None = None,
    update_interval_s: float | None = None,
    learner_profile: str | None = None,
    headless: bool = True,
) -> dict[str, np.ndarray | int | str]:
    """One real-time teaching session of ``task``: per-frame figures of its teaching screen, decisions, fsyncs."""
    frames: list[FrameInfo] = []
    settings = AppSettings(
        display=DisplaySettings(fps=fps),
        run=RunSettings(clock="wall", time_scale=1.0, headless=headless, frame_limit=int((seconds + 8) * fps)),
        live=LiveSettings(evaluation_episodes=1, decision_rate_hz=decision_rate_hz),
        script=ScriptSettings(seed=1, reading_s=0.5),
    )
    request = PlayRequest(
        "EAQPR",
        seed=block,
        minutes=seconds / 60.0,
        participant_id="bench",
        store_path=directory / f"{task}-{block}.sqlite",
        update_interval_s=update_interval_s,
        **({} if learner_profile is None else {"learner_profile": learner_profile}),
    )
    with timed_fsyncs() as syncs:
        run = run_play(settings, request, task, observer=frames.append)
    session = run.flow.session
    teaching = [f for f in frames if f.scene == "teaching"]
    starts = np.array([f.real_start for f in teaching])
    first, last = starts[0], starts[-1]
    syncs = [s for s in syncs if first <= s[0] < last]
    return {
        "task": task,
        "intervals": np.diff(starts),
        "training": np.array([f.training_active for f in teaching[:-1]], dtype=bool),
        "work": np.array([f.work_s for f in teaching[:-1]]),
        "fsync_frames": frames_with_fsync(starts, syncs),
        "fsync_s": np.array([seconds for _, seconds, _ in syncs]),
        "main_thread_fsyncs": sum(main for _, _, main in syncs),
        "decisions_s": np.asarray(session.decision_seconds),
        "delays_s": np.asarray(session.feedback_delays),
        "episodes": len(session.returns),
        "updates": len(session.summaries),
        "agent_updates": session.agent.updates,
        "running_intervals": session.frame_timing.intervals,
        "update_waits_s": np.asarray(session.update_waits),
    }


def bare_loop(seconds: float, fps: float) -> np.ndarray:
    """Frame intervals (s) of the app's pacing loop doing nothing: how precisely this machine wakes it."""
    clock = RealTimeClock(fps)
    starts = []
    for _ in range(int(seconds * fps)):
        clock.begin_frame()
        starts.append(time.perf_counter())
        clock.end_frame()
    return np.diff(starts)


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m app.pacing", description=__doc__.splitlines()[0])
    kinds = parser.add_subparsers(dest="kind", required=True, metavar="KIND")
    bare = kinds.add_parser("bare", help="the app's pacing loop doing nothing")
    app = kinds.add_parser("app", help="icreate play headless in real time, the scripted participant teaching")
    for sub in (bare, app):
        sub.add_argument("--seconds", type=float, required=True, help="seconds of the block")
        sub.add_argument("--fps", type=float, default=60.0, help="frames per second (default 60)")
        sub.add_argument("--out", type=Path, required=True, help="the .npz file of the block's figures")
    app.add_argument("--task", required=True, help="task name")
    app.add_argument("--dir", type=Path, required=True, help="folder of the block's scratch store")
    app.add_argument("--block", type=int, required=True, help="the block's number (its seed and store name)")
    app.add_argument("--decision-rate", type=float, help="decisions per second (default: the task's)")
    app.add_argument("--update-interval", type=float, help="session seconds between updates within an episode")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Measure one block and save its figures (``--out``)."""
    args = _parser().parse_args(argv)
    if args.kind == "bare":
        figures = {"intervals": bare_loop(args.seconds, args.fps)}
    else:
        figures = measure(
            args.task,
            args.seconds,
            args.fps,
            args.dir,
            args.block,
            decision_rate_hz=args.decision_rate,
            update_interval_s=args.update_interval,
        )
    np.savez(args.out, **{name: np.asarray(value) for name, value in figures.items()})
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
