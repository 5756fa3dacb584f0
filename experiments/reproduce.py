"""``icreate reproduce table1|table2|table3|table4|fig6``: the paper's simulated-teacher evidence.

Runs every row of a table over the seeds (see ``experiments.sweep``), then writes
``<out>/<table>.md``: our Return (mean +- std over seeds) and Episodes (mean)
beside the paper's, with the definitions of ``experiments.metrics``; and
``<out>/<table>.csv`` with the same numbers. ``fig6`` plots the uncertain-state
ratios per episode of ICREATe on CartPole with and without mistakes in AQ
(the runs of Table 1 rows 15 and 16, reused if they exist). ``fig7`` plots the
normalised objective over teaching time of ICREATe on the MuJoCo robot tasks.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace
from functools import partial
from pathlib import Path

import numpy as np

from data.analysis import markdown
from experiments.claims import (
    ALPHA,
    CLAIMS,
    evaluate_claims,
    fig6_shape,
    mixed_episode_share,
    smallest_holm_p,
    smallest_p,
)
from experiments.evidence import row_evidence
from experiments.metrics import convergence_episode, final_return, trailing_mean
from experiments.run import RunResult, RunSpec, task_teacher
from experiments.sweep import load_finished, run_sweep, stored_run
from experiments.tables import TABLES, Table, TableRow
from tasks import get_task

TARGETS = (*TABLES, "fig6", "fig7", "claims")

FIG6_ROWS = {"table1": (15, 16), "table2": (7, 8)}
"""The rows Fig. 6 is drawn from: ICREATe C+E with and without mistakes in AQ, on CartPole and on Skiing."""

ROBOT_TASKS = ("box_pushing", "goalkeeper", "pendulum_1d", "pendulum_2d")
"""The MuJoCo versions of the paper's robot tasks (Sect. 4.1.3, Fig. 7)."""


def table_on_task(table: Table, task: str | None) -> Table:
    """``table`` with its runs on ``task``, a variant of the table's game with the same actions (e.g.
    ``pong_decoded`` for table3, protocol change 6); ``table`` itself when ``task`` is None or its own."""
    if task is None or task == table.task:
        return table
    variant, own = get_task(task), get_task(table.task)
    if variant.action_names != own.action_names:
        raise ValueError(
            f"--task must be a variant of {table.name}'s task {table.task!r} with its actions "
            f"{', '.join(own.action_names)}; {task!r} has {', '.join(variant.action_names)}"
        )
    return replace(table, task=task)


def row_spec(
    table: Table,
    row: TableRow,
    seed: int,
    *,
    episodes: int | None,
    evaluation_episodes: int,
    teacher: Mapping[str, object] | None = None,
    learner_settings: Mapping[str, object] | None = None,
    profile: str = "regularised",
) -> RunSpec:
    """The run of ``row`` with ``seed``; ``episodes`` overrides the task's feedback episodes,
    ``teacher`` any other ``TeacherConfig`` field the row does not fix (``model`` included),
    ``learner_settings`` fields of ``LearnerSettings`` on top of the learner ``profile`` and of the
    table's th_a (``Table.aleatoric_threshold``)."""
    overrides = dict(teacher or {}) | {
        "correction_share": row.correction_share,
        "no_mistakes_in_aq": row.no_mistakes_in_aq,
        "rate_multiplier": row.rate_multiplier,
    }
    if episodes is not None:
        overrides["feedback_episodes"] = episodes
    return RunSpec(
        task=table.task,
        method=row.method,
        seed=seed,
        teacher=task_teacher(table.task, **overrides),
        evaluation_episodes=evaluation_episodes,
        learner_settings=tuple(
            sorted(({"aleatoric_threshold": table.aleatoric_threshold} | dict(learner_settings or {})).items())
        ),
        label=f"{table.name}-{row.number}",
        profile=profile,
    )


@dataclass(frozen=True)
class RowSummary:
    """Our numbers for one row, over seeds."""

    row: TableRow
    returns: tuple[float, ...]
    episodes: tuple[int, ...]
    evidence: Mapping[str, float]
    """``experiments.evidence.row_evidence``: feedback and query shares, label accuracies, the CI."""

    @property
    def return_mean(self) -> float:
        return float(np.mean(self.returns))

    @property
    def return_std(self) -> float:
        return float(np.std(self.returns))

    @property
    def episodes_mean(self) -> float:
        return float(np.mean(self.episodes))


def summarize(row: TableRow, results: Sequence[RunResult]) -> RowSummary:
    """Return, Episodes and evidence of every seed's run of ``row``."""
    returns = tuple(final_return(r.teaching_returns, r.evaluation_returns) for r in results)
    return RowSummary(
        row, returns, tuple(convergence_episode(r.teaching_returns) for r in results), row_evidence(results, returns)
    )


def _percent(value: float) -> str:
    return "n/a" if math.isnan(value) else f"{100 * value:.0f}%"


def _measure(value: float, text: str = "{:.2f}") -> str:
    """A measure of the queries' informativeness; '-' when the runs have none (stored before it, or undefined)."""
    return "-" if math.isnan(value) else text.format(value)


def _query_shift(e: Mapping[str, float]) -> str:
    """The epistemic query share of the runs' first tenth -> last quarter ('-' when unknown)."""
    first, last = e["epistemic_query_share_first_tenth"], e["epistemic_query_share_last_quarter"]
    return "-" if math.isnan(first) and math.isnan(last) else f"{_percent(first)} -> {_percent(last)}"


def _passive(s: RowSummary) -> str:
    labels = s.evidence["passive_labels"]
    return f"{labels:.0f} ({_percent(s.evidence['passive_label_accuracy'])})" if labels else "0"


def markdown_table(
    table: Table, summaries: Sequence[RowSummary], seeds: int, episodes: int, setting: RunSpec | None = None
) -> str:
    """The table with our Return and Episodes beside the paper's, and the evidence of each row."""
    how = ""
    if setting is not None:
        t = setting.teacher
        how = (
            f" Teacher model '{t.model}', feedback on {100 * t.feedback_rate:.0f}% of the steps, "
            f"{t.mistakes_in_words}; learner profile '{setting.profile}'"
            + (f", settings {dict(setting.learner_settings)}" if setting.learner_settings else "")
            + "."
        )
    headers = [
        "#", "Method", "Feedback", "No mistakes in AQ", "Return (ours)", "95% CI", "Episodes (ours)", "Return (paper)",
        "Episodes (paper)", "feedback / step", "queries / step", "teacher labels right", "passive labels (right)",
        "AUROC u_e", "lift e", "EQ share 1st tenth -> last quarter",
    ]  # fmt: skip
    rows = []
    for s in summaries:
        r, e = s.row, s.evidence
        rows.append(
            [
                r.number, r.name, r.feedback, "x" if r.no_mistakes_in_aq else "",
                f"{s.return_mean:.1f} ± {s.return_std:.1f}", f"{e['return_ci_low']:.1f} to {e['return_ci_high']:.1f}",
                f"{s.episodes_mean:.0f}", f"{r.paper_return:g}", f"{r.paper_episodes:g}",
                f"{e['feedback_share']:.3f}", f"{e['query_share']:.2f}", _percent(e["teacher_label_accuracy"]),
                _passive(s), _measure(e["auroc_epistemic_agent_wrong"]), _measure(e["lift_epistemic"]), _query_shift(e),
            ]  # fmt: skip
        )
    lines = [f"{table.name} ({table.task}): {seeds} seed(s), {episodes} teaching episodes per run.{how}", ""]
    lines += markdown.markdown_table(headers, rows)
    lines += [
        "",
        "Return: mean over seeds (± std) of the mean return of 5 episodes of the greedy policy after teaching, "
        "without feedback; 95% CI: percentile bootstrap of that mean over seeds.",
        "Episodes: mean over seeds of the first teaching episode at which the 5-episode trailing mean return covered "
        "90% of the way from the first episode's return to the run's best trailing mean.",
        "feedback / step, queries / step: teacher labels and queried steps per teaching step; teacher labels right: "
        "the share that agrees with the oracle where it lands; passive labels: per run, with the share whose action "
        "is the oracle's (`experiments.evidence`).",
        "AUROC u_e: how well the epistemic uncertainty ranks the steps where the agent's action is not the oracle's "
        "(0.5: no better than chance); lift e: P(agent wrong | epistemic query) / P(agent wrong | no epistemic "
        "query); EQ share: epistemic queries per step in the first tenth and the last quarter of the teaching steps; "
        "means over the seeds that have them (`session.informativeness`), '-' for runs stored before them or "
        "undefined (no epistemic query, or every step queried).",
    ]
    return "\n".join(lines) + "\n"


def claims_markdown(name: str, comparisons: Sequence[dict], verdicts: Sequence[dict]) -> str:
    """The claims file: each claim's verdict, then every paired comparison (``experiments.claims``)."""
    lines = [
        f"Claims of the paper tested on {name} (`experiments.claims`).",
        "",
        "| claim | verdict | comparisons holding | A's mean ahead (descriptive) |",
    ]
    lines.append("|---|---|---|---|")
    for v in verdicts:
        extra = f", {v['reversed']} reversed" if v["reversed"] else ""
        lines.append(
            f"| ({v['claim']}) {v['text']} | {v['verdict']} | {v['hold']} of {v['comparisons']}{extra} | "
            f"{v['ahead']} of {v['comparisons']} |"
        )
    if comparisons:
        lines += ["", power_statement(comparisons)]
    lines += [
        "",
        "| claim | row A > row B | pairs | mean A | mean B | rank-biserial r | p | p (Holm) | outcome |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for c in comparisons:
        lines.append(
            f"| ({c['claim']}) | {c['better_row']} > {c['worse_row']} | {c['pairs']} | {c['mean_better']:.1f} | "
            f"{c['mean_worse']:.1f} | {c['rank_biserial']:+.2f} | {c['p_value']:.3g} | {c['p_holm']:.3g} | {c['outcome']} |"
        )
    lines += [
        "",
        "Wilcoxon signed-rank, two-sided, exact, on the Returns of runs with the same seed; Holm over the table's "
        "comparisons; holds = A better at Holm p < 0.05.",
    ]
    return "\n".join(lines) + "\n"


def power_statement(comparisons: Sequence[dict]) -> str:
    """What the table's seeds allow: the smallest Holm-adjusted p of its comparisons (``experiments.claims``)."""
    pairs = max(c["pairs"] for c in comparisons)
    floor = smallest_holm_p(pairs, len(comparisons))
    text = (
        f"Power: with {pairs} pairs the smallest two-sided exact p is {smallest_p(pairs):.3g}, and Holm over "
        f"{len(comparisons)} comparisons makes the smallest adjusted p {floor:.3g}"
    )
    if floor >= ALPHA:
        return text + (
            ": **no comparison can hold at this number of seeds, whatever the Returns**; a verdict of "
            "'not reproduced' here means the test could not decide (the direction is in r and the means)."
        )
    return text + "."


def _stored_rows(
    table: Table, rows: Sequence[TableRow], seeds: int, out_dir: Path | str, spec_of: Callable[..., RunSpec]
) -> dict[int, list[RunResult]]:
    """The runs of the ``rows`` whose ``seeds`` runs with these settings are all stored in ``out_dir``.

    A table run with ``--rows`` rewrites the table's files; without this they would keep only the rows
    of that command and drop the rows an earlier command finished. Nothing is run here; a row with a
    missing or differently-set run is left out.
    """
    found = {}
    for row in rows:
        stored = [load_finished(Path(out_dir), spec_of(table, row, seed)) for seed in range(seeds)]
        if all(result is not None for result in stored):
            found[row.number] = stored
    return found


def row_label(row: TableRow) -> str:
    """'ICREATe (C+E, no mistakes in AQ)': the method, its feedback and the AQ setting of a row."""
    aq = ", no mistakes in AQ" if row.no_mistakes_in_aq else ""
    return f"{row.name} ({row.feedback}{aq})"


def learning_curves(table: Table, runs: Mapping[int, Sequence[RunResult]], path: Path) -> Path:
    """``<table>-curves.png``: per row, the teaching episodes' return (mean over seeds, the band one
    std) and the greedy evaluation after teaching (our Return, a dot) beside the paper's (dashed)."""
    plt = _pyplot()
    numbers = sorted(runs)
    columns = min(4, len(numbers))
    lines = math.ceil(len(numbers) / columns)
    figure, axes = plt.subplots(lines, columns, figsize=(3.2 * columns, 2.4 * lines), sharey=True, squeeze=False)
    by_number = {r.number: r for r in table.rows}
    for axis, number in zip(axes.flat, numbers, strict=False):
        row, chunk = by_number[number], runs[number]
        curves = np.array([r.teaching_returns for r in chunk], dtype=float)
        mean, std = curves.mean(0), curves.std(0)
        x = np.arange(1, len(mean) + 1)
        axis.plot(x, mean, lw=1)
        axis.fill_between(x, mean - std, mean + std, alpha=0.2)
        ours = np.mean([final_return(r.teaching_returns, r.evaluation_returns) for r in chunk])
        axis.plot([len(mean) + 1], [ours], "o", ms=4, label="ours, greedy")
        axis.axhline(row.paper_return, ls="--", lw=0.8, color="grey", label="paper")
        axis.set_title(f"{number}. {row_label(row)}", fontsize=7)
        axis.tick_params(labelsize=6)
    for axis in list(axes.flat)[len(numbers) :]:
        axis.axis("off")
    axes.flat[0].legend(fontsize=6)
    figure.supxlabel("teaching episode", fontsize=8)
    figure.supylabel("return", fontsize=8)
    return _write(plt, figure, path)


def reproduce_table(
    name: str,
    out_dir: Path | str,
    *,
    seeds: int = 5,
    episodes: int | None = None,
    evaluation_episodes: int = 5,
    workers: int | None = None,
    ray_address: str | None = None,
    rows: Sequence[int] | None = None,
    teacher: Mapping[str, object] | None = None,
    learner_settings: Mapping[str, object] | None = None,
    profile: str = "regularised",
    progress: bool = True,
    task: str | None = None,
) -> Path:
    """Run and write one table (``<name>.md``, ``.csv``), its claims (``<name>-claims.md``, ``.csv``) and
    its learning curves (``<name>-curves.png``); returns the table's Markdown path. ``task`` runs the
    table's rows on a variant of its task (``table_on_task``)."""
    if name not in TABLES:
        raise ValueError(f"unknown table {name!r}; expected one of: {', '.join(TARGETS)}")
    if seeds < 1:
        raise ValueError(f"--seeds must be at least 1, got {seeds}")
    table = table_on_task(TABLES[name], task)
    chosen = [r for r in table.rows if rows is None or r.number in rows]
    if not chosen:
        raise ValueError(f"no rows selected; {name} has rows 1..{len(table.rows)}")
    spec_of = partial(
        row_spec,
        episodes=episodes,
        evaluation_episodes=evaluation_episodes,
        teacher=teacher,
        learner_settings=learner_settings,
        profile=profile,
    )
    specs = [spec_of(table, r, s) for r in chosen for s in range(seeds)]
    results = run_sweep(specs, out_dir, workers=workers, ray_address=ray_address, progress=progress)
    runs = {r.number: results[i * seeds : (i + 1) * seeds] for i, r in enumerate(chosen)}
    runs.update(_stored_rows(table, [r for r in table.rows if r.number not in runs], seeds, out_dir, spec_of))
    rows_by_number = {r.number: r for r in table.rows}
    by_row = [summarize(rows_by_number[number], runs[number]) for number in sorted(runs)]
    teaching = specs[0].teacher.feedback_episodes
    out_dir = Path(out_dir)
    learning_curves(table, runs, out_dir / f"{name}-curves.png")
    path = out_dir / f"{name}.md"
    path.write_text(markdown_table(table, by_row, seeds, teaching, specs[0]))
    import pandas as pd

    comparisons, verdicts = evaluate_claims(CLAIMS.get(name, ()), {s.row.number: s.returns for s in by_row})
    (out_dir / f"{name}-claims.md").write_text(claims_markdown(name, comparisons, verdicts))
    pd.DataFrame(comparisons).to_csv(out_dir / f"{name}-claims.csv", index=False)
    pd.DataFrame(
        [
            {
                "number": s.row.number,
                "method": s.row.name,
                "feedback": s.row.feedback,
                "no_mistakes_in_aq": s.row.no_mistakes_in_aq,
                "return_mean": s.return_mean,
                "return_std": s.return_std,
                "episodes_mean": s.episodes_mean,
                "paper_return": s.row.paper_return,
                "paper_episodes": s.row.paper_episodes,
                **s.evidence,
            }
            for s in by_row
        ]
    ).to_csv(out_dir / f"{name}.csv", index=False)
    return path


def run_status(
    target: str,
    out_dir: Path | str,
    *,
    seeds: int = 5,
    episodes: int | None = None,
    rows: Sequence[int] | None = None,
    teacher: Mapping[str, object] | None = None,
    learner_settings: Mapping[str, object] | None = None,
    profile: str = "regularised",
    task: str | None = None,
) -> str:
    """What of a table (or Fig. 6: Table 1's rows 15-16, or with ``task`` skiing Table 2's rows 7-8) is stored
    in ``out_dir`` with these settings (``task``: a table's rows on a variant of its task, ``table_on_task``).

    One line per row: the seeds stored and those still to run; then the total. Nothing is run or
    written. A run stored under a row's key with other settings counts as missing and is named (the
    sweep would refuse it).
    """
    if target not in (*TABLES, "fig6"):
        raise ValueError(f"the status covers the tables and fig6; expected one of: {', '.join((*TABLES, 'fig6'))}")
    if target == "fig6":
        by_task = {TABLES[name].task: name for name in FIG6_ROWS}
        if (task or "cartpole") not in by_task:
            raise ValueError(f"fig6 is drawn on {' or '.join(by_task)}, got {task!r}")
        table = TABLES[by_task[task or "cartpole"]]
        wanted = FIG6_ROWS[table.name]
    else:
        table = table_on_task(TABLES[target], task)
        wanted = rows
    chosen = [r for r in table.rows if wanted is None or r.number in wanted]
    if not chosen:
        raise ValueError(f"no rows selected; {target} has rows 1..{len(table.rows)}")
    spec_of = partial(
        row_spec, episodes=episodes, evaluation_episodes=5, teacher=teacher, learner_settings=learner_settings, profile=profile
    )
    lines, done = [f"{target} in {out_dir}: {_seeds(seeds)} per row"], 0
    for row in chosen:
        stored, other = [], []
        for seed in range(seeds):
            spec = spec_of(table, row, seed)
            found = stored_run(Path(out_dir), spec)
            if found is not None:
                (stored if found[1].spec == spec else other).append(seed)
        missing = [seed for seed in range(seeds) if seed not in stored]
        done += len(stored)
        line = f"  row {row.number:>2} {row_label(row)}: {len(stored)} of {seeds} stored"
        if missing:
            line += f"; to run: {_seed_list(missing)}"
        if other:
            line += f" ({_seed_list(other)} {'is' if len(other) == 1 else 'are'} stored with other settings)"
        lines.append(line)
    total = len(chosen) * seeds
    lines.append(f"  {done} of {total} runs stored" + ("; complete" if done == total else f"; {total - done} to run"))
    return "\n".join(lines) + "\n"


def _seed_list(seeds: Sequence[int]) -> str:
    """'seed 3', 'seeds 0, 1, 2'."""
    return f"seed{'s' if len(seeds) > 1 else ''} {', '.join(map(str, seeds))}"


def _pyplot():
    """matplotlib's pyplot on the Agg backend (files only, no display)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _write(plt, figure, path: Path) -> Path:
    """Lay ``figure`` out, write it to ``path`` at 120 dpi and close it."""
    figure.tight_layout()
    figure.savefig(path, dpi=120)
    plt.close(figure)
    return path


def _seeds(seeds: int) -> str:
    """'1 seed', '3 seeds'."""
    return f"{seeds} seed{'s' if seeds > 1 else ''}"


def reproduce_fig6(
    out_dir: Path | str,
    *,
    seeds: int = 5,
    episodes: int | None = None,
    workers: int | None = None,
    ray_address: str | None = None,
    teacher: Mapping[str, object] | None = None,
    learner_settings: Mapping[str, object] | None = None,
    profile: str = "regularised",
    progress: bool = True,
    table: str = "table1",
) -> Path:
    """Fig. 6: uncertain-state ratios per episode, ICREATe with corrections and evaluations, with and without
    mistakes in AQ: on CartPole (``table1``, rows 15 and 16, the paper's figure) or on Skiing (``table2``,
    rows 7 and 8, the same learner and teacher on the study's game).

    Besides the PNG, ``fig6-shape.csv`` holds claim (e) per panel (``experiments.claims.fig6_shape``) and,
    per ratio, the share of the runs' teaching episodes in which it told states apart
    (``experiments.claims.mixed_episode_share``). On Skiing the files are ``fig6-table2.png`` and
    ``fig6-table2-shape.csv``; the runs are the table's own, reused when they exist.
    """
    plt = _pyplot()
    if table not in FIG6_ROWS:
        raise ValueError(f"Fig. 6 is drawn from {' or '.join(FIG6_ROWS)}, got {table!r}")
    source = TABLES[table]
    rows = [r for r in source.rows if r.number in FIG6_ROWS[table]]
    specs = [
        row_spec(
            source,
            r,
            s,
            episodes=episodes,
            evaluation_episodes=5,
            teacher=teacher,
            learner_settings=learner_settings,
            profile=profile,
        )
        for r in rows
        for s in range(seeds)
    ]
    results = run_sweep(specs, out_dir, workers=workers, ray_address=ray_address, progress=progress)
    figure, axes = plt.subplots(1, 2, figsize=(10, 3.8), sharey=True)
    shapes = []
    for axis, row, chunk in zip(axes, rows, (results[:seeds], results[seeds:]), strict=True):
        means, mixed = {}, {}
        for column, label in (("uncertain_ratio_epistemic", "epistemic"), ("uncertain_ratio_aleatoric", "aleatoric")):
            curves = np.array([[e[column] for e in r.episodes if e["teaching"]] for r in chunk])
            mean, std = curves.mean(0), curves.std(0)
            means[label] = mean
            mixed[f"{label}_mixed_share"] = mixed_episode_share(curves)
            x = np.arange(1, len(mean) + 1)
            axis.plot(x, mean, label=label)
            axis.fill_between(x, np.clip(mean - std, 0, 1), np.clip(mean + std, 0, 1), alpha=0.2)
        if len(means["aleatoric"]) >= 15:
            shapes.append({"row": row.number, "no_mistakes_in_aq": row.no_mistakes_in_aq, **fig6_shape(**means), **mixed})
        axis.set_title("no mistakes in AQ" if row.no_mistakes_in_aq else "mistakes in AQ")
        axis.set_xlabel("episode")
        axis.grid(alpha=0.3)
    axes[0].set_ylabel("uncertain states ratio")
    axes[0].legend()
    t = specs[0].teacher
    game = get_task(source.task).name.replace("_", " ").title().replace("Cartpole", "CartPole")
    figure.suptitle(
        f"ICREATe on {game}, teacher '{t.model}' {t.mistakes_in_words}, "
        f"learner '{profile}' ({_seeds(seeds)})"
    )
    stem = "fig6" if table == "table1" else f"fig6-{table}"
    if shapes:
        import pandas as pd

        pd.DataFrame(shapes).to_csv(Path(out_dir) / f"{stem}-shape.csv", index=False)
    return _write(plt, figure, Path(out_dir) / f"{stem}.png")


def normalised_objective(task: str, episode_return: float, steps: int, cap: int) -> float:
    """Fig. 7's objective in [0, 1]: success (box pushing, goalkeeper: the return is 1 on success),
    or for the pendulums 1 - time to stop / episode cap (0 = never stopped)."""
    if task.startswith("pendulum"):
        stopped = steps < cap
        return 1.0 - steps / cap if stopped else 0.0
    return float(episode_return > 0.5)


def reproduce_fig7(
    out_dir: Path | str,
    *,
    seeds: int = 3,
    episodes: int | None = None,
    workers: int | None = None,
    ray_address: str | None = None,
    progress: bool = True,
) -> Path:
    """Fig. 7 in simulation: ICREATe taught by an expert simulated teacher on each robot task.

    The paper's robot experiments had an expert teacher with a gamepad, so the
    simulated teacher here gives corrections only and makes no mistakes
    (``mistake_rate`` 0); everything else is the task's default.
    """
    plt = _pyplot()

    overrides = {"correction_share": 1.0, "mistake_rate": 0.0}
    if episodes is not None:
        overrides["feedback_episodes"] = episodes
    specs = [
        RunSpec(task, "ICREATe", seed, task_teacher(task, **overrides), 5, label=f"fig7-{task}")
        for task in ROBOT_TASKS
        for seed in range(seeds)
    ]
    results = run_sweep(specs, out_dir, workers=workers, ray_address=ray_address, progress=progress)
    figure, axis = plt.subplots(figsize=(7, 4))
    for i, task_name in enumerate(ROBOT_TASKS):
        task = get_task(task_name)
        curves, minutes = [], []
        for result in results[i * seeds : (i + 1) * seeds]:
            teaching = [e for e in result.episodes if e["teaching"]]
            values = [
                normalised_objective(task_name, e["return"], e["length"], task.max_episode_steps) for e in teaching
            ]
            curves.append(trailing_mean(np.asarray(values, dtype=float)))
            minutes.append(np.array([e["sim_seconds"] for e in teaching]) / 60.0)
        grid = np.linspace(0.0, min(m[-1] for m in minutes), 60)
        resampled = np.array([np.interp(grid, m, c) for m, c in zip(minutes, curves, strict=True)])
        axis.plot(grid, resampled.mean(0), label=task_name.replace("_", " "))
        axis.fill_between(grid, resampled.min(0), resampled.max(0), alpha=0.15)
    axis.set_xlabel("teaching time (simulated minutes)")
    axis.set_ylabel("normalised objective (5-episode mean)")
    axis.set_ylim(-0.05, 1.05)
    axis.grid(alpha=0.3)
    axis.legend()
    axis.set_title(f"ICREATe on the MuJoCo robot tasks, expert simulated teacher ({_seeds(seeds)})")
    return _write(plt, figure, Path(out_dir) / "fig7.png")
