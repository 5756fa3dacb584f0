"""Protocol v2's screening of learners whose queries should carry information (``docs/results/protocol.md``).

Stages (each resumable: a run's result is written to ``OUT/runs/<key>.json.gz`` when it ends and is
read back, not rerun; a calibration file is written once all its runs are in):

1. ``calibrate``: every alternative's calibration runs (``experiments.screening.calibration_specs``) and,
   from them, ``OUT/calibration/<alternative>.json``: th_e, th_a (and the reward model's th_e on CartPole's
   tables) per task and setting, by the calibration rule;
2. ``screen``: every alternative's screening runs with those thresholds (version 1's for ``v1``);
3. ``report``: ``OUT/screening.md`` and ``.csv``: the medians of the measures per alternative and task, the
   targets met, the scores and the decision rule's choice.

Run: ``python bench/informative_queries.py --out docs/results/v2/screening --workers 2`` (all stages);
``--stage report`` regenerates the report from the stored runs; ``--alternatives a,b`` and ``--tasks``
restrict a stage (a partial report says which runs are missing).
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")

from experiments.run import RunResult, RunSpec  # noqa: E402
from experiments.screening import (  # noqa: E402
    ALTERNATIVE_NAMES,
    CALIBRATION_SEEDS,
    REGION_MEASURES,
    SCREENING_SEEDS,
    SETTINGS,
    TABLE_MEASURES,
    TARGETS,
    TASKS,
    Alternative,
    ScreeningRow,
    calibrated_thresholds,
    calibration_specs,
    decide,
    get_alternative,
    median_measures,
    screening_specs,
    version_1_thresholds,
)
from experiments.sweep import run_sweep, stored_run  # noqa: E402
from tasks import get_task  # noqa: E402


def _calibration_path(out: Path, alternative: Alternative) -> Path:
    return out / "calibration" / f"{alternative.name}.json"


def _owner(alternative: Alternative) -> Alternative:
    return get_alternative(alternative.calibration_of) if alternative.calibration_of else alternative


def calibrate(out: Path, alternatives: list[Alternative], tasks: tuple[str, ...], workers: int) -> None:
    """Run the calibration runs still missing, then write every calibration file whose runs are all in."""
    owners = list(dict.fromkeys(_owner(a).name for a in alternatives if a.calibrated))
    specs = [
        s
        for name in owners
        for task in sorted(tasks, key=lambda t: t != "skiing")  # the long runs first
        for setting in SETTINGS
        for s in calibration_specs(get_alternative(name), task, setting)
    ]
    print(f"calibration: {len(specs)} runs for {', '.join(owners) or 'no alternative'}", flush=True)
    if specs:
        run_sweep(specs, out, workers=workers)
    for name in owners:
        write_calibration(out, get_alternative(name), tasks)


def write_calibration(out: Path, alternative: Alternative, tasks: tuple[str, ...]) -> dict:
    """``OUT/calibration/<alternative>.json`` from its stored calibration runs."""
    thresholds: dict[str, dict[str, dict[str, float]]] = {}
    runs = []
    for task in tasks:
        rate = get_task(task).feedback_rate
        thresholds[task] = {}
        for setting in SETTINGS:
            specs = calibration_specs(alternative, task, setting)
            results = [_stored(out, s) for s in specs]
            policy = [r for r in results if r.spec.method == "ICREATe V.1"]
            tamer = [r for r in results if r.spec.method == "D-TAMER V.5"]
            thresholds[task][setting] = calibrated_thresholds(policy, rate, tamer)
            runs += [{"key": r.spec.key, "task": task, "setting": setting, "method": r.spec.method} for r in results]
    document = {
        "alternative": alternative.name,
        "rule": "mean over the calibration runs of each run's (1 - r) quantile of u over its teaching steps; "
        "r = the task's feedback rate; runs: ICREATe V.1 (D-TAMER V.5 for the reward model's th_e), "
        "never asking, the paper's teacher",
        "seeds": list(CALIBRATION_SEEDS),
        "rates": {task: get_task(task).feedback_rate for task in tasks},
        "thresholds": thresholds,
        "runs": runs,
    }
    path = _calibration_path(out, alternative)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(document, indent=1) + "\n", encoding="utf-8")
    print(f"written: {path}", flush=True)
    return document


def thresholds_of(out: Path, alternative: Alternative, task: str) -> dict[str, dict[str, float]]:
    """The thresholds by setting that ``alternative`` runs with on ``task``."""
    if not alternative.calibrated:
        return version_1_thresholds(task)
    path = _calibration_path(out, _owner(alternative))
    if not path.is_file():
        raise SystemExit(f"{alternative.name}: no calibration at {path}; run --stage calibrate first")
    return json.loads(path.read_text(encoding="utf-8"))["thresholds"][task]


def all_screening_specs(out: Path, alternatives: list[Alternative], tasks: tuple[str, ...]) -> list[RunSpec]:
    """Every screening run, each once (reused runs are the same spec), the long Skiing runs first."""
    unique: dict[str, RunSpec] = {}
    for task in sorted(tasks, key=lambda t: t != "skiing"):
        for alternative in alternatives:
            for spec in screening_specs(alternative, task, thresholds_of(out, alternative, task)):
                unique.setdefault(spec.key, spec)
    return list(unique.values())


def screen(out: Path, alternatives: list[Alternative], tasks: tuple[str, ...], workers: int) -> None:
    specs = all_screening_specs(out, alternatives, tasks)
    print(f"screening: {len(specs)} runs", flush=True)
    run_sweep(specs, out, workers=workers)


def _stored(out: Path, spec: RunSpec) -> RunResult:
    found = stored_run(out, spec)
    if found is None:
        raise LookupError(spec.key)
    return found[1]


def _fmt(value: float) -> str:
    if isinstance(value, float) and math.isnan(value):
        return "-"
    if abs(value) >= 100:
        return f"{value:,.0f}"
    return f"{value:.3f}" if abs(value) < 10 else f"{value:.1f}"


def report(out: Path, alternatives: list[Alternative], tasks: tuple[str, ...]) -> str:
    """The screening table from the stored runs (alternatives with missing runs are listed as incomplete)."""
    rows: list[ScreeningRow] = []
    missing: list[str] = []
    for alternative in alternatives:
        for task in tasks:
            try:
                specs = screening_specs(alternative, task, thresholds_of(out, alternative, task))
                results = [_stored(out, s) for s in specs]
            except (LookupError, SystemExit) as error:
                missing.append(f"{alternative.name} on {task} ({error})")
                continue
            table = [r for r in results if r.spec.method == "ICREATe"]
            region = [r for r in results if r.spec.method == "AQ"]
            rows.append(ScreeningRow(alternative.name, task, median_measures(table), median_measures(region)))
    lines = [
        "# Protocol v2 screening: informative queries",
        "",
        f"Medians over the screening seeds {list(SCREENING_SEEDS)}. Table run: ICREATe (C+E, mistakes in AQ), the "
        "paper's teacher, the tables' setting. Region run: AQ, the regional teacher (wrong 40% of the time in the "
        "task's region, never elsewhere), the study's setting (15 decisions/s, an update every 10 s, 10 minutes).",
        "",
    ]
    measures = (*TABLE_MEASURES, *REGION_MEASURES)
    header = ["alternative", "task", *measures, *(t.name for t in TARGETS)]
    lines += ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    csv_rows = []
    for row in rows:
        m, met = row.measures, row.met()
        lines.append(
            "| "
            + " | ".join(
                [
                    row.alternative,
                    row.task,
                    *(_fmt(m[k]) for k in measures),
                    *("yes" if met[t.name] else "no" for t in TARGETS),
                ]
            )
            + " |"
        )
        csv_rows.append(
            {"alternative": row.alternative, "task": row.task, **m, **{f"met_{k}": v for k, v in met.items()}}
        )
    lines += ["", "Targets (per task):", *(f"- {t.name}: {t.text}" for t in TARGETS), ""]
    complete = {r.alternative for r in rows if sum(1 for x in rows if x.alternative == r.alternative) == len(tasks)}
    decided = [r for r in rows if r.alternative in complete]
    if decided and "v1" in complete:
        decision = decide(decided)
        lines += [
            "## Decision (the protocol's rule)",
            "",
            "| alternative | score | return rank | departures |",
            "|---|---|---|---|",
        ]
        for name in decision.scores:
            lines.append(
                f"| {name} | {decision.scores[name]} | {decision.return_ranks[name]:.1f} | "
                f"{decision.departures[name]} |"
            )
        lines += ["", f"Chosen: **{decision.chosen}**", ""]
    if missing:
        lines += ["## Incomplete", "", *(f"- {m}" for m in missing), ""]
    text = "\n".join(lines)
    out.mkdir(parents=True, exist_ok=True)
    (out / "screening.md").write_text(text, encoding="utf-8")
    if csv_rows:
        with open(out / "screening.csv", "w", newline="", encoding="utf-8") as handle:
            writer = csv.DictWriter(handle, fieldnames=list(csv_rows[0]))
            writer.writeheader()
            writer.writerows(csv_rows)
    return text


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, required=True, help="output folder (resumable)")
    parser.add_argument("--stage", choices=("calibrate", "screen", "report", "all"), default="all")
    parser.add_argument("--alternatives", default=",".join(ALTERNATIVE_NAMES), help="comma-separated (default all)")
    parser.add_argument("--tasks", default=",".join(TASKS), help=f"comma-separated (default {','.join(TASKS)})")
    parser.add_argument("--workers", type=int, default=2, help="worker processes (default 2)")
    args = parser.parse_args()
    try:
        alternatives = [get_alternative(n.strip()) for n in args.alternatives.split(",") if n.strip()]
    except ValueError as error:
        parser.error(str(error))
    tasks = tuple(t.strip() for t in args.tasks.split(",") if t.strip())
    unknown = [t for t in tasks if t not in TASKS]
    if unknown:
        parser.error(f"--tasks: expected some of {', '.join(TASKS)}, got {', '.join(unknown)}")
    if args.stage in ("calibrate", "all"):
        calibrate(args.out, alternatives, tasks, args.workers)
    if args.stage in ("screen", "all"):
        screen(args.out, alternatives, tasks, args.workers)
    print(report(args.out, alternatives, tasks))


if __name__ == "__main__":
    main()
