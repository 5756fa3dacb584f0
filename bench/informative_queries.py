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
restrict a stage (a partial report says which runs are missing). ``--stage targets`` measures the
issue's targets on version 2's results (``docs/results/v2/targets.md``: Fig. 6's fade and the
epistemic queries' lift and AUROC on Tables 1-2, the region runs of the chosen alternative, the
study-learning benchmark, Table 1's ICREATe rows against version 1).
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
    parser.add_argument("--stage", choices=("calibrate", "screen", "report", "all", "targets"), default="all")
    parser.add_argument("--chosen", default="v1-calibrated", help="targets: the alternative version 2 chose")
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
    if args.stage == "targets":
        root = args.out.parent  # docs/results/v2
        text = targets(root, root.parent / "v1", args.out, root / "study-learning", args.chosen)
        (root / "targets.md").write_text(text, encoding="utf-8")
        print(text)
        return
    if args.stage in ("calibrate", "all"):
        calibrate(args.out, alternatives, tasks, args.workers)
    if args.stage in ("screen", "all"):
        screen(args.out, alternatives, tasks, args.workers)
    print(report(args.out, alternatives, tasks))



# ------------------------------------------------------------------------------------------ version 2's targets
def _row_runs(folder: Path, table: str, row: int) -> list[RunResult]:
    """Every stored run of a table row in ``folder`` (``runs/<table>-<row>-seed<s>.json.gz``), by seed."""
    from experiments.sweep import read_result

    paths = sorted((folder / "runs").glob(f"{table}-{row}-seed*.json*"), key=lambda p: int(p.name.split("seed")[1].split(".")[0]))
    return [read_result(p) for p in paths]


def _median(values: list[float]) -> float:
    import numpy as np

    finite = [v for v in values if v is not None and not math.isnan(v)]
    return float(np.median(finite)) if finite else math.nan


FIG6_PANELS = {"cartpole": ("table1", (15, 16)), "skiing": ("table2", (7, 8))}
ICREATE_ROWS = {"table1": range(9, 19), "table2": range(3, 11)}


def targets(v2: Path, v1: Path, screening: Path, study: Path, chosen: str) -> str:
    """The issue's targets on version 2's results (the protocol's "Version 2's runs"), as a Markdown page."""
    lines = ["# Version 2: the informative-queries targets, measured", ""]
    lines += ["Fig. 6's shape and the epistemic queries (rows of Fig. 6; medians over the seeds stored):", "",
              "| task | row | seeds | EQ share first tenth | last quarter | fade (<= half) | lift e | AUROC u_e | lift >= 1.5 | AUROC >= 0.65 |",
              "|---|---|---|---|---|---|---|---|---|---|"]
    for task, (table, rows) in FIG6_PANELS.items():
        for row in rows:
            runs = _row_runs(v2 / "paper-calibrated", table, row)
            if not runs:
                lines.append(f"| {task} | {row} | 0 | - | - | - | - | - | - | - |")
                continue
            m = median_measures(runs)
            first, last, lift, auroc = (m[k] for k in ("epistemic_query_share_first_tenth",
                                                       "epistemic_query_share_last_quarter", "lift_epistemic",
                                                       "auroc_epistemic_agent_wrong"))
            lines.append(
                f"| {task} | {row} | {len(runs)} | {_fmt(first)} | {_fmt(last)} | {'yes' if first > 0 and last <= 0.5 * first else 'no'} "
                f"| {_fmt(lift)} | {_fmt(auroc)} | {'yes' if lift >= 1.5 else 'no'} | {'yes' if auroc >= 0.65 else 'no'} |"
            )
    lines += ["", f"With the regional teacher in the study's setting (the screening's region runs of `{chosen}`, "
              "seeds 2000-2002, medians):", "",
              "| task | AQ per decision in region | outside | ratio (>= 3) | in region 5%-60% |", "|---|---|---|---|---|"]
    for task in TASKS:
        alternative = get_alternative(chosen)
        try:
            specs = screening_specs(alternative, task, thresholds_of(screening, alternative, task))
            region = median_measures([_stored(screening, s) for s in specs if s.method == "AQ"])
        except (LookupError, SystemExit):
            lines.append(f"| {task} | - | - | - | - |")
            continue
        inside, outside, ratio = (region[k] for k in ("aleatoric_query_share_region", "aleatoric_query_share_outside",
                                                       "aleatoric_region_ratio"))
        lines.append(f"| {task} | {_fmt(inside)} | {_fmt(outside)} | {_fmt(ratio)} ({'yes' if ratio >= 3 else 'no'}) | "
                     f"{'yes' if 0.05 <= inside <= 0.60 else 'no'} |")
    lines += ["", "The study-learning benchmark (medians over participants):", ""]
    lines += study_targets(study)
    lines += ["", "Table 1's ICREATe rows against version 1 (median Return over the seeds stored):", "",
              "| row | v1 median | v2 median | seeds v1 / v2 | at or above v1 |", "|---|---|---|---|---|"]
    from experiments.metrics import final_return

    for row in ICREATE_ROWS["table1"]:
        old = [final_return(r.teaching_returns, r.evaluation_returns) for r in _row_runs(v1 / "paper-expressive", "table1", row)]
        new = [final_return(r.teaching_returns, r.evaluation_returns) for r in _row_runs(v2 / "paper-calibrated", "table1", row)]
        a, b = _median(old), _median(new)
        lines.append(f"| {row} | {_fmt(a)} | {_fmt(b)} | {len(old)} / {len(new)} | {'-' if not new else ('yes' if b >= a else 'no')} |")
    return "\n".join(lines) + "\n"


def study_targets(study: Path) -> list[str]:
    """The study-learning benchmark's targets from its stored sessions."""
    import numpy as np

    from session.informativeness import InformativenessReport

    sessions = [json.loads(p.read_text()) for p in sorted((study / "sessions").glob("*.json"))]
    if not sessions:
        return ["(no session stored yet)"]
    lines = ["| condition | sessions | queries | epistemic | aleatoric | EQ share first third | last third |",
             "|---|---|---|---|---|---|---|"]
    by: dict[str, list] = {}
    for s in sessions:
        by.setdefault(s["condition"], []).append(s)
    medians = {}
    for condition, own in by.items():
        reports = [InformativenessReport.from_dict(s["informativeness"]) for s in own if s.get("informativeness")]
        medians[condition] = {
            "queries": float(np.median([s["counts"]["queries"] for s in own])),
            "epistemic": float(np.median([s["counts"]["queries_epistemic"] for s in own])),
            "aleatoric": float(np.median([s["counts"]["queries_aleatoric"] for s in own])),
            "first": _median([r.first_third("epistemic") for r in reports]),
            "last": _median([r.last_third("epistemic") for r in reports]),
        }
        m = medians[condition]
        lines.append(f"| {condition} | {len(own)} | {m['queries']:,.0f} | {m['epistemic']:,.0f} | {m['aleatoric']:,.0f} | "
                     f"{_fmt(m['first'])} | {_fmt(m['last'])} |")
    checks = []
    if "PL" in medians:
        checks.append(f"- PL never asks: {'yes' if all(s['counts']['queries'] == 0 for s in by['PL']) else 'no'}")
    if "AQ" in medians:
        checks.append(f"- AQ asks at least 50 times: {'yes' if medians['AQ']['queries'] >= 50 else 'no'}")
    if "EAQ" in medians:
        checks.append(f"- EAQ asks for aleatoric reasons at least 50 times: {'yes' if medians['EAQ']['aleatoric'] >= 50 else 'no'}")
    if "EQ" in medians:
        eq = medians["EQ"]
        checks.append(f"- EQ's query share, last third <= half of the first: {'yes' if eq['first'] > 0 and eq['last'] <= 0.5 * eq['first'] else 'no'}")
    return [*lines, "", *checks]


if __name__ == "__main__":
    main()
