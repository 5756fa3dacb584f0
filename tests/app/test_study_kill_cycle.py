"""SIGKILL at random moments of every phase of the real app, each followed by a resume, on one store (``-m slow``).

A seeded plan spreads 24 SIGKILLs over consent, instructions, practice, the
teaching sessions, their final evaluations, the forms and the breaks of a short
study (15 s of practice, 30 s sessions, the app's wall clock at 6x speed). The
app runs headless in a subprocess with the scripted participant and is started
again with ``--resume`` after every kill. Where it is comes from the store,
read while it runs (the phases, sessions and steps tables, through a read-only
connection); when a form's submit has returned, a tracer wrapped around the
app's submit (``StudyFlow._record_result``) prints it.

After every kill: SQLite's integrity check passes; the session that was running
has contiguous steps, at least as many as were seen before the kill, the last
one within 1 s (wall clock) of the kill unless no decision was due then (before
its first step, between episodes, after its time was up); every form whose
submit had returned is stored; no phase attempt holds two forms and no phase was
answered twice. At the end a last resume completes the protocol: five teaching
sessions (one completed per session phase) and their fifteen forms.
"""

from __future__ import annotations

import os
import signal
import sqlite3
import subprocess
import sys
import textwrap
import threading
import time
import urllib.parse
from collections import Counter
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pytest

from data import StudyLedger, StudyStore
from study_protocol import Phase, PhaseKind, find_phase, load_config, participant_schedule, phase_plan

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[2]
CONFIG = '[study]\ntask = "skiing"\npractice_minutes = 0.25\nsession_minutes = 0.5\nbreak_minutes = 0.5\n'
TIME_SCALE = 6.0
"""App seconds per real second: a 30 s session takes 5 s, a screen the script reads for 1.5 s takes 0.25 s."""
KINDS = ("consent", "instructions", "practice", "teaching", "evaluation", "form", "break")
KILLS = {"consent": 2, "instructions": 2, "practice": 2, "teaching": 5, "evaluation": 4, "form": 6, "break": 3}
"""Kills planned per kind (24): the phases are drawn at random (with repeats), the moments too."""
MAX_LOSS_S = 1.0
POLL_S = 0.015
PARTICIPANT = "P001"

TRACED_APP = textwrap.dedent("""
    import sys

    from app import study
    from app.scenes.questionnaire import QuestionnaireScene

    record_result = study.StudyFlow._record_result


    def traced(flow, scene):  # prints once a form's submit (the form with its phase's completion) has returned
        phase = flow.phase
        record_result(flow, scene)
        if isinstance(scene, QuestionnaireScene) and phase is not None and flow.phase is None:
            print("submitted", phase.id, flush=True)


    study.StudyFlow._record_result = traced
    from app.cli import main

    sys.exit(main(sys.argv[1:]))
""")


@dataclass(frozen=True)
class KillAt:
    """Where and when to kill."""

    index: int
    """Position of the phase in the participant's plan."""
    phase: Phase
    kind: str
    moment: float
    """Practice and teaching: seconds of session time; the others: real seconds after the phase (the evaluation) began."""


def kill_plan(plan: tuple[Phase, ...], rng: np.random.Generator) -> list[KillAt]:
    """``KILLS`` kills at random phases of each kind and random moments, in the order of the plan."""
    of_kind: dict[str, list[int]] = {kind: [] for kind in KINDS}
    for index, phase in enumerate(plan):
        if phase.kind is PhaseKind.SESSION:
            of_kind["teaching"].append(index)
            of_kind["evaluation"].append(index)
        elif phase.kind is PhaseKind.QUESTIONNAIRE:
            of_kind["form"].append(index)
        elif str(phase.kind) in of_kind:
            of_kind[str(phase.kind)].append(index)
    kills = []
    for kind, count in KILLS.items():
        for index in rng.choice(of_kind[kind], size=count, replace=True):
            phase = plan[int(index)]
            if kind in ("practice", "teaching"):
                moment = float(rng.uniform(0.0, 60.0 * phase.minutes))
            elif kind in ("evaluation", "form"):
                moment = float(rng.uniform(0.0, 2.5))
            else:  # a screen the script reads for 1.5 s of app time: 0.25 s here
                moment = float(rng.uniform(0.0, 0.12))
            kills.append(KillAt(int(index), phase, kind, moment))
    return sorted(kills, key=lambda k: (k.index, KINDS.index(k.kind), k.moment))


@dataclass(frozen=True)
class Seen:
    """Where the app is, read from the store while it runs."""

    phase_id: str | None = None
    attempt: int | None = None
    completed: bool = False
    session_id: int | None = None
    session_running: bool = False
    steps: int = 0
    last_step_time: float = -1.0
    """Session time of the last stored step."""
    episode_closed: bool = False
    """The last step's episode has been stored (the session is between episodes or past its time)."""
    evaluating: str | None = None
    """The session phase whose final evaluation has started and is neither stored nor abandoned (it runs on
    after the session closed, during the forms)."""


def evaluating_phase(connection: sqlite3.Connection) -> str | None:
    """The phase of the latest session whose evaluation started and has no end nor abandonment recorded."""
    rows = connection.execute(
        "SELECT s.phase_id FROM events e JOIN sessions s USING (session_id) WHERE e.kind = 'evaluation_started' "
        "AND s.participant_id = ? AND NOT EXISTS (SELECT 1 FROM events x WHERE x.session_id = e.session_id "
        "AND x.kind IN ('evaluation_end', 'evaluation_abandoned')) ORDER BY e.event_id DESC LIMIT 1",
        (PARTICIPANT,),
    ).fetchall()
    return rows[0][0] if rows else None


def look(connection: sqlite3.Connection) -> Seen:
    """The participant's latest phase attempt and its session's steps, and an evaluation under way, as stored now."""
    try:
        return replace(_look(connection), evaluating=evaluating_phase(connection))
    except sqlite3.DatabaseError:  # the store is being created
        return Seen()


def _look(connection: sqlite3.Connection) -> Seen:
    """The latest phase attempt and its session's steps (a store being created raises ``sqlite3.DatabaseError``)."""
    rows = connection.execute(
        "SELECT phase_id, attempt, status FROM phases WHERE participant_id = ? ORDER BY rowid DESC LIMIT 1",
        (PARTICIPANT,),
    ).fetchall()
    if not rows:
        return Seen()
    phase_id, attempt, status = rows[0]
    seen = Seen(phase_id, attempt, status == "completed")
    rows = connection.execute(
        "SELECT session_id, status FROM sessions WHERE phase_id = ? AND attempt = ? ORDER BY session_id DESC",
        (phase_id, attempt),
    ).fetchall()
    if not rows:
        return seen
    session_id, session_status = rows[0]
    count, last_index, last_time = connection.execute(
        "SELECT count(*), max(step_index), max(monotonic_time) FROM steps WHERE session_id = ?", (session_id,)
    ).fetchall()[0]
    closed = last_index is not None and bool(
        connection.execute(
            "SELECT 1 FROM episodes WHERE session_id = ? AND evaluation = 0 AND episode_index = "
            "(SELECT episode_index FROM steps WHERE session_id = ? AND step_index = ?)",
            (session_id, session_id, last_index),
        ).fetchall()
    )
    return Seen(
        phase_id, attempt, seen.completed, session_id, session_status == "running", count, last_time or -1.0, closed
    )


def time_up(seen: Seen, phase: Phase) -> bool:
    """The session's time is up: its final update and evaluation run (or have run)."""
    return seen.episode_closed and seen.last_step_time >= 60.0 * phase.minutes - 1.0


def landed(seen: Seen, plan: tuple[Phase, ...]) -> str:
    """The kind of moment a kill landed in, from what the store holds after it."""
    if seen.phase_id is None:
        return "registration"
    if seen.evaluating is not None:  # the evaluation runs on after its session, during the forms
        return "evaluation"
    phase = find_phase(plan, seen.phase_id)
    if seen.completed:
        return f"after {phase.kind}"
    if phase.kind is PhaseKind.SESSION:
        return "evaluation" if seen.session_running and time_up(seen, phase) else "teaching"
    return "form" if phase.kind is PhaseKind.QUESTIONNAIRE else str(phase.kind)


class App:
    """The real app in a subprocess; the lines its tracer prints, with the time each arrived."""

    def __init__(self, store: Path, config: Path, run: int, log: Path) -> None:
        who = ["--config", str(config), "--participant", PARTICIPANT] if run == 0 else ["--resume", PARTICIPANT]
        command = [sys.executable, "-c", TRACED_APP, "study", "--store", str(store), *who, "--headless", "--script"]
        command += ["--script-seed", str(run), "--clock", "wall", "--time-scale", str(TIME_SCALE)]
        command += ["--evaluation-episodes", "1", "--evaluation-max-steps", "1000"]
        env = {**os.environ, "SDL_VIDEODRIVER": "dummy", "SDL_AUDIODRIVER": "dummy", "OMP_NUM_THREADS": "1"}
        env["PYTHONPATH"] = os.pathsep.join(filter(None, (str(ROOT), env.get("PYTHONPATH"))))
        self.log = log
        self._stderr = log.open("wb")
        self.process = subprocess.Popen(
            command, cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=self._stderr, text=True
        )
        self.lines: list[tuple[float, str]] = []
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self) -> None:
        for line in self.process.stdout:
            self.lines.append((time.time(), line.strip()))

    def submitted_before(self, moment: float) -> set[str]:
        """Phases whose form's submit had returned (and been printed) before ``moment``."""
        return {line.split()[1] for at, line in self.lines if at < moment and line.startswith("submitted ")}

    def wait(self, timeout: float) -> int:
        try:
            status = self.process.wait(timeout)
        finally:
            if self.process.poll() is None:
                self.process.kill()
                self.process.wait()
            self._reader.join(10)
            self._stderr.close()
        return status

    def why(self) -> str:
        return f"app stderr ({self.log}):\n{self.log.read_text(errors='replace')[-3000:]}"


def kill_at(
    app: App, connection: sqlite3.Connection, plan: tuple[Phase, ...], target: KillAt, deadline: float
) -> tuple[float, Seen]:
    """Wait for ``target`` (or kill at once if the app went past it), SIGKILL the app; the kill time, the last look.

    Only phase attempts this run began count: until the app has begun one (the interrupted phase again, or the
    next), the store shows the previous run's.
    """
    phase = target.phase
    before = look(connection)
    reached_at: float | None = None
    delay = 0.0
    while True:
        assert app.process.poll() is None, (
            f"the app ended (status {app.process.returncode}) before the kill\n{app.why()}"
        )
        assert time.monotonic() < deadline, f"{target} was not reached in time\n{app.why()}"
        seen = look(connection)
        this_run = seen.phase_id is not None and (seen.phase_id, seen.attempt) != (before.phase_id, before.attempt)
        if reached_at is None and this_run:
            position = next(i for i, p in enumerate(plan) if p.id == seen.phase_id)
            here = position == target.index and not seen.completed
            if target.kind == "evaluation" and seen.evaluating == phase.id:
                reached_at, delay = time.monotonic(), target.moment  # its session closed; the evaluation plays on
            elif position > target.index or (position == target.index and seen.completed):
                reached_at = time.monotonic()  # went past it: kill now, wherever that is
            elif here and target.kind in ("practice", "teaching"):
                ended = seen.session_id is not None and not seen.session_running
                if ended or (seen.session_running and seen.last_step_time >= target.moment):
                    reached_at = time.monotonic()
            elif here and target.kind == "evaluation":
                if seen.session_id is not None and time_up(seen, phase) and seen.session_running:
                    reached_at, delay = time.monotonic(), target.moment  # the last update, before the evaluation
            elif here:
                reached_at, delay = time.monotonic(), target.moment
        if reached_at is not None and time.monotonic() - reached_at >= delay:
            killed_at = time.time()
            app.process.send_signal(signal.SIGKILL)
            return killed_at, seen
        time.sleep(POLL_S)


def check_store(store: Path, submitted: set[str]) -> None:
    """Integrity, one form per phase (every submitted one among them), no session left running twice."""
    with StudyStore.open(store, read_only=True) as reader:
        connection = reader.connection
        assert connection.execute("PRAGMA integrity_check").fetchall() == [("ok",)]
        forms = connection.execute(
            "SELECT phase_id, attempt FROM forms WHERE participant_id = ? ORDER BY form_id", (PARTICIPANT,)
        ).fetchall()
        assert len(set(forms)) == len(forms), f"two forms for one phase attempt: {forms}"
        per_phase = Counter(phase_id for phase_id, _ in forms)
        assert max(per_phase.values(), default=1) == 1, f"a form was answered twice: {per_phase}"
        missing = submitted - set(per_phase)
        assert not missing, f"forms submitted before the kill are not stored: {sorted(missing)}"
        for phase_id, _ in forms:  # a stored form is stored with its phase's completion
            done = connection.execute(
                "SELECT count(*) FROM phases WHERE participant_id = ? AND phase_id = ? AND status = 'completed'",
                (PARTICIPANT, phase_id),
            ).fetchone()[0]
            assert done == 1, f"form of {phase_id} stored without its phase's completion"


def check_steps(store: Path, seen: Seen, killed_at: float) -> float | None:
    """The running session lost nothing stored and at most the last second; the seconds between its last step and the kill."""
    with StudyStore.open(store, read_only=True) as reader:
        running = [s for s in reader.sessions(PARTICIPANT) if s.status == "running"]
        assert len(running) <= 1, f"several sessions running: {running}"
        if not running:
            return None
        session = running[0]
        steps = reader.steps(session.session_id)
        assert [s.step_index for s in steps] == list(range(len(steps))), "a gap in the steps"
        if seen.session_id == session.session_id:
            assert len(steps) >= seen.steps, f"steps seen before the kill are gone: {len(steps)} < {seen.steps}"
        if not steps:
            return None
        last = steps[-1]
        closed = {e.episode_index for e in reader.episodes(session.session_id) if not e.evaluation}
        if last.episode_index in closed:
            return None  # between episodes or past its time: no decision was due
        gap = killed_at - last.wall_time
        assert gap <= MAX_LOSS_S, f"the last stored step is {gap:.2f} s older than the kill (session {session})"
        return gap


def stored_forms(store: Path) -> set[str]:
    """The phases whose form is stored."""
    with StudyStore.open(store, read_only=True) as reader:
        rows = reader.connection.execute("SELECT phase_id FROM forms WHERE participant_id = ?", (PARTICIPANT,))
        return {phase_id for (phase_id,) in rows}


def test_random_kills_in_every_phase_lose_nothing_and_the_protocol_completes(tmp_path):
    config = tmp_path / "study.toml"
    config.write_text(CONFIG, encoding="utf-8")
    store = tmp_path / "study.sqlite"
    study = load_config(config)
    plan = phase_plan(study, participant_schedule(study, 0))  # what the first participant gets
    kills = kill_plan(plan, np.random.default_rng(20240613))
    assert len(kills) >= 20
    started = time.monotonic()
    connection: sqlite3.Connection | None = None
    log: list[tuple[KillAt, str, float | None]] = []
    for run, target in enumerate(kills):
        app = App(store, config, run, tmp_path / f"run-{run}.log")
        try:
            while connection is None:
                assert app.process.poll() is None, app.why()
                if store.exists():
                    connection = sqlite3.connect(f"file:{urllib.parse.quote(str(store))}?mode=ro", uri=True)
                else:
                    time.sleep(POLL_S)
            killed_at, seen = kill_at(app, connection, plan, target, time.monotonic() + 180)
        finally:
            status = app.wait(30)
        assert status == -signal.SIGKILL, app.why()
        if run == 0:
            with StudyStore.open(store, read_only=True) as reader:
                assert StudyLedger(reader).plan(PARTICIPANT) == plan
        check_store(store, app.submitted_before(killed_at))
        gap = check_steps(store, seen, killed_at)
        log.append((target, landed(look(connection), plan), gap))
    connection.close()

    before = stored_forms(store)
    app = App(store, config, len(kills), tmp_path / "final.log")
    assert app.wait(600) == 0, app.why()
    questionnaires = {p.id for p in plan if p.kind is PhaseKind.QUESTIONNAIRE}
    assert app.submitted_before(time.time()) == questionnaires - before  # the tracer saw every submit of the run
    check_store(store, questionnaires)
    with StudyStore.open(store, read_only=True) as reader:
        assert reader.connection.execute("PRAGMA integrity_check").fetchall() == [("ok",)]
        assert StudyLedger(reader).progress(PARTICIPANT).current is None
        assert reader.participant(PARTICIPANT).status == "finished"
        sessions = reader.sessions(PARTICIPANT)
        assert all(s.status in ("completed", "interrupted") for s in sessions)
        completed = Counter(s.phase_id for s in sessions if s.kind == "teaching" and s.status == "completed")
        session_phases = [p.id for p in plan if p.kind is PhaseKind.SESSION]
        assert completed == Counter(session_phases), f"expected one completed session per phase, got {completed}"
        assert len({a.form_id for a in reader.answers(PARTICIPANT)}) == len(questionnaires) == 15
        interrupted = {s.session_id for s in sessions if s.status == "interrupted"}
        assert interrupted <= {e.session_id for e in reader.events(kind="session_interrupted")}
        # the store says what became of every final evaluation: stored once, or abandoned once
        evaluated = [e.session_id for e in reader.events(kind="evaluation_started")]
        settled = [e.session_id for kind in ("evaluation_end", "evaluation_abandoned") for e in reader.events(kind=kind)]
        assert sorted(evaluated) == sorted(settled) and len(set(settled)) == len(settled)
        for session in sessions:
            stored = [e for e in reader.episodes(session.session_id) if e.evaluation]
            ended = session.session_id in {e.session_id for e in reader.events(kind="evaluation_end")}
            assert len(stored) == (1 if ended else 0), f"session {session.session_id}: {len(stored)} evaluation episodes"

    where = Counter(kind for _, kind, _ in log)
    gaps = [gap for _, _, gap in log if gap is not None]
    lines = [f"  {t.kind:>12} {t.phase.id:<32} at {t.moment:6.2f} -> {kind}" for t, kind, _ in log]
    print(
        f"\n{len(log)} kills in {time.monotonic() - started:.0f} s, landed in {dict(where)}; the last step was "
        f"{1e3 * np.median(gaps):.0f} ms (median), {1e3 * max(gaps):.0f} ms (max) before the kill in the {len(gaps)} "
        "kills while deciding\n" + "\n".join(lines)
    )
    assert set(KINDS) <= set(where), f"no kill landed in {set(KINDS) - set(where)}"
