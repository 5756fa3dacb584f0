"""Simulated-teacher runs in the study store: the same episode records as a person's sessions.

Each run becomes a session of the simulated participant ("sim"), kind
"simulated", with the task, the method as its condition, the seed, and the whole
``RunSpec`` in its settings; its episodes are ``EpisodeRecord`` rows (teaching
episodes, then the evaluation episodes flagged ``evaluation``). A run already in
the store (same run key) is not written again, so a resumed sweep fills in only
what is missing.
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from pathlib import Path

from data.ledger import StudyLedger
from data.records import EpisodeRecord, SessionRecord
from data.store import StudyStore
from experiments.run import RunResult

SIMULATED_PARTICIPANT = "sim"


def open_or_create_store(path: Path | str) -> StudyStore:
    """The store at ``path``, created (without a study configuration) if it does not exist."""
    path = Path(path)
    return StudyStore.open(path) if path.exists() else StudyStore.create(path)


def stored_run_keys(store: StudyStore) -> set[str]:
    """The run keys of the simulated sessions already in ``store``."""
    keys = set()
    for session in store.sessions():
        if session.kind == "simulated" and "run" in session.settings:
            keys.add(session.settings["run"])
    return keys


def episode_record(session_id: int, record: dict) -> EpisodeRecord:
    """A run's per-episode dict as the store's ``EpisodeRecord``."""
    return EpisodeRecord(
        session_id=session_id,
        episode_index=record["episode"],
        episode_return=float(record["return"]),
        length=record["steps"],
        corrections=record["corrections"],
        rewards=record["rewards"],
        punishments=record["punishments"],
        passive_rewards=record["passive_rewards"],
        queries_epistemic=record["queries_epistemic"],
        queries_aleatoric=record["queries_aleatoric"],
        queries_total=record["queries"],
        uncertain_ratio_epistemic=float(record["uncertain_epistemic_ratio"]),
        uncertain_ratio_aleatoric=float(record["uncertain_aleatoric_ratio"]),
        uncertain_ratio_any=float(record["uncertain_ratio"]),
        evaluation=not record["teaching"],
    )


def record_runs(store: StudyStore, results: Iterable[RunResult], *, wall_time: float) -> int:
    """Write every run not stored yet; returns how many were written."""
    StudyLedger(store).add_simulated_participant(SIMULATED_PARTICIPANT, exist_ok=True, wall_time=wall_time)
    done = stored_run_keys(store)
    written = 0
    for result in results:
        spec = result.spec
        if spec.key in done:
            continue
        settings = {"run": spec.key, "spec": json.loads(json.dumps(result.to_dict()["spec"]))}
        session_id = store.start_session(
            SessionRecord(
                SIMULATED_PARTICIPANT,
                "simulated",
                spec.task,
                wall_time,
                condition=spec.method,
                seed=spec.seed,
                settings=settings,
            )
        )
        for record in result.episodes:
            store.append_episode(episode_record(session_id, record))
        store.end_session(session_id, wall_time=wall_time)
        written += 1
    return written
