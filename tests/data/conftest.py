"""Fixtures of the data tests: a store on a fake clock and its ledger, known forms, step records, walking a plan.

The suite imports test modules with ``--import-mode=importlib``, so shared helpers
are handed out as fixtures rather than imported.
"""

import itertools

import pytest

from data import StepRecord, StudyLedger, StudyStore
from study_protocol import PhaseKind, default_config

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
    with StudyStore.create(store_path, default_config(), clock=FakeClock()) as opened:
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
def forms():
    return dict(FORMS)
