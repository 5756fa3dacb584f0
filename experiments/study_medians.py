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
(``data.analysis.stats.wilcoxon_signed_rank``, ``exact=True``). The participants' styles are listed, and a capacity
check (the expert style) is reported on its own. Pure functions of the stored outcomes.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from data.analysis.stats import wilcoxon_signed_rank
from experiments.evidence import bootstrap_interval, mean_ignoring_nan
from experiments.study_learning import TABLE5_FEEDBACK, TABLE5_PERFORMANCE, feedback_instances

GAME_SECONDS_PER_DECISION = 4 / 60
"""A decision is 4 Atari frames (frameskip 4) at 60 frames per second."""

Outcome = Mapping[str, Any]


def _episodes(outcome: Outcome) -> list[Mapping[str, Any]]:
    return list(outcome.get("evaluation_episodes") or [])


def _share(numerator: float, denominator: float) -> float:
    return numerator / denominator if denominator else math.nan


MEASURES: Mapping[str, tuple[str, Callable[[Outcome], float]]] = {
    "return": ("return", lambda o: mean_ignoring_nan(o["evaluation_returns"])),
    "gates_missed": ("gates missed", lambda o: mean_ignoring_nan([e["gates_remaining"] for e in _episodes(o)])),
    "finished": ("episodes ended with the course", lambda o: mean_ignoring_nan([float(e["finished"]) for e in _episodes(o)])),
    "seconds": (
        "game seconds",
        lambda o: mean_ignoring_nan([e["decisions"] * GAME_SECONDS_PER_DECISION for e in _episodes(o)]),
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
    return bootstrap_interval(values, resamples=resamples, seed=seed, statistic=np.median)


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
    test = wilcoxon_signed_rank(b, a, exact=True)  # condition minus baseline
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
    targets = protocol_targets(outcomes, evaluation_cap=_evaluation_cap(outcomes))
    if targets:
        lines += ["", "Protocol v2's targets on these sessions (`experiments.study_medians.protocol_targets`):", "", *targets]
    return "\n".join(lines) + "\n"


CORRECTIONS_TARGET = 0.70
"""Protocol v2 target 1: the population's median share of corrections right against the oracle."""
CORRECTIONS_SPREAD = 0.60
"""... and at least one participant below this share (people differ)."""
CAPACITY_TARGET = -6_000.0
"""Protocol v2 target 2: the capacity check's median greedy return over its participants."""
FINISHED_TARGET = 0.90
"""Protocol v2 target 3: the share of all evaluation episodes that end with the course."""


def participant_correction_accuracy(outcomes: Sequence[Outcome]) -> dict[int, float]:
    """Participant -> its corrections right over its sessions pooled (corrections right / corrections audited)."""
    right: dict[int, int] = {}
    total: dict[int, int] = {}
    for o in outcomes:
        audit = o.get("label_audit") or {}
        p = o["participant"]
        right[p] = right.get(p, 0) + int(audit.get("correction_labels_right", 0))
        total[p] = total.get(p, 0) + int(audit.get("correction_labels", 0))
    return {p: right[p] / total[p] for p in sorted(total) if total[p]}


def episodes_differ(outcome: Outcome) -> bool | None:
    """Whether a session's evaluation episodes differ in return or length (None with fewer than two)."""
    episodes = _episodes(outcome)
    if len(episodes) < 2:
        return None
    return len({(e["return"], e["decisions"]) for e in episodes}) > 1


def _verdict(ok: bool) -> str:
    return "met" if ok else "not met"


def protocol_targets(outcomes: Sequence[Outcome], *, evaluation_cap: int | None = None) -> list[str]:
    """Protocol v2's targets 1-3 on stored sessions, one line each with the figure and 'met' / 'not met'.

    Target 1 is judged on the participants that are not the expert style; target 2 only when every
    session is the expert style's (the capacity check). With ``evaluation_cap`` the count of
    evaluation episodes that ran to the cap (the skier stopped) and the median return of the episodes
    that ended with the course are added, as what explains target 3.
    """
    lines = []
    styles = {o["participant"]: (o.get("participant_style") or {}).get("name", o.get("style")) for o in outcomes}
    accuracy = participant_correction_accuracy([o for o in outcomes if styles[o["participant"]] != "expert"])
    if accuracy:
        values = list(accuracy.values())
        median, low = float(np.median(values)), min(values)
        worst = min(accuracy, key=accuracy.get)
        lines.append(
            f"- target 1, corrections right (per participant, sessions pooled): median {100 * median:.0f}% "
            f"(>= {100 * CORRECTIONS_TARGET:.0f}%: {_verdict(median >= CORRECTIONS_TARGET)}), lowest "
            f"{100 * low:.0f}% (P{worst}, {styles[worst]}; one below {100 * CORRECTIONS_SPREAD:.0f}%: "
            f"{_verdict(low < CORRECTIONS_SPREAD)}); per participant: "
            + ", ".join(f"P{p} {styles[p]} {100 * a:.0f}%" for p, a in accuracy.items())
        )
    if styles and all(name == "expert" for name in styles.values()):
        per_participant: dict[int, list[float]] = {}
        for o in outcomes:
            per_participant.setdefault(o["participant"], []).append(mean_ignoring_nan(o["evaluation_returns"]))
        median = float(np.median([mean_ignoring_nan(v) for v in per_participant.values()]))
        lines.append(
            f"- target 2, capacity: median greedy return {median:,.0f} over {len(per_participant)} participants "
            f"(>= {CAPACITY_TARGET:,.0f}: {_verdict(median >= CAPACITY_TARGET)})"
        )
    judged = [d for d in (episodes_differ(o) for o in outcomes) if d is not None]
    episodes = [e for o in outcomes for e in _episodes(o)]
    if judged and episodes:
        finished = sum(bool(e["finished"]) for e in episodes) / len(episodes)
        lines.append(
            f"- target 3, evaluation: episodes differ in {sum(judged)} of {len(judged)} sessions "
            f"(every one: {_verdict(all(judged))}); {100 * finished:.0f}% of {len(episodes)} episodes ended with "
            f"the course (>= {100 * FINISHED_TARGET:.0f}%: {_verdict(finished >= FINISHED_TARGET)})"
        )
        if evaluation_cap is not None:
            capped = sum(e["decisions"] >= evaluation_cap for e in episodes)
            done = [e["return"] for e in episodes if e["finished"]]
            tail = f"; the median return of those that ended with the course: {np.median(done):,.0f}" if done else ""
            lines.append(f"  ({capped} of {len(episodes)} ran to the cap of {evaluation_cap:,} decisions: the skier "
                         f"had stopped{tail})")
    return lines


def _evaluation_cap(outcomes: Sequence[Outcome]) -> int | None:
    """The sessions' evaluation cap (``plan.evaluation_max_steps``) when they share one."""
    caps = {(o.get("plan") or {}).get("evaluation_max_steps") for o in outcomes}
    caps.discard(None)
    return int(caps.pop()) if len(caps) == 1 else None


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
