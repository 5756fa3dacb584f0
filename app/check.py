"""``icreate check``: before a study, does this machine hold the frame budget while the agent trains?

Run on the lab machine that will run the study, it plays the study's task as a
teaching session does, with the study's decision rate, update interval and learner
(the scripted participant gives the feedback, so the agent trains as it would with a
person), for ``--seconds`` (a minute by default), headless or in a real window
(``--window``), after a few seconds of the bare paced loop as this machine's
baseline. One screen then says whether the budget held (``session.live.frame_timing``'s
``STUDY_BUDGET``, the rule ``icreate participants`` and the report flag sessions by),
with the figures: frames, deadlines missed (with the bare loop's), the longest frame,
decisions per second achieved against the plan, the compute time of a decision, and
the seconds the session waited for the learner. Exit status 0 when the budget held,
1 when it did not; the scratch store is deleted afterwards.
"""

from __future__ import annotations

import argparse
import os
import platform
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from session.live.frame_timing import MISS_FACTOR, STUDY_BUDGET, FrameBudget, missed_deadlines, within_budget
from study_protocol import StudyConfig, default_config, load_config

CHECK_HELP = "does this machine hold the study's frame budget while the agent trains? (run before a study)"
BASELINE_S = 5.0
"""Seconds of the bare paced loop measured first: how precisely this machine wakes a frame loop at all."""


@dataclass(frozen=True)
class CheckResult:
    """What one check measured, and its verdict."""

    fps: float
    frames: int
    missed: int
    longest_s: float
    baseline_missed_share: float
    decisions: int
    seconds: float
    planned_rate_hz: float | None
    decision_median_ms: float
    decision_p99_ms: float
    learner_wait_s: float
    updates: int
    budget: FrameBudget

    @property
    def missed_share(self) -> float:
        return self.missed / self.frames if self.frames else 0.0

    @property
    def holds(self) -> bool:
        """The session's frames held the study's budget (the rule stored sessions are flagged by)."""
        return self.frames > 0 and within_budget(self.frames, self.missed, self.longest_s, self.budget)

    @property
    def rate_hz(self) -> float:
        return self.decisions / self.seconds if self.seconds > 0 else 0.0


def check_result(
    baseline: np.ndarray,
    intervals: np.ndarray,
    decisions_s: np.ndarray,
    *,
    fps: float,
    seconds: float,
    planned_rate_hz: float | None,
    learner_wait_s: float,
    updates: int,
    budget: FrameBudget = STUDY_BUDGET,
) -> CheckResult:
    """The figures of a check from the measured frame intervals (s) and decision compute times (s)."""
    intervals, decisions_s = np.asarray(intervals, dtype=float), np.asarray(decisions_s, dtype=float)
    baseline = np.asarray(baseline, dtype=float)
    return CheckResult(
        fps=fps,
        frames=int(intervals.size),
        missed=missed_deadlines(intervals, fps),
        longest_s=float(intervals.max()) if intervals.size else 0.0,
        baseline_missed_share=missed_deadlines(baseline, fps) / baseline.size if baseline.size else 0.0,
        decisions=int(decisions_s.size),
        seconds=seconds,
        planned_rate_hz=planned_rate_hz,
        decision_median_ms=1000 * float(np.median(decisions_s)) if decisions_s.size else 0.0,
        decision_p99_ms=1000 * float(np.percentile(decisions_s, 99)) if decisions_s.size else 0.0,
        learner_wait_s=learner_wait_s,
        updates=updates,
        budget=budget,
    )


def format_check(result: CheckResult, config: StudyConfig, *, window: bool) -> str:
    """The one screen ``icreate check`` prints."""
    verdict = "HOLDS the frame budget" if result.holds else "does NOT hold the frame budget"
    planned = "the task's" if result.planned_rate_hz is None else f"{result.planned_rate_hz:g}"
    budget = result.budget
    lines = [
        f"icreate check: this machine {verdict} of the study '{config.name}'.",
        "",
        f"  machine        {platform.node()}: {os.cpu_count()} cores, {platform.processor() or platform.machine()}, "
        f"Python {platform.python_version()}",
        f"  played         {config.task}, {result.seconds:g} s {'in a window' if window else 'headless'} at "
        f"{result.fps:g} frames/s, learner '{config.learner_profile}', an update every "
        f"{config.update_interval_s or 'episode end'} s, {result.updates} updates trained",
        f"  frames         {result.frames:,} shown; {result.missed:,} late ({100 * result.missed_share:.2f}%; "
        f"late = longer than {MISS_FACTOR:g} frames); the bare loop here: "
        f"{100 * result.baseline_missed_share:.2f}% late",
        f"  longest frame  {1000 * result.longest_s:.1f} ms",
        f"  decisions      {result.rate_hz:.2f}/s of {planned}/s planned; compute per decision median "
        f"{result.decision_median_ms:.2f} ms, p99 {result.decision_p99_ms:.2f} ms",
        f"  learner waits  {result.learner_wait_s:.2f} s (episodes held for an update still training)",
        "",
        f"  budget         at most {100 * budget.max_missed_share:g}% late frames and no frame longer than "
        f"{1000 * budget.max_longest_s:g} ms: "
        + ("held." if result.holds else "NOT held: close other programs, or lower the study's frame rate."),
    ]
    return "\n".join(lines)


def add_check_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``icreate check``."""
    parser.add_argument("--config", type=Path, metavar="S.toml", help="the study's configuration (default: the default)")
    parser.add_argument("--seconds", type=float, default=60.0, help="seconds of teaching to play (default 60)")
    parser.add_argument("--fps", type=float, default=60.0, help="display frames per second (default 60)")
    parser.add_argument("--window", action="store_true", help="play in a real window instead of headless")


def run_check(args: argparse.Namespace) -> int:
    """Play the study's task with training; print the verdict; 0 when the budget held, 1 when not."""
    from app.pacing import bare_loop, measure

    if not (args.seconds > 0):
        raise ValueError(f"--seconds: expected a positive number of seconds, got {args.seconds:g}")
    config = default_config() if args.config is None else load_config(args.config)
    baseline = bare_loop(BASELINE_S, args.fps)
    with tempfile.TemporaryDirectory(prefix="icreate-check-") as scratch:
        figures = measure(
            config.task,
            args.seconds,
            args.fps,
            Path(scratch),
            0,
            decision_rate_hz=config.decision_rate_hz,
            update_interval_s=config.update_interval_s,
            learner_profile=config.learner_profile,
            headless=not args.window,
        )
    result = check_result(
        baseline,
        figures["running_intervals"],
        figures["decisions_s"],
        fps=args.fps,
        seconds=args.seconds,
        planned_rate_hz=config.decision_rate_hz,
        learner_wait_s=float(np.sum(figures["update_waits_s"])),
        updates=int(figures["agent_updates"]),
    )
    print(format_check(result, config, window=args.window))
    return 0 if result.holds else 1
