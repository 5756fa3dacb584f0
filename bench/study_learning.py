"""Does a ten-minute study session teach the agent to ski? Scripted participants through the study's sessions.

The protocol is ``docs/results/study-learning/protocol.md`` (fixed before the
runs). For each scripted participant i (1..N) this runs the teaching sessions of
the study's person number i (the same condition order and session seeds,
``study_protocol.participant_schedule``), each a real ``session.live.LiveSession``
(the study's teaching screen without the pygame drawing: the same plan, feedback
gate, background updates, store and final evaluation) driven at 60 frames per
second of session time on a stepped clock, with ``session.HumanLikeParticipant``
pressing and releasing the session's keys. Every background update and the final
evaluation are waited for in place, so a session is reproducible from its seeds.

Each session's outcome is written to ``OUT/sessions/<participant>-<condition>.json``
when it ends (the run resumes: a session with a file is not run again, and a
file is never overwritten); the table (``OUT/study-learning.md`` and ``.csv``)
is regenerated from all files at the end (``experiments.study_learning``).

Run: ``python bench/study_learning.py --participants 5 --out docs/results/study-learning/v1``
(``--decision-rate``, ``--update-interval``, ``--profile`` replace the study's
settings for a comparison; ``--minutes`` shortens the sessions for a smoke run).
``--inconsistency regional`` makes the human-like participant inconsistent in one part
of the task's state space (Sect. 3.2.2): it errs at ``--region-mistake-rate`` (0.5) at
looks where the state lies in the task's ``inconsistency_region`` and at its usual rate
elsewhere; each outcome records the choice and the region (``inconsistency``,
``region_mistake_rate``, ``region``).
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import tempfile
import time
from collections import Counter
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import fields, replace
from pathlib import Path
from typing import Any

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from data import SessionRecord, StudyLedger, StudyStore  # noqa: E402
from experiments import study_medians  # noqa: E402
from experiments.study_learning import csv_rows, markdown  # noqa: E402
from learner import CONDITIONS, Correction, Hold  # noqa: E402
from learner.settings import LEARNER_PROFILES  # noqa: E402
from session import (  # noqa: E402
    HumanLikeParticipant,
    HumanLikeSettings,
    InformativenessAudit,
    PressCorrection,
    ReleaseCorrection,
    ScriptedTeacher,
    StoreRecorder,
    Tap,
    TappingSettings,
    TeachingPlan,
    apply_key_actions,
)
from session.gate import feedback_kind  # noqa: E402
from session.live.plan import LiveTeachingSettings, live_teaching_plan  # noqa: E402
from session.live.teaching import LiveSession  # noqa: E402
from session.oracle import EpisodeOracle  # noqa: E402
from session.participant import (  # noqa: E402
    EXPERT_STYLE,
    ClosedLoopParticipant,
    ParticipantStyle,
    draw_style,
    tally_as_dict,
)
from study_protocol import StudyConfig, default_config, participant_schedule  # noqa: E402
from tasks import get_task  # noqa: E402

FPS = 60.0
"""Frames per second of session time (the app's display rate); the participant acts between frames."""
STEADY_WALL = 1_700_000_000.0


class _WallClock:
    """A fixed wall clock for the store's records (the benchmark has no person and no real time)."""

    def __init__(self) -> None:
        self.now = STEADY_WALL

    def __call__(self) -> float:
        self.now += 0.001
        return self.now


def session_key(participant: int, condition: str) -> str:
    """The file name (without .json) of a participant's session."""
    return f"P{participant:03d}-{condition}"


def _plan(config: StudyConfig, job: dict[str, Any]) -> TeachingPlan:
    """The session's plan as the study app builds it (``session.live.plan.live_teaching_plan``), on a stepped clock."""
    return live_teaching_plan(
        get_task(config.task),
        LiveTeachingSettings(fps=FPS, stepped_clock=True),
        job["condition"],
        job["seed"],
        job["minutes"],
        job["rate"],
        update_interval_s=job["interval"],
        learner_profile=job["profile"],
    )


def run_session(job: dict[str, Any]) -> dict[str, Any]:
    """One teaching session of one scripted participant; its outcome (a JSON-ready dict)."""
    import torch

    torch.set_num_threads(1)
    config: StudyConfig = job["config"]
    plan = _plan(config, job)
    task = plan.task
    actions = tuple(dict.fromkeys(a for name, a in task.key_map.items() if not name.startswith("[")))
    style_name = job.get("style", "human_like")
    closed_loop = style_name in CLOSED_LOOP_STYLES
    # the closed-loop participants are paired: one stream of draws per participant, the same in every condition
    script_seed = np.random.SeedSequence(job["script_seed"], spawn_key=(0,) if closed_loop else (job["position"],))
    rng = np.random.default_rng(script_seed)
    inconsistency, region = job.get("inconsistency", "uniform"), None
    style = None
    if closed_loop:
        style = participant_style(style_name, job["participant"], job.get("population_seed", 0), plan.duration_s)
        region = task.inconsistency_region if style.region_mistake_rate is not None else None
        inconsistency = "regional" if region is not None else "uniform"
        participant = ClosedLoopParticipant(
            style, task.make_oracle(), actions, rng, region=region, remaining=task.correction_remaining
        )
    elif style_name == "tapping":
        if inconsistency != "uniform":
            raise ValueError(f"the tapping participant has no regional inconsistency, got {inconsistency!r}")
        participant = TappingParticipant(TappingSettings(), task.make_oracle(), actions, rng)
    elif inconsistency == "regional":
        region = task.inconsistency_region
        if region is None:
            raise ValueError(
                f"--inconsistency regional needs the task's inconsistency_region; task {task.name!r} has none"
            )
        settings = HumanLikeSettings(region_mistake_rate=job["region_mistake_rate"])
        participant = HumanLikeParticipant(settings, task.make_oracle(), actions, rng, region=region)
    else:
        participant = HumanLikeParticipant(HumanLikeSettings(), task.make_oracle(), actions, rng)
    wall = _WallClock()
    started = time.perf_counter()
    with tempfile.TemporaryDirectory() as folder:
        store = StudyStore.create(Path(folder) / "study.sqlite", replace(config, name="study-learning-bench"))
        with store:
            StudyLedger(store).add_participant("SCRIPT001", kind="scripted")
            session_id = store.start_session(
                SessionRecord(
                    "SCRIPT001", "teaching", task.name, wall(), condition=plan.condition, seed=plan.seed,
                    settings=plan.record(),
                )
            )
            recorder = StoreRecorder(store, session_id, "SCRIPT001", wall, store_observations=False)
            auditor = _Auditor(task.make_oracle(), region=task_region(task))
            # one audit for the labels and the queries: the oracle is asked once per decision, both judge the same
            audit = InformativenessAudit(recorder, auditor.action, auditor.in_region)
            session = LiveSession(plan, audit)  # a Recorder like the store's, every call handed on
            session.start()
            participant.begin_session()
            dt = 1.0 / FPS
            while not session.over:
                view = session.loop.view() if session.accepting_feedback else None
                auditor.see(view)
                if isinstance(participant, TappingParticipant):
                    participant.drive(session, view)
                else:
                    apply_key_actions(participant.act(view, session.time), session)
                session.advance(dt)
            summary = session.summary()
    return {
        "key": session_key(job["participant"], job["condition"]),
        "participant": job["participant"],
        "condition": job["condition"],
        "position": job["position"],
        "seed": job["seed"],
        "script_seed": job["script_seed"],
        "style": style_name,
        "participant_style": None if style is None else style.as_dict(),
        **_inconsistency_record(
            inconsistency, style.region_mistake_rate if style is not None else job.get("region_mistake_rate"), region
        ),
        "evaluation_returns": summary["evaluation_returns"],
        "evaluation_episodes": summary.get("evaluation_episodes"),
        "teaching_returns": summary["teaching_returns"],
        "counts": {k: summary[k] for k in session.counts.as_dict()},
        "updates": session.agent.updates,
        "in_episode_updates": summary.get("in_episode_updates"),
        "session_seconds": summary["session_seconds"],
        "participant_tally": _tally(participant),
        "label_audit": {**audit.tally.as_dict(), "unaudited_decisions": auditor.misses},
        "informativeness": audit.report().as_dict(),
        "plan": plan.record(),
        "wall_seconds": round(time.perf_counter() - started, 1),
    }


CLOSED_LOOP_STYLES = ("population", "expert")
"""The ``session.participant`` styles: a participant drawn from the population, or the capacity check's expert."""


def participant_style(name: str, participant: int, population_seed: int, session_s: float | None) -> ParticipantStyle:
    """Participant ``participant``'s style: drawn from ``POPULATION`` with its own child of ``population_seed``
    (the same in each of its conditions), or ``EXPERT_STYLE``; tiring over the session's length."""
    if name == "expert":
        style = EXPERT_STYLE
    else:
        style = draw_style(np.random.default_rng(np.random.SeedSequence(population_seed, spawn_key=(participant,))))
    return replace(style, session_s=session_s or style.session_s)


def _inconsistency_record(inconsistency: str, rate: float | None, region) -> dict[str, Any]:
    """The outcome's record of where the participant erred more often (Sect. 3.2.2): mode, rate, region."""
    if inconsistency != "regional":
        return {"inconsistency": inconsistency, "region_mistake_rate": None, "region": None}
    described = {"name": region.name, "description": region.description, "feature": region.feature.__name__}
    described |= {"threshold": region.threshold, "above": region.above, "share": region.share}
    return {"inconsistency": inconsistency, "region_mistake_rate": rate, "region": described}


class TappingParticipant:
    """The app's tapping script (``session.TappingSettings``, style "tapping") on a live session without pygame.

    As the app's scripted participant does with the tapping style: while a decision runs it
    looks once per reaction time (minimum + Gamma(shape, scale) s of ``TappingSettings``), asks its
    rules (``session.ScriptedTeacher``) what to give and taps that one key at once; while no
    decision runs it looks again 0.2 s later. Its draws come from one generator in that order.
    """

    def __init__(self, settings: TappingSettings, oracle, actions, rng: np.random.Generator) -> None:
        self.settings = settings
        self.rng = rng
        self.teacher = ScriptedTeacher(settings, oracle, actions, rng)
        self._next_at = 0.0
        self.tally: Counter = Counter()

    def begin_session(self) -> None:
        self.teacher.begin_session()

    def drive(self, session: LiveSession, view) -> None:
        now = session.time
        if now < self._next_at:
            return
        if view is None:
            self._next_at = now + 0.2
            return
        s = self.settings
        self._next_at = now + s.minimum_reaction_s + float(self.rng.gamma(s.reaction_shape, s.reaction_scale))
        for value in self.teacher.feedback(view, now):
            self.tally[feedback_kind(value)[0]] += 1
            if isinstance(value, Hold):
                session.toggle_hold()  # a toggle, not a key action of the human-like participant's
            elif isinstance(value, Correction):  # a tapped correction key: pressed and released at once
                apply_key_actions((PressCorrection(value.action), ReleaseCorrection(value.action)), session)
            else:
                apply_key_actions((Tap(value),), session)


def task_region(task) -> Callable[[Any], bool] | None:
    """Whether a view's state is in the task's inconsistency region, as a test of the view; None: no region.

    Measured for every participant: for a regional one it is where it errs more often; for the others the
    same states are a control (their queries there should be no more frequent than elsewhere).
    """
    region = task.inconsistency_region
    if region is None:
        return None
    return lambda view: region.contains(view.env, view.observation)


class _Auditor:
    """The oracle's action at the state the next decision sees (a separate oracle, reset per episode).

    ``see`` is called before every frame's ``advance``; the audit asks for the action (and then
    whether the state is in the participant's region, ``region`` applied to the same view) while the
    decision of that frame is recorded (after the environment stepped). A frame runs at most one
    decision at 15 per second and 60 frames per second; a second decision in one frame is not
    audited (``misses``).
    """

    def __init__(self, oracle, region: Callable[[Any], bool] | None = None) -> None:
        self._oracle = EpisodeOracle(oracle)
        self._region = region
        self._action: int | None = None
        self._in_region: bool | None = None
        self._handed = False
        self._handed_region: bool | None = None
        self.misses = 0

    def see(self, view) -> None:
        self._handed = False
        self._action = None if view is None else self._oracle.action(view.env, view.observation, view.episode)
        self._in_region = None if view is None or self._region is None else bool(self._region(view))

    def action(self) -> int | None:
        """The oracle's action for the decision being recorded (None for a second decision in one frame)."""
        if self._handed:
            self.misses += 1
            self._handed_region = None
            return None
        self._handed = True
        self._handed_region = self._in_region
        return self._action

    def in_region(self) -> bool | None:
        """Whether the state of the decision ``action`` was last asked for is in the region (None: no region,
        or a decision not audited)."""
        return self._handed_region


def _tally(participant: HumanLikeParticipant | TappingParticipant | ClosedLoopParticipant) -> dict[str, Any]:
    """The participant's tally as JSON (its Counter of taps as a plain dict)."""
    tally = participant.tally
    if isinstance(participant, ClosedLoopParticipant):
        return tally_as_dict(tally)
    if isinstance(tally, Counter):
        return {str(k): v for k, v in tally.items()}
    return {f.name: _plain(getattr(tally, f.name)) for f in fields(tally)}


def _plain(value: Any) -> Any:
    return {str(k): v for k, v in value.items()} if isinstance(value, dict) else value


def jobs(args: argparse.Namespace, config: StudyConfig) -> list[dict[str, Any]]:
    """Every session of the run, in the participants' order."""
    rate = args.decision_rate if args.decision_rate is not None else config.decision_rate_hz
    if rate is None:
        rate = get_task(config.task).decision_rate_hz
    interval = config.update_interval_s if args.update_interval == "study" else _interval(args.update_interval)
    profile = args.profile or config.learner_profile
    minutes = args.minutes if args.minutes is not None else config.session_minutes
    conditions = getattr(args, "conditions", None)
    wanted = None if not conditions else {c.strip() for c in conditions.split(",") if c.strip()}
    out = []
    for participant in range(1, args.participants + 1):
        schedule = participant_schedule(config, participant - 1)
        for position, (condition, seed) in enumerate(zip(schedule.conditions, schedule.seeds, strict=True), start=1):
            if wanted is not None and condition not in wanted:
                continue
            out.append(
                {
                    "config": config,
                    "participant": participant,
                    "condition": condition,
                    "position": position,
                    "seed": seed,
                    "script_seed": participant - 1,
                    "rate": rate,
                    "interval": interval,
                    "profile": profile,
                    "minutes": minutes,
                    "style": args.participant_style,
                    "population_seed": getattr(args, "population_seed", 0),
                    "inconsistency": args.inconsistency,
                    "region_mistake_rate": args.region_mistake_rate if args.inconsistency == "regional" else None,
                }
            )
    return out


def _interval(text: str) -> float | None:
    if text.lower() == "none":
        return None
    value = float(text)
    if not value > 0:
        raise SystemExit(f"--update-interval: expected a number of seconds > 0, 'none' or 'study', got {text!r}")
    return value


def _fraction(text: str) -> float:
    """``--region-mistake-rate``: a number between 0 and 1."""
    try:
        value = float(text)
    except ValueError:
        value = float("nan")
    if not 0.0 <= value <= 1.0:
        raise argparse.ArgumentTypeError(f"expected a number between 0 and 1, got {text!r}")
    return value


def _write_new(path: Path, text: str) -> None:
    """Write ``text`` to a new file (never overwrites: a session already written is kept)."""
    with open(path, "x", encoding="utf-8") as handle:
        handle.write(text)


def report(out: Path, conditions: tuple[str, ...]) -> str:
    """Regenerate the table from every session file in ``out``."""
    outcomes = [json.loads(p.read_text()) for p in sorted((out / "sessions").glob("*.json"))]
    text = markdown(outcomes, conditions, title="Study-learning benchmark: what ten-minute sessions taught")
    (out / "study-learning.md").write_text(text, encoding="utf-8")
    _write_csv(out / "study-learning.csv", csv_rows(outcomes, conditions))
    measured = [o for o in outcomes if o.get("evaluation_episodes")]  # sessions stored with the evaluation's outcomes
    if measured:
        medians = study_medians.markdown(measured, conditions, title="Study-learning benchmark: medians and paired differences")
        (out / "study-learning-medians.md").write_text(medians, encoding="utf-8")
        _write_csv(out / "study-learning-medians.csv", study_medians.csv_rows(measured, conditions))
        text += "\n" + medians
    return text


def _write_csv(path: Path, rows: list[dict[str, Any]]) -> None:
    if rows:
        with open(path, "w", newline="", encoding="utf-8") as handle:
            writer = csv.DictWriter(handle, fieldnames=list(rows[0]))
            writer.writeheader()
            writer.writerows(rows)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--participants", type=int, default=5, help="scripted participants (default 5)")
    parser.add_argument("--out", type=Path, required=True, help="output folder (resumable)")
    parser.add_argument("--decision-rate", type=float, help="decisions per second (default: the study's)")
    parser.add_argument(
        "--update-interval",
        default="study",
        help="seconds between in-episode updates, 'none' (episode ends only) or 'study' (default: the study's)",
    )
    parser.add_argument("--profile", choices=sorted(LEARNER_PROFILES), help="learner profile (default: the study's)")
    parser.add_argument(
        "--participant-style",
        choices=("human_like", "tapping", *CLOSED_LOOP_STYLES),
        default="human_like",
        help="the scripted participant: human_like (session.HumanLikeParticipant, default), tapping (the app's "
        "earlier script, one tapped key per look), population (session.ClosedLoopParticipant, each participant's "
        "style drawn from session.participant.POPULATION) or expert (the capacity check: EXPERT_STYLE)",
    )
    parser.add_argument(
        "--population-seed", type=int, default=0, help="population: the seed the participants' styles are drawn from"
    )
    parser.add_argument(
        "--conditions", help="comma-separated conditions to run (default: the study's five), e.g. PL for the capacity check"
    )
    parser.add_argument(
        "--inconsistency",
        choices=("uniform", "regional"),
        default="uniform",
        help="uniform (default): the human-like participant errs alike everywhere; regional: at "
        "--region-mistake-rate in the task's inconsistency region (tasks.StateRegion), as usual elsewhere",
    )
    parser.add_argument(
        "--region-mistake-rate",
        type=_fraction,
        default=0.5,
        help="regional: the share of wrong feedback in the region (default 0.5)",
    )
    parser.add_argument("--minutes", type=float, help="session length (default: the study's)")
    parser.add_argument("--workers", type=int, default=1, help="sessions run at once (default 1)")
    parser.add_argument("--report-only", action="store_true", help="regenerate the table from the stored sessions")
    args = parser.parse_args()
    if args.participants < 1:
        parser.error(f"--participants: expected at least 1, got {args.participants}")
    if args.inconsistency == "regional" and args.participant_style != "human_like":
        parser.error(
            f"--inconsistency regional: expected --participant-style human_like, got {args.participant_style} "
            "(the population's participants are inconsistent in the region by their styles)"
        )
    config = default_config()
    unknown = [c for c in config.conditions if c not in CONDITIONS]
    if unknown:
        parser.error(f"the study's conditions {unknown} are not learner conditions")
    if args.conditions:
        asked = [c.strip() for c in args.conditions.split(",") if c.strip()]
        foreign = [c for c in asked if c not in config.conditions]
        if not asked or foreign:
            parser.error(f"--conditions: expected some of {', '.join(config.conditions)}, got {args.conditions!r}")
    sessions = args.out / "sessions"
    sessions.mkdir(parents=True, exist_ok=True)
    if not args.report_only:
        todo = [j for j in jobs(args, config) if not (sessions / f"{session_key(j['participant'], j['condition'])}.json").exists()]
        print(f"{len(todo)} sessions to run ({args.workers} at once)", flush=True)
        run_started = time.perf_counter()
        with ProcessPoolExecutor(max_workers=args.workers) as pool:
            for future in as_completed([pool.submit(run_session, job) for job in todo]):
                outcome = future.result()
                _write_new(sessions / f"{outcome['key']}.json", json.dumps(outcome, indent=1))
                mean = float(np.mean(outcome["evaluation_returns"])) if outcome["evaluation_returns"] else float("nan")
                print(
                    f"{outcome['key']}: return {mean:,.0f}, feedback "
                    f"{sum(outcome['counts'][k] for k in ('corrections', 'rewards', 'punishments'))}, "
                    f"{outcome['counts']['decisions']} decisions, {outcome['updates']} updates, "
                    f"{outcome['wall_seconds']} s",
                    flush=True,
                )
        if todo:
            print(f"{len(todo)} sessions in {time.perf_counter() - run_started:.0f} s of wall time", flush=True)
    print(report(args.out, config.conditions))


if __name__ == "__main__":
    main()
