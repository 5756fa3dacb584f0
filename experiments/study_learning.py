"""What ten-minute study sessions taught, per condition, beside Table 5's objective rows.

``bench/study_learning.py`` runs scripted participants through the study's
teaching sessions and writes one JSON object per session (``SessionOutcome``
fields). This module turns those objects into the benchmark's table: per
condition the mean greedy return of the policies the sessions left, its 95%
percentile bootstrap interval over participants, the feedback and query counts,
the paired differences to PL, what the agent's queries told (the sessions'
``session.InformativenessReport``: the AUROC of u_e for the agent's action not
being the oracle's, the lifts of EQ and AQ, the epistemic query share of the
first and last thirds, aleatoric queries per decision in and outside the
participant's inconsistency region; "-" for sessions stored before it), and the verdicts of the protocol
(``docs/results/study-learning/protocol.md``): the target (AQ, EAQ and EAQPR at
or above -9,000 and above PL) and Table 5's objective ordering. Pure functions of
the stored outcomes: the table is regenerated from the files alone.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from experiments.evidence import bootstrap_interval, mean_ignoring_nan, mean_informativeness

TABLE5_PERFORMANCE: Mapping[str, float] = {
    "PL": -15387.21,
    "EQ": -10872.00,
    "AQ": -8553.64,
    "EAQ": -7752.35,
    "EAQPR": -7034.42,
}
"""Table 5, "Performance": the mean greedy return after a ten-minute session (14 people)."""
TABLE5_FEEDBACK: Mapping[str, float] = {
    "PL": 14472.71,
    "EQ": 13196.07,
    "AQ": 12049.29,
    "EAQ": 10431.64,
    "EAQPR": 9239.57,
}
"""Table 5, "Feedback instances" per ten-minute session."""
TABLE5_ORDER = ("PL", "EQ", "AQ", "EAQ", "EAQPR")
"""Table 5's conditions, worst to best performance (and most to fewest feedback instances)."""
TARGET_CONDITIONS = ("AQ", "EAQ", "EAQPR")
TARGET_RETURN = -9000.0
"""The study issue's target: these conditions end at or above this return, and above PL."""

FEEDBACK_KINDS = ("corrections", "rewards", "punishments")
"""The kinds counted as Table 5's feedback instances (a held key's repeats are corrections)."""


def feedback_instances(counts: Mapping[str, int]) -> int:
    """Corrections (repeats of a held key included), rewards and punishments of a session."""
    return int(sum(counts.get(kind, 0) for kind in FEEDBACK_KINDS))


def evaluation_return(outcome: Mapping[str, Any]) -> float:
    """The session's objective measure: the mean return of its greedy evaluation episodes."""
    returns = outcome["evaluation_returns"]
    if not returns:
        raise ValueError(f"session {outcome.get('key')!r} has no evaluation episodes")
    return float(np.mean(returns))


def finished_teaching_returns(outcome: Mapping[str, Any]) -> list[float]:
    """The returns of the teaching episodes that ran to their end.

    A session ends on time, so its last teaching episode is cut short (its return is only the
    clock so far) and is left out; the rest ended by the game.
    """
    return [float(r) for r in outcome["teaching_returns"][:-1]]


def label_accuracy(outcomes: Sequence[Mapping[str, Any]], kind: str) -> float:
    """Right labels of ``kind`` ('teacher' or 'passive') over all of them, pooled over the audited sessions."""
    audits = [o["label_audit"] for o in outcomes if o.get("label_audit")]
    total = sum(a[f"{kind}_labels"] for a in audits)
    return sum(a[f"{kind}_labels_right"] for a in audits) / total if total else math.nan


@dataclass(frozen=True)
class ConditionRow:
    """One condition's line of the benchmark table."""

    condition: str
    participants: int
    return_mean: float
    return_ci_low: float
    return_ci_high: float
    teaching_return_mean: float
    """Mean over participants of the mean return of their finished teaching episodes (the last one cut by the end)."""
    feedback_instances: float
    queries: float
    passive_rewards: float
    decisions: float
    episodes: float
    updates: float
    paper_return: float | None
    paper_feedback: float | None
    teacher_label_accuracy: float = math.nan
    """Share of the participant's labels that agree with the oracle where they land (sessions with an audit)."""
    passive_label_accuracy: float = math.nan
    """Share of the passive rewards that labelled the oracle's action (sessions with an audit)."""
    epistemic_queries: float = math.nan
    """Epistemic queries per session (``counts``)."""
    aleatoric_queries: float = math.nan
    """Aleatoric queries per session (``counts``)."""
    # QUERY_MEASURES of session.InformativenessReport: means over the sessions with a report, NaN ignored
    auroc_epistemic_agent_wrong: float = math.nan
    """AUROC of u_e for "the agent's action is not the oracle's"."""
    lift_epistemic: float = math.nan
    """P(agent wrong | epistemic query) / P(agent wrong | no epistemic query)."""
    lift_aleatoric: float = math.nan
    """The same for aleatoric queries."""
    epistemic_query_share_first_third: float = math.nan
    """Epistemic queries per decision in the first third of the session's teaching decisions."""
    epistemic_query_share_last_third: float = math.nan
    """... and in the last third."""
    aleatoric_query_share_region: float = math.nan
    """Aleatoric queries per decision in the participant's inconsistency region."""
    aleatoric_query_share_outside: float = math.nan
    """... and outside it."""


def _mean(values: Iterable[float]) -> float:
    data = [float(v) for v in values]
    return float(np.mean(data)) if data else math.nan


QUERY_MEASURES = (
    "auroc_epistemic_agent_wrong",
    "lift_epistemic",
    "lift_aleatoric",
    "epistemic_query_share_first_third",
    "epistemic_query_share_last_third",
    "aleatoric_query_share_region",
    "aleatoric_query_share_outside",
)
"""The ``session.InformativenessReport`` measures of a condition's row (means over the sessions with a report)."""


def _count_mean(outcomes: Sequence[Mapping[str, Any]], kind: str) -> float:
    """The mean count of ``kind`` per session, over the sessions that counted it."""
    return mean_ignoring_nan(o["counts"].get(kind, math.nan) for o in outcomes)


def condition_rows(outcomes: Sequence[Mapping[str, Any]], conditions: Sequence[str]) -> tuple[ConditionRow, ...]:
    """The table's rows, in ``conditions`` order (a condition without sessions is left out)."""
    rows = []
    for condition in conditions:
        own = [o for o in outcomes if o["condition"] == condition]
        if not own:
            continue
        returns = [evaluation_return(o) for o in own]
        low, high = bootstrap_interval(returns)
        rows.append(
            ConditionRow(
                condition=condition,
                participants=len(own),
                return_mean=_mean(returns),
                return_ci_low=low,
                return_ci_high=high,
                teaching_return_mean=_mean(_mean(finished) for o in own if (finished := finished_teaching_returns(o))),
                feedback_instances=_mean(feedback_instances(o["counts"]) for o in own),
                queries=_mean(o["counts"]["queries"] for o in own),
                passive_rewards=_mean(o["counts"]["passive_rewards"] for o in own),
                decisions=_mean(o["counts"]["decisions"] for o in own),
                episodes=_mean(len(o["teaching_returns"]) for o in own),
                updates=_mean(o["updates"] for o in own),
                paper_return=TABLE5_PERFORMANCE.get(condition),
                paper_feedback=TABLE5_FEEDBACK.get(condition),
                teacher_label_accuracy=label_accuracy(own, "teacher"),
                passive_label_accuracy=label_accuracy(own, "passive"),
                epistemic_queries=_count_mean(own, "queries_epistemic"),
                aleatoric_queries=_count_mean(own, "queries_aleatoric"),
                **mean_informativeness((o.get("informativeness") for o in own), QUERY_MEASURES),
            )
        )
    return tuple(rows)


@dataclass(frozen=True)
class PairedDifference:
    """``condition`` minus ``baseline`` over the participants who did both."""

    condition: str
    baseline: str
    pairs: int
    mean: float
    ci_low: float
    ci_high: float
    positive: int
    """Participants for whom ``condition`` ended higher."""


def paired_difference(outcomes: Sequence[Mapping[str, Any]], condition: str, baseline: str) -> PairedDifference | None:
    """The paired difference of the evaluation returns (None without a participant who did both)."""
    by = {(o["participant"], o["condition"]): evaluation_return(o) for o in outcomes}
    people = sorted({p for p, c in by if c == condition} & {p for p, c in by if c == baseline})
    if not people:
        return None
    diffs = [by[(p, condition)] - by[(p, baseline)] for p in people]
    low, high = bootstrap_interval(diffs)
    return PairedDifference(condition, baseline, len(people), _mean(diffs), low, high, sum(d > 0 for d in diffs))


@dataclass(frozen=True)
class Verdicts:
    """The protocol's verdicts on the means."""

    target: dict[str, bool]
    """Per target condition: at or above -9,000 and above PL."""
    performance_order: tuple[bool, ...]
    """Table 5's four consecutive inequalities PL < EQ < AQ < EAQ < EAQPR."""
    feedback_order: tuple[bool, ...]
    """PL > EQ > AQ > EAQ > EAQPR in feedback instances."""

    @staticmethod
    def word(holds: Sequence[bool]) -> str:
        """'reproduced' when all hold, 'partly (k of n)' when some, else 'not reproduced'."""
        if holds and all(holds):
            return "reproduced"
        if any(holds):
            return f"partly ({sum(holds)} of {len(holds)})"
        return "not reproduced"


def verdicts(rows: Sequence[ConditionRow]) -> Verdicts | None:
    """The verdicts, when every condition of Table 5 has a row (else None: the run is incomplete)."""
    by = {r.condition: r for r in rows}
    if any(c not in by for c in TABLE5_ORDER):
        return None
    pl = by["PL"].return_mean
    target = {c: by[c].return_mean >= TARGET_RETURN and by[c].return_mean > pl for c in TARGET_CONDITIONS}
    pairs = list(itertools.pairwise(TABLE5_ORDER))
    performance = tuple(by[a].return_mean < by[b].return_mean for a, b in pairs)
    feedback = tuple(by[a].feedback_instances > by[b].feedback_instances for a, b in pairs)
    return Verdicts(target, performance, feedback)


def _number(value: float | None, digits: int = 0) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "-"
    return f"{value:,.{digits}f}"


def _percent(value: float) -> str:
    return "-" if math.isnan(value) else f"{100 * value:.0f}%"


def markdown(outcomes: Sequence[Mapping[str, Any]], conditions: Sequence[str], *, title: str) -> str:
    """The benchmark's report: the table, the paired differences to PL and the verdicts."""
    rows = condition_rows(outcomes, conditions)
    people = sorted({o["participant"] for o in outcomes})
    lines = [
        f"# {title}",
        "",
        f"{len(outcomes)} sessions of {len(people)} scripted participants. Return: the mean of each session's "
        "greedy evaluation episodes, averaged over participants, with a 95% bootstrap interval over participants.",
        "",
        "| condition | n | return | 95% interval | paper (Table 5) | feedback instances | paper | queries | "
        "passive rewards | decisions | teaching episodes | teaching return (finished episodes) | updates | "
        "labels right | passive labels right |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r.condition} | {r.participants} | {_number(r.return_mean)} | "
            f"[{_number(r.return_ci_low)}, {_number(r.return_ci_high)}] | {_number(r.paper_return)} | "
            f"{_number(r.feedback_instances)} | {_number(r.paper_feedback)} | {_number(r.queries)} | "
            f"{_number(r.passive_rewards)} | {_number(r.decisions)} | {_number(r.episodes, 1)} | "
            f"{_number(r.teaching_return_mean)} | {_number(r.updates, 1)} | {_percent(r.teacher_label_accuracy)} | "
            f"{_percent(r.passive_label_accuracy)} |"
        )
    lines += [
        "",
        "What the queries told (`session.informativeness`, over each session's teaching decisions; means over "
        "participants): EQ, AQ: queries per session; AUROC u_e: how well the epistemic uncertainty ranks the "
        "decisions where the agent's action is not the oracle's (0.5: chance); lift: P(agent wrong | queried) / "
        "P(agent wrong | not queried); EQ share: epistemic queries per decision in the session's first and last "
        "third; AQ per decision in and outside the participant's inconsistency region. '-': not measured (sessions "
        "stored before the measures, no region) or undefined.",
        "",
        "| condition | EQ | AQ | AUROC u_e | lift e | lift a | EQ share, first third | EQ share, last third | "
        "AQ / decision in region | AQ / decision outside |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r.condition} | {_number(r.epistemic_queries)} | {_number(r.aleatoric_queries)} | "
            f"{_number(r.auroc_epistemic_agent_wrong, 2)} | {_number(r.lift_epistemic, 2)} | "
            f"{_number(r.lift_aleatoric, 2)} | {_percent(r.epistemic_query_share_first_third)} | "
            f"{_percent(r.epistemic_query_share_last_third)} | {_number(r.aleatoric_query_share_region, 3)} | "
            f"{_number(r.aleatoric_query_share_outside, 3)} |"
        )
    lines += ["", "Paired differences to PL (return of the condition minus PL's, same participant):", ""]
    for condition in conditions:
        if condition == "PL":
            continue
        d = paired_difference(outcomes, condition, "PL")
        if d is not None:
            lines.append(
                f"- {condition} - PL: {_number(d.mean)} [{_number(d.ci_low)}, {_number(d.ci_high)}], "
                f"higher for {d.positive} of {d.pairs} participants"
            )
    found = verdicts(rows)
    lines.append("")
    if found is None:
        lines.append("Verdicts: incomplete (not every condition of Table 5 has a session yet).")
    else:
        for condition, met in found.target.items():
            lines.append(f"- target {condition} >= {TARGET_RETURN:,.0f} and > PL: {'met' if met else 'not met'}")
        lines.append(f"- Table 5's performance ordering: {Verdicts.word(found.performance_order)}")
        lines.append(f"- Table 5's feedback ordering: {Verdicts.word(found.feedback_order)}")
    return "\n".join(lines) + "\n"


def csv_rows(outcomes: Sequence[Mapping[str, Any]], conditions: Sequence[str]) -> list[dict[str, Any]]:
    """The table as dictionaries (one per condition) for a CSV file."""
    return [r.__dict__.copy() for r in condition_rows(outcomes, conditions)]
