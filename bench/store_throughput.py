"""Throughput of the study store with its durability setting, and the size of one participant's data.

Three measurements:

1. fast: append step records as fast as possible (commit per record, WAL with
   synchronous=NORMAL, the WAL fsynced by the store's worker thread every 0.5 s);
   records per second and the latency of one append (p50, p99, max) — what the
   frame loop pays.
2. paced: append at 60 records per second against absolute deadlines for
   ``--paced-seconds`` (default 600 = ten minutes; shorten it for a quick look),
   reporting the achieved rate and the worst lag behind schedule.
3. participant: one simulated participant of the paper's study — five ten-minute
   Skiing sessions at 10 decisions per second with 128-byte RAM observations
   (30 000 steps), episodes of 1 000 steps, and the 15 questionnaire forms —
   written with simulated time; the file size after closing.

Usage: ``python bench/store_throughput.py [--steps 36000] [--paced-seconds 600]
[--sync-interval 0.5 | none] [--skip-paced] [--dir /tmp]``.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

from data import EpisodeRecord, SessionRecord, StepRecord, StudyLedger, StudyStore, encode_observation
from questionnaires import builtin_instrument
from study_protocol import PhaseKind, default_config

RATE_HZ = 60.0
SKIING_RATE_HZ = 10.0
SESSION_SECONDS = 600.0
EPISODE_LENGTH = 1000
RAM_BYTES = 128


def make_step(session_id: int, index: int, rng: np.random.Generator, now: float, wall: float) -> StepRecord:
    """A realistic decision record: a RAM observation, uncertainties, feedback now and then."""
    draw = rng.random()
    feedback = {}
    if draw < 0.05:
        feedback = {"feedback_kind": "correction", "feedback_label": int(rng.integers(3))}
    elif draw < 0.08:
        feedback = {"feedback_kind": "reward", "feedback_label": 1}
    elif draw < 0.10:
        feedback = {"feedback_kind": "punishment", "feedback_label": -1}
    query = rng.random() < 0.1
    return StepRecord(
        session_id=session_id,
        step_index=index,
        episode_index=index // EPISODE_LENGTH,
        episode_step=index % EPISODE_LENGTH,
        monotonic_time=now,
        wall_time=wall,
        policy_action=int(rng.integers(3)),
        executed_action=int(rng.integers(3)),
        env_reward=-1.0,
        observation=encode_observation(rng.integers(0, 256, RAM_BYTES, dtype=np.uint8)),
        passive=bool(rng.random() < 0.2),
        epistemic_uncertainty=float(rng.random()),
        aleatoric_uncertainty=float(rng.random()),
        query=query,
        query_cause="both" if query else None,
        updated=index % 10 == 0,
        **feedback,
    )


def percentile(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(q * len(ordered)))]


def simulated_session(store: StudyStore) -> int:
    StudyLedger(store).add_simulated_participant("sim", exist_ok=True)
    return store.start_session(SessionRecord("sim", "simulated", "skiing", time.time(), condition="EAQPR"))


def bench_fast(directory: Path, n_steps: int, sync_interval: float | None) -> dict[str, float]:
    rng = np.random.default_rng(0)
    records = [make_step(0, i, rng, float(i), 1e9 + i) for i in range(n_steps)]
    with StudyStore.create(directory / "fast.sqlite", sync_interval_s=sync_interval) as store:
        session_id = simulated_session(store)
        records = [StepRecord(**{**{f: getattr(r, f) for f in r.__slots__}, "session_id": session_id}) for r in records]
        latencies = []
        start = time.perf_counter()
        for record in records:
            before = time.perf_counter()
            store.append_step(record)
            latencies.append(time.perf_counter() - before)
        elapsed = time.perf_counter() - start
    return {
        "steps": n_steps,
        "seconds": elapsed,
        "rate": n_steps / elapsed,
        "p50": statistics.median(latencies),
        "p99": percentile(latencies, 0.99),
        "max": max(latencies),
    }


def bench_paced(directory: Path, seconds: float, sync_interval: float | None) -> dict[str, float]:
    rng = np.random.default_rng(1)
    period = 1.0 / RATE_HZ
    n_steps = int(round(seconds * RATE_HZ))
    lags, latencies = [], []
    with StudyStore.create(directory / "paced.sqlite", sync_interval_s=sync_interval) as store:
        session_id = simulated_session(store)
        start = time.perf_counter()
        for index in range(n_steps):
            deadline = start + index * period
            pause = deadline - time.perf_counter()
            if pause > 0:
                time.sleep(pause)
            record = make_step(session_id, index, rng, time.monotonic(), time.time())
            before = time.perf_counter()
            store.append_step(record)
            done = time.perf_counter()
            latencies.append(done - before)
            lags.append(done - deadline)
        elapsed = time.perf_counter() - start
    over_frame = sum(latency > period for latency in latencies)
    return {
        "steps": n_steps,
        "seconds": elapsed,
        "rate": (n_steps - 1) / (elapsed - lags[-1]),
        "lag_p99": percentile(lags, 0.99),
        "max_lag": max(lags),
        "final_lag": lags[-1],
        "p99": percentile(latencies, 0.99),
        "max": max(latencies),
        "over_frame": over_frame,
    }


def bench_participant(directory: Path, sync_interval: float | None) -> dict[str, float]:
    """One participant of the paper's study, every phase, with simulated time (no sleeping)."""
    rng = np.random.default_rng(2)
    config = default_config()
    path = directory / "participant.sqlite"
    clock = iter(range(10**9, 2 * 10**9))
    counts = {"steps": 0, "episodes": 0, "forms": 0}
    with StudyStore.create(path, config, clock=lambda: float(next(clock)), sync_interval_s=sync_interval) as store:
        ledger = StudyLedger(store)
        ledger.add_participant("P001")
        while (phase := ledger.progress("P001").current) is not None:
            ledger.begin_phase("P001", phase.id)
            if phase.kind is PhaseKind.SESSION:
                session_id = ledger.start_phase_session("P001", phase.id)
                n_steps = int(SESSION_SECONDS * SKIING_RATE_HZ)
                for index in range(n_steps):
                    now = index / SKIING_RATE_HZ
                    store.append_step(make_step(session_id, index, rng, now, 1e9 + now))
                    if index % EPISODE_LENGTH == EPISODE_LENGTH - 1:
                        store.append_episode(
                            EpisodeRecord(session_id, index // EPISODE_LENGTH, -8000.0, EPISODE_LENGTH)
                        )
                        counts["episodes"] += 1
                counts["steps"] += n_steps
                store.end_session(session_id)
            elif phase.kind is PhaseKind.PRACTICE:
                store.end_session(ledger.start_phase_session("P001", phase.id))
            elif phase.kind is PhaseKind.QUESTIONNAIRE:
                instrument = builtin_instrument(phase.instrument)
                answers = {item.id: int(rng.choice(list(item.response.values))) for item in instrument.items}
                ledger.record_questionnaire("P001", instrument, answers, phase_id=phase.id)
                counts["forms"] += 1
            ledger.complete_phase("P001", phase.id)
    leftovers = [p for p in (Path(f"{path}-wal"), Path(f"{path}-shm")) if p.exists()]
    size = path.stat().st_size + sum(p.stat().st_size for p in leftovers)
    return {**counts, "bytes": size}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--steps",
        type=int,
        default=int(RATE_HZ * SESSION_SECONDS),
        help="records for the fast run (default: ten minutes at 60 Hz)",
    )
    parser.add_argument(
        "--paced-seconds",
        type=float,
        default=SESSION_SECONDS,
        help="length of the paced 60 Hz run in seconds (default 600)",
    )
    parser.add_argument("--skip-paced", action="store_true", help="skip the paced run")
    parser.add_argument(
        "--sync-interval", default="0.5", help="seconds between the worker's WAL fsyncs, or 'none' (default 0.5)"
    )
    parser.add_argument("--dir", default=None, help="where to put the scratch stores (default: a temp dir)")
    args = parser.parse_args()
    sync = None if args.sync_interval == "none" else float(args.sync_interval)

    with tempfile.TemporaryDirectory(dir=args.dir) as scratch:
        directory = Path(scratch)
        sync_text = "only at close" if sync is None else f"every {sync:g} s, at once for other records"
        print(f"durability: commit per record (WAL, synchronous=NORMAL), WAL fsync by a worker thread: {sync_text}")
        fast = bench_fast(directory, args.steps, sync)
        print(
            f"fast:        {fast['steps']} steps in {fast['seconds']:.2f} s -> {fast['rate']:,.0f} records/s; "
            f"append latency p50 {fast['p50'] * 1e6:.0f} us, p99 {fast['p99'] * 1e6:.0f} us, "
            f"max {fast['max'] * 1e3:.1f} ms"
        )
        if not args.skip_paced:
            paced = bench_paced(directory, args.paced_seconds, sync)
            behind = paced["final_lag"] > 1.0 / RATE_HZ
            print(
                f"paced:       60 Hz for {paced['seconds']:.1f} s: {paced['steps']} steps, achieved "
                f"{paced['rate']:.2f} records/s; lag behind schedule p99 {paced['lag_p99'] * 1e3:.1f} ms, "
                f"max {paced['max_lag'] * 1e3:.1f} ms (includes sleep overshoot); append p99 "
                f"{paced['p99'] * 1e6:.0f} us, max {paced['max'] * 1e3:.1f} ms, "
                f"{paced['over_frame']} appends longer than a 60 Hz frame; "
                f"fell behind: {'yes' if behind else 'no'}"
            )
        person = bench_participant(directory, sync)
        print(
            f"participant: {person['steps']} steps (5 x 10 min Skiing at 10 Hz, {RAM_BYTES}-byte RAM), "
            f"{person['episodes']} episodes, {person['forms']} forms -> {person['bytes'] / 1e6:.2f} MB "
            f"({person['bytes'] / person['steps']:.0f} bytes per step)"
        )


if __name__ == "__main__":
    main()
