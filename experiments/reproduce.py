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

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from experiments.metrics import convergence_episode, final_return, trailing_mean
from experiments.run import RunResult, RunSpec, task_teacher
from experiments.sweep import run_sweep
from experiments.tables import TABLE1, TABLES, Table, TableRow

TARGETS = (*TABLES, "fig6", "fig7")

ROBOT_TASKS = ("box_pushing", "goalkeeper", "pendulum_1d", "pendulum_2d")
"""The MuJoCo versions of the paper's robot tasks (Sect. 4.1.3, Fig. 7)."""


def row_spec(
    table: Table,
    row: TableRow,
    seed: int,
    *,
    episodes: int | None,
    evaluation_episodes: int,
    teacher: Mapping[str, object] | None = None,
    learner_settings: Mapping[str, object] | None = None,
) -> RunSpec:
    """The run of ``row`` with ``seed``; ``episodes`` overrides the task's feedback episodes,
    ``teacher`` any other ``TeacherConfig`` field the row does not fix, ``learner_settings``
    fields of ``LearnerSettings``."""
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
        learner_settings=tuple(sorted((learner_settings or {}).items())),
        label=f"{table.name}-{row.number}",
    )


@dataclass(frozen=True)
class RowSummary:
    """Our numbers for one row, over seeds."""

    row: TableRow
    returns: tuple[float, ...]
    episodes: tuple[int, ...]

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
    """Return and Episodes of every seed's run of ``row``."""
    return RowSummary(
        row,
        tuple(final_return(r.teaching_returns, r.evaluation_returns) for r in results),
        tuple(convergence_episode(r.teaching_returns) for r in results),
    )


def markdown_table(table: Table, summaries: Sequence[RowSummary], seeds: int, episodes: int) -> str:
    """The table with our Return and Episodes beside the paper's."""
    lines = [
        f"{table.name} ({table.task}): {seeds} seed(s), {episodes} teaching episodes per run, teacher wrong 40% of the time.",
        "",
        "| # | Method | Feedback | No mistakes in AQ | Return (ours) | Episodes (ours) | Return (paper) | Episodes (paper) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for s in summaries:
        r = s.row
        lines.append(
            f"| {r.number} | {r.name} | {r.feedback} | {'x' if r.no_mistakes_in_aq else ''} | "
            f"{s.return_mean:.1f} ± {s.return_std:.1f} | {s.episodes_mean:.0f} | {r.paper_return:g} | {r.paper_episodes:g} |"
        )
    lines += [
        "",
        "Return: mean over seeds of the mean return of 5 episodes of the greedy policy after teaching, without feedback.",
        "Episodes: mean over seeds of the first teaching episode at which the 5-episode trailing mean return covered "
        "90% of the way from the first episode's return to the run's best trailing mean.",
    ]
    return "\n".join(lines) + "\n"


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
    progress: bool = True,
) -> Path:
    """Run and write one table; returns the Markdown file's path."""
    if name not in TABLES:
        raise ValueError(f"unknown table {name!r}; expected one of: {', '.join(TARGETS)}")
    if seeds < 1:
        raise ValueError(f"--seeds must be at least 1, got {seeds}")
    table = TABLES[name]
    chosen = [r for r in table.rows if rows is None or r.number in rows]
    if not chosen:
        raise ValueError(f"no rows selected; {name} has rows 1..{len(table.rows)}")
    specs = [
        row_spec(
            table,
            r,
            s,
            episodes=episodes,
            evaluation_episodes=evaluation_episodes,
            teacher=teacher,
            learner_settings=learner_settings,
        )
        for r in chosen
        for s in range(seeds)
    ]
    results = run_sweep(specs, out_dir, workers=workers, ray_address=ray_address, progress=progress)
    by_row = [summarize(r, results[i * seeds : (i + 1) * seeds]) for i, r in enumerate(chosen)]
    teaching = specs[0].teacher.feedback_episodes
    out_dir = Path(out_dir)
    path = out_dir / f"{name}.md"
    path.write_text(markdown_table(table, by_row, seeds, teaching))
    import pandas as pd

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
                "seeds": seeds,
            }
            for s in by_row
        ]
    ).to_csv(out_dir / f"{name}.csv", index=False)
    return path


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
    progress: bool = True,
) -> Path:
    """Fig. 6: uncertain-state ratios per episode, ICREATe on CartPole, with and without mistakes in AQ."""
    plt = _pyplot()
    rows = [r for r in TABLE1.rows if r.number in (15, 16)]
    specs = [row_spec(TABLE1, r, s, episodes=episodes, evaluation_episodes=5) for r in rows for s in range(seeds)]
    results = run_sweep(specs, out_dir, workers=workers, ray_address=ray_address, progress=progress)
    figure, axes = plt.subplots(1, 2, figsize=(10, 3.8), sharey=True)
    for axis, row, chunk in zip(axes, rows, (results[:seeds], results[seeds:]), strict=True):
        for column, label in (("uncertain_ratio_epistemic", "epistemic"), ("uncertain_ratio_aleatoric", "aleatoric")):
            curves = np.array([[e[column] for e in r.episodes if e["teaching"]] for r in chunk])
            mean, std = curves.mean(0), curves.std(0)
            x = np.arange(1, len(mean) + 1)
            axis.plot(x, mean, label=label)
            axis.fill_between(x, mean - std, mean + std, alpha=0.2)
        axis.set_title("no mistakes in AQ" if row.no_mistakes_in_aq else "mistakes in AQ")
        axis.set_xlabel("episode")
        axis.grid(alpha=0.3)
    axes[0].set_ylabel("uncertain states ratio")
    axes[0].legend()
    figure.suptitle(f"ICREATe on CartPole, teacher wrong 40% of the time ({_seeds(seeds)})")
    return _write(plt, figure, Path(out_dir) / "fig6.png")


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
    from tasks import get_task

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
