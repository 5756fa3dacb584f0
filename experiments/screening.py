"""Protocol v2's screening: which learner makes queries informative (``docs/results/protocol.md``, v2).

The alternatives (``ALTERNATIVES``) are learner settings on top of a profile, each with its query
thresholds fixed either as version 1's or by the **calibration rule** (``calibrated_thresholds``):
on a learner that never asks (th = +inf, ICREATe V.1, or D-TAMER V.5 for the reward model's th_e),
taught by the paper's teacher on calibration seeds that no table uses, a threshold is the mean over
the calibration runs of each run's (1 - r) quantile of the uncertainty over its teaching steps, r the
task's feedback rate: over a whole run, about r of the steps of a learner like it would be above it,
so a learner whose uncertainty fades asks more early and less late. Two settings are calibrated
apart: the tables' (10 decisions per second, updates at episode ends, the table's episodes) and the
study's (15 decisions per second, updates every 10 s, ten-minute runs).

Each alternative is then screened on seeds that neither the tables nor the calibration use
(``SCREENING_SEEDS``), on CartPole and Skiing:

* "table" runs: ICREATe with corrections and evaluations and mistakes in AQ (Table 1 row 16,
  Table 2 row 8) under the paper's teacher, the tables' setting: Fig. 6's fade, the lift and AUROC of
  epistemic queries, and the Return;
* "region" runs: AQ (the study's condition) under the regional teacher (wrong 40% of the time in
  the task's inconsistency region, never elsewhere), the study's setting: where aleatoric queries fall.

``TARGETS`` are the issue's; ``decide`` applies the protocol's decision rule to the screening
results. Pure functions of stored results, except ``calibration_specs`` / ``screening_specs`` which
only build run specs.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from experiments.run import RunResult, RunSpec, task_teacher

TASKS = ("cartpole", "skiing")
"""The screened tasks (the issue's targets are on CartPole and Skiing)."""
CALIBRATION_SEEDS = (1000, 1001)
"""Seeds of the calibration runs (no table, figure or screening run uses them)."""
SCREENING_SEEDS = (2000, 2001, 2002)
"""Seeds of the screening runs (no table, figure or calibration run uses them)."""
TABLE_EPISODES = {"cartpole": 175, "skiing": 80}
"""Teaching episodes of the tables' setting (version 1's protocol: Table 1 and Table 2)."""
VERSION_1_ALEATORIC_THRESHOLD = {"cartpole": 0.3, "skiing": 0.4}
"""th_a of version 1 (the authors' values), as ``experiments.tables``."""
VERSION_1_EPISTEMIC_THRESHOLD = 0.05
VERSION_1_REWARD_MODEL_THRESHOLD = 0.15
STUDY_RATE_HZ = 15.0
STUDY_UPDATE_INTERVAL_S = 10.0
STUDY_SECONDS = 600.0
"""The study's setting (``docs/results/study-learning/protocol.md`` v1): 15 decisions per second, an
update every 10 s, ten-minute sessions."""
EVALUATION_EPISODES = {"table": 5, "study": 3}
"""Greedy episodes after teaching (the tables' 5; the study's 3)."""
SETTINGS = ("table", "study")

REGIONAL_TEACHER = {"inconsistency": "regional", "mistake_rate": 0.0, "region_mistake_rate": 0.4}
"""The regional teacher of the screening's region runs: wrong 40% of the time in the region, never elsewhere."""


@dataclass(frozen=True)
class Alternative:
    """One learner of the screening."""

    name: str
    description: str
    profile: str
    """The base profile (``learner.LEARNER_PROFILES``)."""
    settings: tuple[tuple[str, object], ...] = ()
    """Overrides of the profile's settings."""
    calibrated: bool = True
    """Thresholds by the calibration rule; False: version 1's fixed thresholds."""
    calibration_of: str | None = None
    """Reuse this alternative's calibration (when the calibration runs would be the same runs)."""
    region_runs_of: str | None = None
    """Reuse this alternative's region runs (when they would be the same runs)."""

    @property
    def settings_dict(self) -> dict[str, object]:
        return dict(self.settings)


_MASKS = (("bootstrap_mask_probability", 0.5), ("mistake_targets", "out_of_bag"))

ALTERNATIVES: tuple[Alternative, ...] = (
    Alternative(
        "v1",
        "version 1: expressive heads, shared bootstrap batches, in-sample A, th_e 0.05, authors' th_a",
        "expressive",
        calibrated=False,
    ),
    Alternative("v1-calibrated", "version 1's learner with calibrated thresholds", "expressive"),
    Alternative(
        "masks-expressive", "expressive heads on fixed bootstrap masks, out-of-bag Eq. 6 targets", "expressive", _MASKS
    ),
    Alternative("masks-regularised", "masks and out-of-bag targets, heads with L2 1e-2", "regularised", _MASKS),
    Alternative(
        "masks-regularised-own-A",
        "masks-regularised with A(s) on its own input",
        "regularised",
        (*_MASKS, ("mistake_input", "own")),
    ),
    Alternative(
        "masks-regularised-teacher-A",
        "masks-regularised with passive labels kept out of A's targets",
        "regularised",
        (*_MASKS, ("mistake_from_passive", False)),
        calibration_of="masks-regularised",
        region_runs_of="masks-regularised",
    ),
    Alternative(
        "masks-regularised-prior-1",
        "masks-regularised with the random priors' scale 1 (not 3)",
        "regularised",
        (*_MASKS, ("prior_scale", 1.0)),
    ),
)
"""The screening's learners, in the protocol's order. ``teacher-A`` differs from ``masks-regularised`` only
where passive labels exist: its calibration (ICREATe V.1 has no passive rewarding) and its region runs (AQ
has none) would be the same runs, so they are reused."""
ALTERNATIVE_NAMES = tuple(a.name for a in ALTERNATIVES)


def get_alternative(name: str) -> Alternative:
    for alternative in ALTERNATIVES:
        if alternative.name == name:
            return alternative
    raise ValueError(f"unknown alternative {name!r}; expected one of: {', '.join(ALTERNATIVE_NAMES)}")


# ------------------------------------------------------------------------------------------ run specs
def _setting_fields(setting: str) -> dict[str, object]:
    if setting == "table":
        return {}
    if setting == "study":
        return {
            "decision_rate_hz": STUDY_RATE_HZ,
            "update_interval_s": STUDY_UPDATE_INTERVAL_S,
            "teaching_seconds": STUDY_SECONDS,
        }
    raise ValueError(f"setting must be one of {SETTINGS}, got {setting!r}")


def _spec(
    alternative: Alternative,
    task: str,
    setting: str,
    method: str,
    seed: int,
    label: str,
    thresholds: Mapping[str, float],
    teacher: Mapping[str, object] | None = None,
) -> RunSpec:
    episodes = TABLE_EPISODES[task] if setting == "table" else 1  # a timed run ignores the episode count
    config = task_teacher(task, **({"feedback_episodes": episodes, "correction_share": 0.5} | dict(teacher or {})))
    settings = alternative.settings_dict | dict(thresholds)
    return RunSpec(
        task,
        method,
        seed,
        config,
        EVALUATION_EPISODES[setting],
        tuple(sorted(settings.items())),
        label,
        alternative.profile,
        **_setting_fields(setting),
    )


NEVER = math.inf
"""The calibration runs' thresholds: the learner never asks, so the teacher's feedback falls at random."""


def calibration_specs(alternative: Alternative, task: str, setting: str) -> list[RunSpec]:
    """The calibration runs of ``alternative`` on ``task`` in ``setting`` (ICREATe V.1, and on CartPole's
    tables D-TAMER V.5, which asks with the reward model's th_e), never asking, the paper's teacher."""
    owner = get_alternative(alternative.calibration_of) if alternative.calibration_of else alternative
    never = {"epistemic_threshold": NEVER, "aleatoric_threshold": NEVER, "reward_model_epistemic_threshold": NEVER}
    specs = [
        _spec(owner, task, setting, "ICREATe V.1", seed, f"calibrate-{owner.name}-{task}-{setting}", never)
        for seed in CALIBRATION_SEEDS
    ]
    if task == "cartpole" and setting == "table":
        specs += [
            _spec(
                owner,
                task,
                setting,
                "D-TAMER V.5",
                seed,
                f"calibrate-{owner.name}-{task}-{setting}-tamer",
                never,
                {"correction_share": 0.0},
            )
            for seed in CALIBRATION_SEEDS
        ]
    return specs


def screening_specs(
    alternative: Alternative, task: str, thresholds: Mapping[str, Mapping[str, float]]
) -> list[RunSpec]:
    """The screening runs of ``alternative`` on ``task``: ICREATe row 16's in the tables' setting, AQ under the
    regional teacher in the study's setting; ``thresholds`` by setting (``"table"``, ``"study"``)."""
    specs = [
        _spec(
            alternative, task, "table", "ICREATe", seed, f"screen-{alternative.name}-{task}-table", thresholds["table"]
        )
        for seed in SCREENING_SEEDS
    ]
    region_owner = get_alternative(alternative.region_runs_of) if alternative.region_runs_of else alternative
    specs += [
        _spec(
            region_owner,
            task,
            "study",
            "AQ",
            seed,
            f"screen-{region_owner.name}-{task}-region",
            thresholds["study"],
            REGIONAL_TEACHER,
        )
        for seed in SCREENING_SEEDS
    ]
    return specs


def version_1_thresholds(task: str) -> dict[str, dict[str, float]]:
    """Version 1's fixed thresholds, the same in both settings."""
    fixed = {
        "epistemic_threshold": VERSION_1_EPISTEMIC_THRESHOLD,
        "aleatoric_threshold": VERSION_1_ALEATORIC_THRESHOLD[task],
        "reward_model_epistemic_threshold": VERSION_1_REWARD_MODEL_THRESHOLD,
    }
    return {setting: dict(fixed) for setting in SETTINGS}


# ------------------------------------------------------------------------------------------ calibration
def quantile_at(quantiles: Mapping[str, Sequence[float]], kind: str, level: float) -> float:
    """The ``level`` quantile of a run's uncertainty ``kind`` ('epistemic' or 'aleatoric') from its stored grid
    (``levels`` and the values at them); ``level`` must be on the grid."""
    levels = np.asarray(quantiles["levels"], dtype=float)
    at = np.flatnonzero(np.isclose(levels, level))
    if not at.size:
        raise ValueError(f"the stored quantile grid has no level {level}; it has {levels.min()}..{levels.max()}")
    return float(np.asarray(quantiles[kind], dtype=float)[at[0]])


def calibrated_threshold(runs: Sequence[Mapping[str, Sequence[float]]], kind: str, rate: float) -> float:
    """The calibration rule: the mean over the runs of each run's (1 - ``rate``) quantile of ``kind``."""
    if not runs:
        raise ValueError("a calibrated threshold needs at least one calibration run")
    return float(np.mean([quantile_at(q, kind, round(1.0 - rate, 6)) for q in runs]))


def calibrated_thresholds(
    policy_runs: Sequence[RunResult], rate: float, reward_model_runs: Sequence[RunResult] = ()
) -> dict[str, float]:
    """th_e and th_a from ICREATe V.1's calibration runs (and the reward model's th_e from D-TAMER V.5's)."""
    grids = [_quantiles(r) for r in policy_runs]
    thresholds = {
        "epistemic_threshold": calibrated_threshold(grids, "epistemic", rate),
        "aleatoric_threshold": calibrated_threshold(grids, "aleatoric", rate),
    }
    if reward_model_runs:
        tamer = [_quantiles(r) for r in reward_model_runs]
        thresholds["reward_model_epistemic_threshold"] = calibrated_threshold(tamer, "epistemic", rate)
    return thresholds


def _quantiles(result: RunResult) -> Mapping[str, Sequence[float]]:
    report = result.informativeness or {}
    grid = report.get("uncertainty_quantiles")
    if not grid:
        raise ValueError(f"run {result.spec.key} has no stored uncertainty quantiles (written before they existed)")
    return grid


# ------------------------------------------------------------------------------------------ targets
@dataclass(frozen=True)
class Target:
    """One of the issue's targets, as a test of the screening measures of one task."""

    name: str
    text: str
    measure: Callable[[Mapping[str, float]], bool]


def _fade(m: Mapping[str, float]) -> bool:
    first, last = m["epistemic_query_share_first_tenth"], m["epistemic_query_share_last_quarter"]
    return first > 0 and last <= 0.5 * first


TARGETS: tuple[Target, ...] = (
    Target("fade", "epistemic query share in the last quarter <= half of the first tenth (table run)", _fade),
    Target("lift_e", "lift of epistemic queries >= 1.5 (table run)", lambda m: m["lift_epistemic"] >= 1.5),
    Target(
        "auroc_e",
        "AUROC of u_e for the agent's error >= 0.65 (table run)",
        lambda m: m["auroc_epistemic_agent_wrong"] >= 0.65,
    ),
    Target(
        "region_ratio",
        "aleatoric queries per decision in the region >= 3x elsewhere (region run)",
        lambda m: m["aleatoric_region_ratio"] >= 3.0,
    ),
    Target(
        "region_share",
        "aleatoric queries on 5%-60% of the region's decisions (region run)",
        lambda m: 0.05 <= m["aleatoric_query_share_region"] <= 0.60,
    ),
)
"""Per task; a NaN measure fails its target."""

TABLE_MEASURES = (
    "return",
    "epistemic_query_share_first_tenth",
    "epistemic_query_share_last_quarter",
    "lift_epistemic",
    "auroc_epistemic_agent_wrong",
    "auroc_aleatoric_agent_wrong",
    "auroc_aleatoric_label_wrong",
    "agent_wrong_share",
    "query_share",
)
REGION_MEASURES = (
    "aleatoric_query_share_region",
    "aleatoric_query_share_outside",
    "aleatoric_region_ratio",
    "auroc_aleatoric_region",
    "region_share",
)


def run_measures(result: RunResult) -> dict[str, float]:
    """The screening measures of one run (NaN where the run has none)."""
    from experiments.metrics import final_return
    from session.informativeness import InformativenessReport

    report = InformativenessReport.from_dict(result.informativeness) if result.informativeness else None
    nan = math.nan
    values = {"return": final_return(result.teaching_returns, result.evaluation_returns)}
    if report is None:
        return values | {name: nan for name in (*TABLE_MEASURES, *REGION_MEASURES) if name != "return"}
    values |= {
        "epistemic_query_share_first_tenth": report.first_tenth("epistemic"),
        "epistemic_query_share_last_quarter": report.last_quarter("epistemic"),
        "lift_epistemic": report.lift_epistemic,
        "auroc_epistemic_agent_wrong": report.auroc_epistemic_agent_wrong,
        "auroc_aleatoric_agent_wrong": report.auroc_aleatoric_agent_wrong,
        "auroc_aleatoric_label_wrong": report.auroc_aleatoric_label_wrong,
        "agent_wrong_share": report.agent_wrong_share,
        "query_share": report.query_share,
        "aleatoric_query_share_region": report.aleatoric_query_share_region,
        "aleatoric_query_share_outside": report.aleatoric_query_share_outside,
        "aleatoric_region_ratio": report.aleatoric_region_ratio,
        "auroc_aleatoric_region": report.auroc_aleatoric_region,
        "region_share": report.region_share,
    }
    return values


def median_measures(results: Sequence[RunResult]) -> dict[str, float]:
    """The median over seeds of every measure (NaN seeds left out; NaN if all are)."""
    rows = [run_measures(r) for r in results]
    out = {}
    for name in rows[0]:
        values = np.array([row[name] for row in rows], dtype=float)
        values = values[~np.isnan(values)]
        out[name] = float(np.median(values)) if values.size else math.nan
    return out


@dataclass(frozen=True)
class ScreeningRow:
    """One alternative on one task: the medians of its table runs and of its region runs."""

    alternative: str
    task: str
    table: Mapping[str, float]
    region: Mapping[str, float]

    @property
    def measures(self) -> dict[str, float]:
        return {**{k: self.table[k] for k in TABLE_MEASURES}, **{k: self.region[k] for k in REGION_MEASURES}}

    def met(self) -> dict[str, bool]:
        m = self.measures
        return {t.name: bool(_safe(t.measure, m)) for t in TARGETS}


def _safe(test: Callable[[Mapping[str, float]], bool], measures: Mapping[str, float]) -> bool:
    with np.errstate(invalid="ignore"):
        try:
            return bool(test(measures))
        except (TypeError, ValueError):
            return False


@dataclass(frozen=True)
class Decision:
    """The decision rule's outcome."""

    chosen: str
    scores: Mapping[str, int]
    """Targets met (5 per task) plus the return guards (median screening Return at or above v1's, per task)."""
    return_ranks: Mapping[str, float]
    """Mean over the tasks of the rank of the median screening Return (1 = best): the first tie-break."""
    departures: Mapping[str, int]
    """Settings changed from version 1: the second tie-break (fewer wins)."""
    guards: Mapping[str, Mapping[str, bool]] = field(default_factory=dict)


def decide(rows: Sequence[ScreeningRow], order: Sequence[str] = ALTERNATIVE_NAMES) -> Decision:
    """The protocol's rule: most targets met (with the return guards), then the better Return rank, then the
    fewer departures from version 1, then the earlier in ``ALTERNATIVES``."""
    names = [n for n in order if any(r.alternative == n for r in rows)]
    by = {(r.alternative, r.task): r for r in rows}
    tasks = sorted({r.task for r in rows})
    scores, guards, ranks = {}, {}, {}
    for name in names:
        met = sum(sum(by[name, t].met().values()) for t in tasks if (name, t) in by)
        guard = {}
        for t in tasks:
            mine, base = by.get((name, t)), by.get(("v1", t))
            guard[t] = bool(mine and base and mine.table["return"] >= base.table["return"])
        guards[name] = guard
        scores[name] = met + sum(guard.values())
    for t in tasks:
        returns = {n: by[n, t].table["return"] for n in names if (n, t) in by}
        ordered = sorted(returns, key=lambda n: -returns[n])
        for position, n in enumerate(ordered, start=1):
            ranks.setdefault(n, []).append(position)
    mean_rank = {n: float(np.mean(ranks.get(n, [len(names)]))) for n in names}
    departures = {
        n: len(get_alternative(n).settings)
        + (get_alternative(n).profile != "expressive")
        + get_alternative(n).calibrated
        for n in names
    }
    chosen = min(names, key=lambda n: (-scores[n], mean_rank[n], departures[n], names.index(n)))
    return Decision(chosen, scores, mean_rank, departures, guards)
