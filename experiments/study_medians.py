"""The study-learning benchmark beside Table 5, as its protocol version 2 reports it: medians and paired differences.

Per session (one JSON outcome of ``bench/study_learning.py``) the measures are: the return (the mean of
its greedy evaluation episodes), the gates its evaluation episodes left unpassed (mean over them), the
share of them that ended with the course, their length in seconds of game time (a decision is 4 frames
at 60 per second), the feedback instances (corrections, repeats of a held key included, rewards and
punishments), the queries by cause, the share of the participant's corrections (and of all its
labels) that agree with the oracle where they land, and the passive labels.

Per condition the table gives the median [first quartile, third quartile] over participants; the
paired differences give, per condition other than the baseline (PL), the median over participants of
the condition's measure minus the baseline's, a 95% percentile bootstrap interval of that median
(10,000 resamples, seed 0) and the exact two-sided Wilcoxon signed-rank test
(``experiments.claims.wilcoxon_signed_rank``). The participants' styles are listed, and a capacity
check (the expert style) is reported on its own. Pure functions of the stored outcomes.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from experiments.claims import wilcoxon_signed_rank
from experiments.study_learning import TABLE5_FEEDBACK, TABLE5_PERFORMANCE, feedback_instances

GAME_SECONDS_PER_DECISION = 4 / 60
"""A decision is 4 Atari frames (frameskip 4) at 60 frames per second."""

Outcome = Mapping[str, Any]


def _episodes(outcome: Outcome) -> list[Mapping[str, Any]]:
    return list(outcome.get("evaluation_episodes") or [])


def _share(numerator: float, denominator: float) -> float:
    return numerator / denominator if denominator else math.nan


def _mean(values: Sequence[float]) -> float:
    values = [v for v in values if v is not None and not (isinstance(v, float) and math.isnan(v))]
    return float(np.mean(values)) if values else math.nan


MEASURES: Mapping[str, tuple[str, Callable[[Outcome], float]]] = {
    "return": ("return", lambda o: _mean(o["evaluation_returns"])),
    "gates_missed": ("gates missed", lambda o: _mean([e["gates_remaining"] for e in _episodes(o)])),
    "finished": ("episodes ended with the course", lambda o: _mean([float(e["finished"]) for e in _episodes(o)])),
    "seconds": (
        "game seconds",
        lambda o: _mean([e["decisions"] * GAME_SECONDS_PER_DECISION for e in _episodes(o)]),
    ),
    "feedback": ("feedback instances", lambda o: float(feedback_instances(o["counts"]))),
    "queries_epistemic": ("epistemic queries", lambda o: float(o["counts"].get("queries_epistemic", math.nan))),
    "queries_aleatoric": ("aleatoric queries", lambda o: float(o["counts"].get("queries_aleatoric", math.nan))),
    "correction_accuracy": (
        "corrections right",
        lambda o: _share(o["label_audit"].get("correction_labels_right", 0), o["label_audit"].get("correction_labels", 0)),
    ),
    "label_accuracy": (
        "labels right",
        lambda o: _share(o["label_audit"]["teacher_labels_right"], o["label_audit"]["teacher_labels"]),
    ),
    "passive_labels": ("passive labels", lambda o: float(o["counts"].get("passive_rewards", 0))),
}
"""Measure name -> (words, its value for one session)."""
PAIRED = ("return", "gates_missed", "feedback")
"""The measures whose paired differences to the baseline are reported."""


@dataclass(frozen=True)
class Summary:
    """Median and quartiles of the finite values (NaN when there are none)."""

    n: int
    median: float
    q1: float
    q3: float

    @classmethod
    def of(cls, values: Sequence[float]) -> Summary:
        finite = np.array([v for v in values if np.isfinite(v)], dtype=float)
        if not finite.size:
            return cls(0, math.nan, math.nan, math.nan)
        q1, median, q3 = np.percentile(finite, [25.0, 50.0, 75.0])
        return cls(int(finite.size), float(median), float(q1), float(q3))


def condition_summaries(outcomes: Sequence[Outcome], conditions: Sequence[str]) -> dict[str, dict[str, Summary]]:
    """Condition -> measure -> its ``Summary`` over the condition's sessions (conditions without sessions left out)."""
    table = {}
    for condition in conditions:
        own = [o for o in outcomes if o["condition"] == condition]
        if own:
            table[condition] = {name: Summary.of([f(o) for o in own]) for name, (_, f) in MEASURES.items()}
    return table


@dataclass(frozen=True)
class PairedDifference:
    """A condition's measure minus the baseline's, per participant who did both."""

    condition: str
    measure: str
    pairs: int
    median: float
    ci_low: float
    ci_high: float
    p_value: float
    positive: int
    """Participants for whom the difference is above 0."""


def median_interval(values: Sequence[float], *, resamples: int = 10_000, seed: int = 0) -> tuple[float, float]:
    """The 95% percentile bootstrap interval of the median (one value: that value twice)."""
    data = np.asarray(values, dtype=float)
    if data.size == 1:
        return float(data[0]), float(data[0])
    rng = np.random.default_rng(seed)
    medians = np.median(data[rng.integers(0, data.size, (resamples, data.size))], axis=1)
    low, high = np.quantile(medians, [0.025, 0.975])
    return float(low), float(high)


def paired_difference(
    outcomes: Sequence[Outcome], condition: str, measure: str, baseline: str = "PL"
) -> PairedDifference | None:
    """``condition`` minus ``baseline`` on ``measure`` (None without two participants who did both)."""
    value = MEASURES[measure][1]
    by = {(o["participant"], o["condition"]): value(o) for o in outcomes}
    people = sorted(
        p for p in {p for p, c in by if c == condition} & {p for p, c in by if c == baseline}
        if np.isfinite(by[p, condition]) and np.isfinite(by[p, baseline])
    )
    if len(people) < 2:
        return None
    a = [by[p, condition] for p in people]
    b = [by[p, baseline] for p in people]
    differences = np.subtract(a, b)
    low, high = median_interval(differences)
    test = wilcoxon_signed_rank(a, b)
    return PairedDifference(
        condition, measure, len(people), float(np.median(differences)), low, high, test.p_value,
        int((differences > 0).sum()),
    )


def _cell(summary: Summary, kind: str) -> str:
    if not summary.n:
        return "-"
    if kind == "share":
        return f"{100 * summary.median:.0f}% [{100 * summary.q1:.0f}, {100 * summary.q3:.0f}]"
    digits = 1 if kind == "one" else 0
    return f"{summary.median:,.{digits}f} [{summary.q1:,.{digits}f}, {summary.q3:,.{digits}f}]"


_KINDS = {"finished": "share", "correction_accuracy": "share", "label_accuracy": "share", "gates_missed": "one",
          "seconds": "one"}


def styles_line(outcomes: Sequence[Outcome]) -> str:
    """Which style each participant was drawn (``participant_style``), e.g. 'P1 holder, P2 eager'."""
    seen = {}
    for o in outcomes:
        style = o.get("participant_style")
        if style:
            seen[o["participant"]] = style["name"]
    return ", ".join(f"P{p} {seen[p]}" for p in sorted(seen)) or "-"


def markdown(outcomes: Sequence[Outcome], conditions: Sequence[str], *, title: str, baseline: str = "PL") -> str:
    """The report: per condition median [IQR] of every measure, then the paired differences to ``baseline``."""
    table = condition_summaries(outcomes, conditions)
    people = sorted({o["participant"] for o in outcomes})
    lines = [
        f"# {title}",
        "",
        f"{len(outcomes)} sessions of {len(people)} simulated participants ({styles_line(outcomes)}). Each cell: the "
        "median [first quartile, third quartile] over participants of the session's value "
        "(`experiments.study_medians`); the paper's Table 5 beside it (means over 14 people).",
        "",
        "| condition | n | " + " | ".join(words for words, _ in MEASURES.values()) + " | paper return | paper feedback |",
        "|---|---|" + "---|" * (len(MEASURES) + 2),
    ]
    for condition, summaries in table.items():
        n = max(s.n for s in summaries.values())
        cells = [_cell(summaries[name], _KINDS.get(name, "count")) for name in MEASURES]
        paper = [TABLE5_PERFORMANCE.get(condition), TABLE5_FEEDBACK.get(condition)]
        lines.append(
            f"| {condition} | {n} | " + " | ".join(cells) + " | "
            + " | ".join("-" if v is None else f"{v:,.0f}" for v in paper) + " |"
        )
    lines += ["", f"Paired differences to {baseline} (median over participants of the condition's value minus "
              f"{baseline}'s, 95% bootstrap interval of that median, exact two-sided Wilcoxon signed-rank p, "
              "participants with a positive difference):", ""]
    for measure in PAIRED:
        for condition in table:
            if condition == baseline:
                continue
            d = paired_difference(outcomes, condition, measure, baseline)
            if d is not None:
                lines.append(
                    f"- {MEASURES[measure][0]}, {condition} - {baseline}: {d.median:,.1f} [{d.ci_low:,.1f}, "
                    f"{d.ci_high:,.1f}], p {d.p_value:.3g}, positive for {d.positive} of {d.pairs}"
                )
    return "\n".join(lines) + "\n"


def csv_rows(outcomes: Sequence[Outcome], conditions: Sequence[str]) -> list[dict[str, Any]]:
    """One row per condition with every measure's median, first and third quartile."""
    rows = []
    for condition, summaries in condition_summaries(outcomes, conditions).items():
        row: dict[str, Any] = {"condition": condition}
        for name, summary in summaries.items():
            row |= {f"{name}_median": summary.median, f"{name}_q1": summary.q1, f"{name}_q3": summary.q3,
                    f"{name}_n": summary.n}
        rows.append(row)
    return rows
