"""Fixtures of the data tests: a store on a fake clock and its ledger, known forms, step records, walking a plan.

The suite imports test modules with ``--import-mode=importlib``, so shared helpers
are handed out as fixtures rather than imported.

Faults are made with real files: a small tmpfs for a full disk and a read-only
folder (``mount`` needs root; skipped otherwise), ``chmod`` for a read-only file
as a user or ``chattr +i`` as root (root writes through permission bits).
"""

import itertools
import os
import shutil
import subprocess
import sys
from dataclasses import replace

import pytest

import data.store.connection
from data import StepRecord, StudyLedger, StudyStore
from study_protocol import NO_FORMS, PhaseKind, default_config

SUS_NEUTRAL = {f"q{i}": 3 for i in range(1, 11)}
SUS_BEST = {f"q{i}": (5 if i % 2 else 1) for i in range(1, 11)}
TLX_ANSWERS = {
    "mental_demand": 50,
    "physical_demand": 10,
    "temporal_demand": 30,
    "performance": 20,
    "effort": 40,
    "frustration": 60,
}
ACCEPTANCE_POSITIVE = {f"q{i}": (5 if i in (3, 6, 8) else 1) for i in range(1, 10)}
FORMS = {"sus": SUS_NEUTRAL, "tlx": TLX_ANSWERS, "acceptance": ACCEPTANCE_POSITIVE}


class FakeClock:
    """Wall time that advances one second per reading, from 1e9."""

    def __init__(self) -> None:
        self._ticks = itertools.count()

    def __call__(self) -> float:
        return 1e9 + next(self._ticks)


def step(session_id, index, *, episode=0, episode_step=None, **fields):
    """A step record with plausible defaults."""
    defaults = {"monotonic_time": float(index), "wall_time": 1e9 + index, "policy_action": 1, "executed_action": 1}
    defaults.update(fields)
    return StepRecord(
        session_id=session_id,
        step_index=index,
        episode_index=episode,
        episode_step=index if episode_step is None else episode_step,
        **defaults,
    )


def walk(ledger, participant_id, until=None, forms=FORMS):
    """Complete phases of the participant's plan in order, up to (not including) phase id ``until``.

    Sessions get no steps here; questionnaires get ``forms[instrument]``.
    """
    while True:
        phase = ledger.progress(participant_id).current
        if phase is None or phase.id == until:
            return phase
        ledger.begin_phase(participant_id, phase.id)
        if phase.kind in (PhaseKind.SESSION, PhaseKind.PRACTICE):
            ledger.store.end_session(ledger.start_phase_session(participant_id, phase.id))
        if phase.kind is PhaseKind.QUESTIONNAIRE:
            ledger.record_questionnaire(participant_id, phase.instrument, forms[phase.instrument], phase_id=phase.id)
        ledger.complete_phase(participant_id, phase.id)


@pytest.fixture
def store_path(tmp_path):
    return tmp_path / "study.sqlite"


@pytest.fixture
def store(store_path):
    with StudyStore.create(store_path, replace(default_config(), forms=NO_FORMS), clock=FakeClock()) as opened:
        yield opened


@pytest.fixture
def ledger(store):
    return StudyLedger(store)


@pytest.fixture
def make_step():
    return step


@pytest.fixture
def walk_plan():
    return walk


@pytest.fixture
def begin_at(ledger):
    """``begin_at(phase_id)``: P001 registered, its plan walked up to phase ``phase_id`` and that phase begun; the phase."""

    def begin(phase_id):
        ledger.add_participant("P001")
        phase = walk(ledger, "P001", until=phase_id)
        ledger.begin_phase("P001", phase.id)
        return phase

    return begin


@pytest.fixture
def forms():
    return dict(FORMS)


def start_python(script, path):
    """A child Python running ``script`` with ``path`` as its argument (one torch thread); its stdio are text pipes."""
    return subprocess.Popen(
        [sys.executable, "-c", script, str(path)],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "OMP_NUM_THREADS": "1"},
    )


@pytest.fixture
def python_child():
    """``python_child(script, path)``: a second process on a store (``start_python``)."""
    return start_python


def _run(*command):
    return shutil.which(command[0]) is not None and subprocess.run(command, capture_output=True).returncode == 0


@pytest.fixture
def small_disk(tmp_path):
    """``mount(size_kb)``: a folder on a real file system of that size (tmpfs; skipped without root), unmounted after."""
    mounted = []

    def mount(size_kb):
        folder = tmp_path / f"disk-{len(mounted)}"
        folder.mkdir()
        if os.geteuid() != 0 or not _run("mount", "-t", "tmpfs", "-o", f"size={size_kb}k", "tmpfs", str(folder)):
            pytest.skip("mounting a small tmpfs needs root and the mount tool")
        mounted.append(folder)
        return folder

    yield mount
    for folder in mounted:
        if not _run("umount", str(folder)):
            _run("umount", "-l", str(folder))


@pytest.fixture
def read_only_file(monkeypatch):
    """``make(path)``: the file becomes read-only for real (chmod as a user, chattr +i as root); how, as a word.

    Where neither works (root without chattr), SQLite is made to open the store read-only (its ``mode=ro``).
    """
    undo = []

    def make(path):
        if os.geteuid() != 0:
            path.chmod(0o444)
            undo.append(lambda: path.chmod(0o644))
            return "chmod"
        if _run("chattr", "+i", str(path)):
            undo.append(lambda: _run("chattr", "-i", str(path)))
            return "chattr"
        real_connect = data.store.connection._connect
        monkeypatch.setattr(data.store.connection, "_connect", lambda p, mode, **kw: real_connect(p, "ro", **kw))
        return "mode=ro"

    yield make
    for step_back in reversed(undo):
        step_back()


class Immutable:
    """Files made immutable (chattr +i; root only): every write is refused, also through open descriptors."""

    def __init__(self) -> None:
        self.paths = []

    def __call__(self, path):
        if os.geteuid() != 0 or not _run("chattr", "+i", str(path)):
            pytest.skip("chattr +i needs root and a file system with the immutable flag")
        self.paths.append(path)

    def undo(self):
        while self.paths:
            _run("chattr", "-i", str(self.paths.pop()))


@pytest.fixture
def immutable():
    """``immutable(path)`` makes a file refuse writes; ``immutable.undo()`` (and the end of the test) lifts it."""
    files = Immutable()
    yield files
    files.undo()
