"""Fan runs out over seeds and rows: local worker processes by default, a Ray cluster on request.

Every finished run is written to ``<out>/runs/<key>.json.gz`` (gzip-compressed JSON,
atomically, via a temporary file and a rename; a plain ``.json`` of an earlier version
is read too) as soon as it ends, so an interrupted sweep resumes
where it stopped: runs whose file exists are read back, not rerun. A stored run with other
settings under the same key is refused, never replaced (``other_settings_error``). Each run is
deterministic given its ``RunSpec``, so results are identical whichever backend
(or how many workers) ran them.
"""

from __future__ import annotations

import gzip
import json
import os
import tempfile
import threading
import time
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import asdict
from multiprocessing import get_context
from pathlib import Path

from tqdm import tqdm

from experiments.run import RunResult, RunSpec, run_learning


def _run_in_worker(spec: RunSpec) -> dict:
    import torch

    torch.set_num_threads(1)
    return run_learning(spec).to_dict()


def result_path(out_dir: Path, spec: RunSpec) -> Path:
    """Where the result of ``spec`` is kept."""
    return Path(out_dir) / "runs" / f"{spec.key}.json.gz"


def _save(out_dir: Path, result: dict, spec: RunSpec) -> None:
    path = result_path(out_dir, spec)
    path.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.NamedTemporaryFile("wb", dir=path.parent, suffix=".tmp", delete=False) as handle:
        # mtime 0: the same result gives the same bytes, so a rerun does not show as a change
        with gzip.GzipFile(filename="", fileobj=handle, mode="wb", mtime=0) as packed:
            packed.write(json.dumps(result).encode())
        handle.flush()
        os.fsync(handle.fileno())
    os.replace(handle.name, path)


def read_result(path: Path) -> RunResult:
    """A stored run (``.json.gz``, or plain ``.json`` of an earlier version)."""
    raw = gzip.decompress(path.read_bytes()) if path.suffix == ".gz" else path.read_bytes()
    return RunResult.from_dict(json.loads(raw))


def stored_run(out_dir: Path, spec: RunSpec) -> tuple[Path, RunResult] | None:
    """The run stored under ``spec``'s key, whatever its settings, with its file; None if there is none."""
    path = result_path(out_dir, spec)
    if not path.exists():
        path = path.with_suffix("")  # <key>.json, written before results were compressed
        if not path.exists():
            return None
    return path, read_result(path)


def load_finished(out_dir: Path, spec: RunSpec) -> RunResult | None:
    """The stored result of ``spec``, or None if it has not finished (or was for another spec)."""
    found = stored_run(out_dir, spec)
    return found[1] if found is not None and found[1].spec == spec else None


def spec_differences(stored: RunSpec, wanted: RunSpec) -> list[str]:
    """'field: stored -> wanted' for every setting in which two runs differ (``teacher.*`` one by one)."""
    old, new = asdict(stored), asdict(wanted)
    changes = []
    for name in old:
        if name == "teacher":
            changes += [
                f"teacher.{k}: {old[name][k]!r} -> {new[name][k]!r}" for k in old[name] if old[name][k] != new[name][k]
            ]
        elif old[name] != new[name]:
            changes.append(f"{name}: {old[name]!r} -> {new[name]!r}")
    return changes


def other_settings_error(path: Path, stored: RunSpec, spec: RunSpec) -> ValueError:
    """The refusal of a sweep whose run ``spec`` is stored at ``path`` with other settings.

    The sweep would otherwise rerun it and replace the stored run: a results folder holds one setting
    of each run, and a run with other settings (episodes, teacher, profile) belongs in another folder.
    """
    changes = "; ".join(spec_differences(stored, spec)) or "the stored spec does not match"
    return ValueError(
        f"{path} holds run {spec.key} with other settings ({changes}); nothing was run or replaced. "
        "Use another output folder (--out) for these settings, or move the stored runs away."
    )


def run_sweep(
    specs: Sequence[RunSpec],
    out_dir: Path | str,
    *,
    workers: int | None = None,
    ray_address: str | None = None,
    progress: bool = True,
) -> list[RunResult]:
    """Run every spec not finished yet; returns the results in the order of ``specs``.

    Local workers are spawned processes: a script that calls this must guard its
    entry point with ``if __name__ == "__main__":``.
    """
    out_dir = Path(out_dir)
    keys = [s.key for s in specs]
    if len(set(keys)) != len(keys):
        raise ValueError("every run of a sweep needs a distinct key (label and seed)")
    results: dict[str, RunResult] = {}
    todo = []
    for spec in specs:  # every stored run is read once, and all before anything runs
        found = stored_run(out_dir, spec)
        if found is None:
            todo.append(spec)
        elif found[1].spec != spec:
            raise other_settings_error(found[0], found[1].spec, spec)
        else:
            results[spec.key] = found[1]
    bar = tqdm(total=len(specs), initial=len(results), disable=not progress, desc="runs", unit="run")
    try:
        if todo and ray_address is not None:
            _run_on_ray(todo, out_dir, ray_address, results, bar)
        elif todo and (workers or os.cpu_count() or 1) > 1 and len(todo) > 1:
            _run_locally(todo, out_dir, workers or os.cpu_count() or 1, results, bar)
        else:
            for spec in todo:
                data = _run_in_worker(spec)
                _save(out_dir, data, spec)
                results[spec.key] = RunResult.from_dict(data)
                bar.update()
    finally:
        bar.close()
    return [results[s.key] for s in specs]


def exit_with_parent(parent: int, interval_s: float = 1.0) -> None:
    """Pool initializer: a daemon thread ends this worker once the sweep that started it is gone.

    Without it, killing a sweep (``pkill -f "icreate reproduce"`` reaches the parent only) left its
    workers running their runs to the end as orphans, holding the cores for the next sweep; what
    they computed was never stored.
    """

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(interval_s)
        os._exit(1)

    threading.Thread(target=watch, daemon=True, name="exit-with-parent").start()


def _run_locally(todo, out_dir, workers, results, bar) -> None:
    with ProcessPoolExecutor(
        max_workers=min(workers, len(todo)),
        mp_context=get_context("spawn"),
        initializer=exit_with_parent,
        initargs=(os.getpid(),),
    ) as pool:
        futures = {pool.submit(_run_in_worker, spec): spec for spec in todo}
        for future in as_completed(futures):
            spec = futures[future]
            data = future.result()
            _save(out_dir, data, spec)
            results[spec.key] = RunResult.from_dict(data)
            bar.update()


def _run_on_ray(todo, out_dir, address, results, bar) -> None:
    try:
        import ray
    except ImportError as error:  # an optional extra
        raise RuntimeError("the Ray backend needs the optional extra: pip install 'icreate[ray]'") from error
    if not ray.is_initialized():
        ray.init(address=None if address == "local" else address, include_dashboard=False, log_to_driver=False)
    remote = ray.remote(num_cpus=1)(_run_in_worker)
    pending = {remote.remote(spec): spec for spec in todo}
    while pending:
        done, _ = ray.wait(list(pending), num_returns=1)
        for ref in done:
            spec = pending.pop(ref)
            data = ray.get(ref)
            _save(out_dir, data, spec)
            results[spec.key] = RunResult.from_dict(data)
            bar.update()
