"""Simulated-teacher runs in the study store: the same episode records as a person's sessions.

Each run becomes a session of the simulated participant ("sim"), kind
"simulated", with the task, the method as its condition, the seed, and the whole
``RunSpec`` in its settings; its episodes are ``EpisodeRecord`` rows (teaching
episodes, then the evaluation episodes flagged ``evaluation``). A run already in
the store (same run key) is not written again, so a resumed sweep fills in only
what is missing.

``record_runs`` writes the episode rows of finished runs (``session.EpisodeLog``);
``run_into_store`` runs a spec with ``session.StoreRecorder`` instead, so the run
keeps every step, as a person's session does (``icreate simulate --store-steps``),
with the oracle's audit of each step beside it (``StudyStore.step_audits``: the
oracle's action, whether the teacher's label was right, whether the state was in
the teacher's region) and its ``session.InformativenessReport`` as an
``informativeness`` event of the session (``stored_informativeness`` reads it back).
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from pathlib import Path

from common.vocabulary import EPISODE_COUNT_FIELDS, EpisodeCounts, SessionKind
from data.ledger import StudyLedger
from data.records import EpisodeRecord, SessionRecord
from data.store import StudyStore
from experiments.run import INFORMATIVENESS_EVENT, RunResult, RunSpec, run_learning
from session import InformativenessReport, StoreRecorder, WallTime

SIMULATED_PARTICIPANT = "sim"


def open_or_create_store(path: Path | str) -> StudyStore:
    """The store at ``path``, created (without a study configuration) if it does not exist."""
    path = Path(path)
    return StudyStore.open(path) if path.exists() else StudyStore.create(path)


def stored_run_keys(store: StudyStore) -> set[str]:
    """The run keys of the simulated sessions already in ``store``."""
    keys = set()
    for session in store.sessions():
        if session.kind == SessionKind.SIMULATED and "run" in session.settings:
            keys.add(session.settings["run"])
    return keys


def episode_record(session_id: int, record: dict) -> EpisodeRecord:
    """A run's per-episode row (``session.EpisodeLog``) as the store's ``EpisodeRecord``."""
    counts = EpisodeCounts(**{name: record[name] for name in EPISODE_COUNT_FIELDS})
    return EpisodeRecord.from_counts(
        session_id, record["episode"], record["return"], counts, evaluation=not record["teaching"]
    )


def _simulated_session(spec: RunSpec, settings: dict, wall_time: float) -> SessionRecord:
    return SessionRecord(
        SIMULATED_PARTICIPANT,
        SessionKind.SIMULATED,
        spec.task,
        wall_time,
        condition=spec.method,
        seed=spec.seed,
        settings=settings,
    )


def _run_settings(spec: RunSpec) -> dict:
    spec_dict = RunResult(spec, ()).to_dict()["spec"]
    return {"run": spec.key, "spec": json.loads(json.dumps(spec_dict))}


def run_into_store(
    store: StudyStore, spec: RunSpec, *, wall_time: WallTime, store_observations: bool = True
) -> int | None:
    """Run ``spec`` with every step kept in ``store``, as a person's session is; its session id.

    The session's steps, episodes (summarised from the stored steps) and evaluation
    episodes are the records a person's teaching session has; the steps' audits and the
    ``informativeness`` event are the simulated run's own. A run already stored (same
    run key) is not run again (None).
    """
    StudyLedger(store).add_simulated_participant(SIMULATED_PARTICIPANT, exist_ok=True, wall_time=wall_time())
    if spec.key in stored_run_keys(store):
        return None
    session_id = store.start_session(_simulated_session(spec, _run_settings(spec), wall_time()))

    def recorder(_agent) -> StoreRecorder:
        return StoreRecorder(store, session_id, SIMULATED_PARTICIPANT, wall_time, store_observations=store_observations)

    run_learning(spec, recorder=recorder)
    return session_id


def stored_informativeness(store: StudyStore, session_id: int) -> InformativenessReport | None:
    """The informativeness report of a run stored by ``run_into_store`` (None for a session without one)."""
    events = [e for e in store.events(kind=INFORMATIVENESS_EVENT) if e.session_id == session_id]
    return InformativenessReport.from_dict(events[-1].payload) if events else None


def record_runs(store: StudyStore, results: Iterable[RunResult], *, wall_time: float) -> int:
    """Write every run not stored yet; returns how many were written."""
    StudyLedger(store).add_simulated_participant(SIMULATED_PARTICIPANT, exist_ok=True, wall_time=wall_time)
    done = stored_run_keys(store)
    written = 0
    for result in results:
        spec = result.spec
        if spec.key in done:
            continue
        session_id = store.start_session(_simulated_session(spec, _run_settings(spec), wall_time))
        for record in result.episodes:
            store.append_episode(episode_record(session_id, record))
        store.end_session(session_id, wall_time=wall_time)
        written += 1
    return written
