"""The text of ``report.md``, section by section, from an ``Analysis`` (``render_markdown``).

``report.md`` holds, in order: problems (if any), the completeness report
(participants, the conditions each finished, redone phases, excluded data and
why, and the demographics summary when demographics forms are stored), Table 5
(mean +- SD per condition, best marked; median and IQR of the questionnaire
scales), the within-subject tests (Friedman with Kendall's W, who dropped out,
pairwise Wilcoxon with Holm and each pair's r = Z / sqrt(N), and the final ranking
of the conditions when rankings are stored), order effects (Friedman across
positions, means by position), the figures, the list of files and the method.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from pathlib import Path

import pandas as pd

from data.analysis.formatting import duration, fmt, fmt_mean_sd, fmt_median_iqr, fmt_p
from data.analysis.markdown import markdown_table
from data.analysis.rankings import ranking_frame
from data.analysis.results import Analysis
from data.analysis.within import MIN_COMPLETE, dropouts_frame, wilcoxon_frame


def _header(analysis: Analysis) -> list[str]:
    data = analysis.data
    meta = data.metadata
    lines = [f"# Study analysis: {data.study_name or 'no study configuration'}", ""]
    facts = [f"store `{data.store_path}`"]
    for key, label in (
        ("schema_version", "schema"),
        ("config_hash", "configuration"),
        ("package_version", "package"),
        ("git_commit", "commit"),
    ):
        if meta.get(key):
            facts.append(f"{label} `{meta[key]}`")
    lines.append("; ".join(facts) + ".")
    if data.conditions:
        lines += [
            "",
            f"Conditions (configuration order): {', '.join(data.conditions)}; questionnaires: "
            f"{', '.join(data.questionnaires)}; sessions of {fmt(data.session_minutes, 0)} min.",
        ]
    if analysis.problems:
        lines += ["", "**Problems**", ""] + [f"- {p}" for p in analysis.problems]
    return lines


def _flagged_timing(analysis: Analysis) -> list[str]:
    """The analysed sessions whose pace fell outside the frame budget or lost updates (``data.timing``)."""
    flagged = analysis.data.flagged_timing
    if not flagged:
        return []
    return [
        "",
        "### Sessions outside the frame budget",
        "",
        "Kept in every table below; judge whether the participant's experience was the condition's.",
        "",
        *markdown_table(
            ["Participant", "Session", "Condition", "Frames", "Late", "Longest (s)", "Decisions / s", "Trainer faults"],
            [
                [
                    t.participant_id,
                    t.session_id,
                    t.condition or "–",
                    t.frames,
                    f"{100 * t.missed_share:.2f}%",
                    f"{t.longest_frame_s:.3f}",
                    "–" if t.decision_rate_hz is None else f"{t.decision_rate_hz:g}",
                    t.trainer_faults,
                ]
                for t in flagged
            ],
        ),
    ]


def _completeness(analysis: Analysis) -> list[str]:
    people, status, conditions = analysis.participants, analysis.status, analysis.data.conditions
    counts = people["status"].value_counts().to_dict() if not people.empty else {}
    lines = ["", "## 1. Completeness", ""]
    lines.append(
        f"{len(people)} participant(s) ({', '.join(f'{n} {s}' for s, n in sorted(counts.items())) or 'none'}); "
        f"{len(analysis.complete_participants)} finished every condition "
        f"({', '.join(analysis.complete_participants) or 'none'})."
    )
    lines += ["", "### Participants", ""]
    if people.empty:
        lines.append("_No participants._")
    else:
        lines += markdown_table(
            ["Participant", "Index", "Order", "Status", "Finished", "Not finished"],
            [
                [
                    p.participant_id,
                    p.participant_index,
                    p.order_id,
                    p.status + (f" ({p.withdraw_reason})" if p.withdraw_reason else ""),
                    p.finished_conditions or "–",
                    p.not_finished or "–",
                ]
                for p in people.itertuples(index=False)
            ],
        )
        lines += _flagged_timing(analysis)
        lines += [
            "",
            "### Conditions per participant",
            "",
            "✓ = session and every questionnaire completed; otherwise the state of what is missing.",
            "",
        ]
        matrix = []
        for pid in people["participant_id"]:
            mine = status[status["participant_id"] == pid].set_index("condition")
            cells = []
            for c in conditions:
                if c not in mine.index:
                    cells.append("not assigned")
                    continue
                row = mine.loc[c]
                if row["finished"]:
                    cells.append(f"✓ (pos. {int(row['position'])})")
                elif row["session_status"] != "completed":
                    cells.append(f"session {row['session_status']}")
                else:
                    cells.append(f"missing: {row['questionnaires_missing'] or 'phases'}")
            matrix.append([pid, *cells])
        lines += markdown_table(["Participant", *conditions], matrix)
    lines += ["", "### Redone phases", ""]
    if analysis.redone.empty:
        lines.append("_No phase was begun more than once._")
    else:
        lines += markdown_table(
            ["Participant", "Phase", "Attempts", "Completed"],
            [
                [r.participant_id, r.phase_id, r.attempts, "yes" if r.completed else "no"]
                for r in analysis.redone.itertuples(index=False)
            ],
        )
    lines += ["", "### Excluded data", ""]
    excluded = analysis.data.exclusions
    if excluded.empty:
        lines.append("_Nothing stored is left out._")
    else:
        lines += markdown_table(
            ["Participant", "Condition", "What", "Why"],
            [[r.participant_id, r.condition or "–", r.item, r.reason] for r in excluded.itertuples(index=False)],
        )
    return lines + _demographics(analysis)


def _demographics(analysis: Analysis) -> list[str]:
    summary = analysis.demographics
    if summary is None:
        return []
    lines = [
        "",
        "### Demographics",
        "",
        "Participants per answer of each item of the demographics form (the last answer of each participant); "
        "the share is of those who answered the item.",
        "",
    ]
    rows = []
    for item, group in summary.groupby("item", sort=False):
        for first, r in enumerate(group.itertuples(index=False)):
            rows.append([item if first == 0 else "", r.answer, r.count, f"{100 * r.share:.0f}%", r.answered])
    return lines + markdown_table(["Item", "Answer", "Participants", "Share", "Answered"], rows)


def _table5(analysis: Analysis) -> list[str]:
    t5 = analysis.table5
    lines = ["", "## 2. Results per condition (Table 5)", ""]
    if not t5.conditions:
        return [*lines, "_No conditions._"]
    lines.append(
        "Mean ± SD over the participants with a value (n differs between cells when data are missing; "
        "then n is shown). **Bold**: best condition of the row (higher is better for SUS, acceptance and "
        "performance; lower for the TLX scales and the teacher's feedback; passive rewards and queries are not "
        "marked)."
    )
    lines.append("")
    table_rows = []
    for row in t5.rows:
        ns = {cell.n for cell in row.cells}
        cells = []
        for condition, cell in zip(t5.conditions, row.cells, strict=True):
            text = fmt_mean_sd(cell.mean, cell.sd)
            if condition in row.best:
                text = f"**{text}**"
            if len(ns) > 1:
                text += f" (n={cell.n})"
            cells.append(text)
        n_text = str(ns.pop()) if len(ns) == 1 else "see cells"
        table_rows.append([row.measure.group, row.measure.label, *cells, n_text, str(row.measure.direction)])
    lines += markdown_table(["", "Measure", *t5.conditions, "n", "better"], table_rows)
    sources = analysis.data.measures["performance_source"].value_counts().to_dict()
    lines += [
        "",
        "Performance: mean return of the session's evaluation episodes "
        f"({sources.get('evaluation', 0)} session(s)), else of its last {analysis.data.last_episodes} episodes "
        f"({sources.get('last_episodes', 0)} session(s); `data.exports.session_performance`). Feedback instances = "
        "corrections + rewards + punishments, counted raw over the session (Sect. 4.1.2).",
    ]
    abandoned = analysis.data.abandoned_evaluations
    if abandoned:
        lines += [
            "",
            f"The final evaluation of {len(abandoned)} session(s) was abandoned because the app ended before it was "
            f"stored (sessions {', '.join(map(str, abandoned))}; `evaluation_abandoned` events): their performance "
            "is that of their last episodes.",
        ]
    return lines + _ordinal(analysis)


def _ordinal(analysis: Analysis) -> list[str]:
    t5 = analysis.table5
    rows = [row for row in t5.rows if row.measure.group == "subjective"]
    if not rows:
        return []
    lines = [
        "",
        "### Questionnaire scales: median [Q1, Q3]",
        "",
        "The questionnaires' scales are ordinal: median and quartiles (interquartile range Q3 − Q1; quartiles "
        "interpolated linearly, type 7) beside the mean ± SD above, over the same values.",
        "",
    ]
    table_rows = []
    for row in rows:
        cells = [fmt_median_iqr(c.median, c.q1, c.q3) for c in row.cells]
        iqrs = [fmt(c.iqr) for c in row.cells]
        table_rows.append([row.measure.label, *cells, " / ".join(iqrs)])
    return lines + markdown_table(["Measure", *t5.conditions, f"IQR ({' / '.join(t5.conditions)})"], table_rows)


def _tests(analysis: Analysis) -> list[str]:
    conditions = analysis.data.conditions
    lines = ["", "## 3. Within-subject statistics", ""]
    lines.append(
        f"Friedman test across the {len(conditions)} conditions over complete blocks (participants with a value "
        f"in every condition), Kendall's W = χ² / (N (k − 1)); then two-sided Wilcoxon signed-rank tests of every "
        f"pair on the same participants, Holm-adjusted within each measure. A test needs at least {MIN_COMPLETE} "
        "complete participants."
    )
    if not analysis.tests:
        return [*lines, "", "_No tests: the study has no conditions._"]
    lines += ["", "### Friedman tests", ""]
    rows = []
    for t in analysis.tests:
        f = t.friedman
        ranks = " / ".join(fmt(r) for r in f.mean_ranks) if f else "–"
        rows.append(
            [
                t.measure.label,
                t.blocks.n,
                fmt(f.chi2 if f else math.nan),
                f.df if f else "–",
                fmt_p(f.p_value if f else math.nan),
                fmt(f.kendalls_w if f else math.nan, 3),
                ranks,
                len(t.blocks.dropouts),
                t.note or "",
            ]
        )
    lines += markdown_table(
        ["Measure", "N", "χ²", "df", "p", "W", f"mean ranks ({' / '.join(conditions)})", "dropped", "note"], rows
    )
    lines += ["", "### Participants left out of the tests", ""]
    dropouts = dropouts_frame(analysis.tests)
    if dropouts.empty:
        lines.append("_Every participant has every value: nobody is left out._")
    else:
        n_measures = len(analysis.tests)
        grouped = []
        for (pid, missing), group in dropouts.groupby(["participant_id", "missing"], sort=False):
            labels = group["label"].tolist()
            grouped.append([pid, missing, "all measures" if len(labels) == n_measures else ", ".join(labels)])
        lines += markdown_table(["Participant", "Missing", "Left out of"], grouped)
    lines += ["", "### Pairwise Wilcoxon signed-rank tests (Holm-adjusted p)", ""]
    pairs = wilcoxon_frame(analysis.tests)
    if pairs.empty:
        lines.append("_No pairwise tests (too few complete participants)._")
    else:
        names = list(dict.fromkeys(f"{a}–{b}" for a, b in zip(pairs["first"], pairs["second"], strict=True)))
        lines += markdown_table(["Measure", "N", *names], _pair_matrix(pairs, names, "p_holm", _starred_p))
        lines += [
            "",
            "\\* p < 0.05 after Holm's correction. W+, W−, Z, unadjusted p, the method and the rank-biserial "
            "correlation of every pair: [tables/wilcoxon.csv](tables/wilcoxon.csv).",
        ]
        lines += ["", "### Effect sizes of the pairwise tests (r = Z / √N)", ""]
        lines += markdown_table(["Measure", "N", *names], _pair_matrix(pairs, names, "effect_r", fmt))
        lines += [
            "",
            "Z of W+ from the tie-corrected normal approximation (zero differences dropped), N = pairs; positive "
            "when the second condition of the pair has the larger values. |r| ≈ 0.1 small, 0.3 medium, 0.5 large "
            "(Cohen's benchmarks as usually applied to r).",
        ]
    return lines + _ranking(analysis)


def _starred_p(p: float) -> str:
    """A Holm-adjusted p, starred below 0.05."""
    return fmt_p(p) + (" *" if p < 0.05 else "")


def _pair_matrix(pairs: pd.DataFrame, names: Sequence[str], column: str, cell: Callable[[float], str]) -> list[list]:
    """One row per measure (label, N, then ``cell`` of ``column`` for each pair of ``names``, NaN where missing)."""
    rows = []
    for _, group in pairs.groupby("measure", sort=False):
        by_pair = {f"{a}–{b}": v for a, b, v in zip(group["first"], group["second"], group[column], strict=True)}
        rows.append([group["label"].iloc[0], group["n"].iloc[0], *[cell(by_pair.get(n, math.nan)) for n in names]])
    return rows


def _ranking(analysis: Analysis) -> list[str]:
    result = analysis.ranking
    if result is None:
        return []
    lines = [
        "",
        "### Final ranking of the conditions",
        "",
        "Each participant ranked the conditions at the end (1 = liked best, each rank once). Mean rank over the "
        f"{result.n} complete ranking(s); Friedman test on the ranks with Kendall's W.",
        "",
    ]
    frame = ranking_frame(result)
    lines += markdown_table(
        ["", *result.conditions],
        [
            ["Mean rank", *[fmt(r) for r in frame["mean_rank"]]],
            ["Ranked first", *[str(n) for n in frame["times_first"]]],
        ],
    )
    f = result.friedman
    lines.append("")
    if f is None:
        lines.append(
            f"_No Friedman test: it needs at least 2 complete rankings and 3 conditions "
            f"(got {result.n} and {len(result.conditions)})._"
        )
    elif math.isnan(f.chi2):
        lines.append("_Every participant gave the same ranking: the Friedman statistic is undefined._")
    else:
        lines.append(
            f"Friedman: χ²({f.df}) = {fmt(f.chi2)}, p = {fmt_p(f.p_value)}, W = {fmt(f.kendalls_w, 3)}, N = {f.n}."
        )
    if result.dropped:
        lines += ["", "Rankings left out:", ""] + [f"- {pid}: {why}" for pid, why in result.dropped]
    return lines


def _order_effects(analysis: Analysis) -> list[str]:
    k = len(analysis.data.conditions)
    lines = ["", "## 4. Order effects", ""]
    if not analysis.position_tests:
        return [*lines, "_No conditions._"]
    lines.append(
        "The same Friedman test with the position in the participant's order (1 = first condition taught) in place "
        "of the condition: a difference here is a learning or fatigue effect, which the Williams design balances "
        "but does not remove."
    )
    lines += ["", "### Friedman tests across positions", ""]
    rows = []
    for t in analysis.position_tests:
        f = t.friedman
        rows.append(
            [
                t.measure.label,
                t.blocks.n,
                fmt(f.chi2 if f else math.nan),
                fmt_p(f.p_value if f else math.nan),
                fmt(f.kendalls_w if f else math.nan, 3),
                t.note or "",
            ]
        )
    lines += markdown_table(["Measure", "N", "χ²", "p", "W", "note"], rows)
    lines += ["", "### Means by position", ""]
    means = analysis.position_means
    table_rows = []
    for _, group in means.groupby("measure", sort=False):
        cells = [fmt_mean_sd(m, s) for m, s in zip(group["mean"], group["sd"], strict=True)]
        table_rows.append([group["label"].iloc[0], *cells])
    lines += markdown_table(["Measure", *[f"position {p}" for p in range(1, k + 1)]], table_rows)
    return lines


def _figure(
    lines: list[str], written: dict[str, Path | None], name: str, caption: str, tables: Sequence[str], missing: str
) -> None:
    path = written.get(name)
    links = ", ".join(f"[tables/{t}.csv](tables/{t}.csv)" for t in tables)
    if path is None:
        lines += [f"_{missing}_ (data: {links})", ""]
    else:
        lines += [f"![{caption}](figures/{path.name})", "", f"{caption} Data: {links}.", ""]


def _figures(analysis: Analysis, written: dict[str, Path | None]) -> list[str]:
    lines = [
        "",
        "## 5. Figures",
        "",
        f"Time bins of {duration(analysis.bin_seconds)} of session time; lines are means over the "
        "sessions of a condition with data in the bin, bands ± 1 SD clipped to the values a measure can take "
        "(a share between 0 and 1, a rate from 0).",
        "",
    ]
    lines += ["### Uncertain-state ratio over session time", ""]
    _figure(
        lines,
        written,
        "uncertain_ratio",
        "Share of steps whose uncertainty exceeded the agent's threshold (from each episode's uncertain "
        "ratios, weighted by steps), as in the paper's Fig. 6/7.",
        ["uncertain_ratio", "uncertain_ratio_sessions"],
        "No steps of teaching episodes: no curve.",
    )
    lines += ["### Feedback per minute by kind", ""]
    _figure(
        lines,
        written,
        "feedback_rate",
        "Corrections, rewards, punishments, passive rewards and queries per minute of session time.",
        ["feedback_rate", "feedback_rate_sessions"],
        "No steps: no curve.",
    )
    lines += ["### Learning curves", ""]
    _figure(
        lines,
        written,
        "learning_curves",
        "Teaching-episode returns at the time each episode ended: every session (thin) and the binned mean (thick).",
        ["learning_curve", "learning_curve_sessions", "learning_curve_episodes"],
        "No teaching episodes: no curve.",
    )
    lines += ["### Questionnaire scores per condition", ""]
    _figure(
        lines,
        written,
        "questionnaires",
        "SUS, acceptance and raw TLX scores: box plots with every participant's value.",
        ["measures"],
        "No questionnaire answers: no figure.",
    )
    lines += ["### Objective measures per condition", ""]
    _figure(
        lines,
        written,
        "objective_measures",
        "Performance and feedback counts per session.",
        ["measures"],
        "No analysed sessions: no figure.",
    )
    return lines


def _files(tables: Sequence[str], written: dict[str, Path | None]) -> list[str]:
    lines = ["", "## Files", ""]
    lines += [f"- [tables/{name}.csv](tables/{name}.csv)" for name in tables]
    lines += [f"- [figures/{p.name}](figures/{p.name})" for p in written.values() if p is not None]
    return lines


def _method(analysis: Analysis) -> list[str]:
    return [
        "",
        "## Method",
        "",
        "- Data: the latest completed teaching session of each participant x condition and the latest form of each "
        "questionnaire (`data.exports.scores_table`); sessions that were not completed give no counts or "
        "performance; simulated participants, practice, participants the experimenter excluded and, unless "
        "included (`--include pilot,scripted`), pilots and scripted participants are not analysed (see Excluded "
        "data).",
        "- Scores: SUS (Brooke 1996) 0-100; acceptance (Van der Laan et al. 1997) Usefulness and Satisfying -2..+2; "
        "raw TLX (Hart 2006) six scales 0-100 and their plain mean.",
        "- Wilcoxon method per pair: exact null distribution without ties or zero differences (n ≤ 50), exhaustive "
        "permutation with ties or zeros (n ≤ 13), else the tie-corrected normal approximation; zero differences "
        "are dropped (Wilcoxon's rule). Effect size r = Z / √N with Z of W+ from the tie-corrected normal "
        "approximation and N the pairs (Rosenthal 1991); Kendall's W = χ² / (N (k − 1)) for each Friedman test.",
        "- Medians and quartiles: linear interpolation between order statistics (Hyndman & Fan type 7).",
        f"- Curves: session time from each session's first decision, bins of {duration(analysis.bin_seconds)}.",
    ]


def render_markdown(analysis: Analysis, written: dict[str, Path | None]) -> str:
    """The text of report.md; ``written`` maps figure names to their files (None: not drawn)."""
    lines = _header(analysis)
    lines += _completeness(analysis)
    lines += _table5(analysis)
    lines += _tests(analysis)
    lines += _order_effects(analysis)
    lines += _figures(analysis, written)
    lines += _files(tuple(analysis.tables()), written)
    lines += _method(analysis)
    return "\n".join(lines) + "\n"
