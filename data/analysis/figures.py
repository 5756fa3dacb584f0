"""The report's figures as PNG files, drawn with matplotlib's Agg canvas (no pyplot, no display, no global state).

- ``plot_curves``: one panel per series, one line per condition over session
  time, with the curve's band (+-1 SD across sessions clipped to the values the
  measure can take: ``band_low`` / ``band_high`` of ``timeseries.condition_curves``;
  uncertain-state ratio as in the paper's Fig. 6/7; feedback per minute by kind);
- ``plot_learning_curves``: one panel per condition, each session's episode
  returns over session time (thin) and the condition's binned mean (thick);
- ``plot_distributions``: one panel per measure, a box plot per condition with
  every participant's value as a point.

Each function draws exactly the frame it is given (the same frame is written as
the figure's CSV) and returns the path written, or None when there is nothing to draw.
``draw_figures`` draws every figure of the report (``FIGURES``) from an ``Analysis``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from data.analysis.measures import Measure
from data.analysis.results import Analysis
from data.analysis.timeseries import FEEDBACK_SERIES

DPI = 110
FIGURES = ("uncertain_ratio", "feedback_rate", "learning_curves", "questionnaires", "objective_measures")
UNCERTAINTY_TITLES = {"epistemic": "epistemic (u_e > th_e)", "aleatoric": "aleatoric (u_a > th_a)", "any": "either"}
FEEDBACK_TITLES = {
    "corrections": "corrections",
    "rewards": "rewards",
    "punishments": "punishments",
    "passive_rewards": "passive rewards",
    "queries": "queries",
}


def condition_colors(conditions: Sequence[str]) -> dict[str, str]:
    """A fixed colour per condition (matplotlib's tab10 cycle in condition order)."""
    return {c: f"C{i % 10}" for i, c in enumerate(conditions)}


def _grid(n: int, columns: int) -> tuple[int, int]:
    columns = max(1, min(columns, n))
    return (n + columns - 1) // columns, columns


def _panels(n: int, panel_width: float, extra_height: float, **subplots: bool) -> tuple[Figure, np.ndarray]:
    """A figure of ``n`` panels (``panel_width`` x 3 inches each) in rows of at most five, flattened."""
    rows, columns = _grid(n, 5)
    figure = Figure(figsize=(panel_width * columns, 3.0 * rows + extra_height), layout="constrained")
    return figure, figure.subplots(rows, columns, squeeze=False, **subplots).ravel()


def _finish(figure: Figure, axes: np.ndarray, used: int, title: str, path: Path) -> Path:
    """Hide the panels beyond the first ``used``, title the figure and write it to ``path``."""
    for ax in axes[used:]:
        ax.set_visible(False)
    figure.suptitle(title)
    return _save(figure, path)


def _save(figure: Figure, path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    FigureCanvasAgg(figure)
    figure.savefig(path, dpi=DPI)
    return path


def curves_figure(
    curves: pd.DataFrame, conditions: Sequence[str], series: Mapping[str, str], *, ylabel: str, title: str
) -> Figure | None:
    """The figure of ``plot_curves`` (None without data), not yet written."""
    if curves.empty:
        return None
    colors = condition_colors(conditions)
    figure, axes = _panels(len(series), 3.6, 0.6)
    for ax, (name, panel_title) in zip(axes, series.items(), strict=False):
        panel = curves[curves["series"] == name]
        for condition in conditions:
            line = panel[panel["condition"] == condition].sort_values("bin")
            if line.empty:
                continue
            x = (line["start_min"] + line["end_min"]).to_numpy(dtype=float) / 2
            mean = line["mean"].to_numpy(dtype=float)
            low, high = line["band_low"].to_numpy(dtype=float), line["band_high"].to_numpy(dtype=float)
            ax.plot(x, mean, marker="o", markersize=3, color=colors[condition], label=condition)
            ax.fill_between(x, low, high, color=colors[condition], alpha=0.12, linewidth=0)
        ax.set_title(panel_title)
        ax.set_xlabel("session time (min)")
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
    handles, labels = axes[0].get_legend_handles_labels()
    if handles:
        figure.legend(handles, labels, loc="outside lower center", ncols=len(labels))
    for ax in axes[len(series) :]:
        ax.set_visible(False)
    figure.suptitle(title)
    return figure


def plot_curves(
    curves: pd.DataFrame,
    conditions: Sequence[str],
    series: Mapping[str, str],
    *,
    ylabel: str,
    title: str,
    path: Path,
) -> Path | None:
    """Lines of ``mean`` over bin centres (minutes) with their band, one panel per ``series`` key (titled by its value).

    ``curves`` is a ``timeseries.condition_curves`` frame; the band drawn is its ``band_low`` .. ``band_high``.
    """
    figure = curves_figure(curves, conditions, series, ylabel=ylabel, title=title)
    return None if figure is None else _save(figure, path)


def plot_learning_curves(
    episode_table: pd.DataFrame, curves: pd.DataFrame, conditions: Sequence[str], *, path: Path
) -> Path | None:
    """Per condition: each session's teaching-episode returns (thin) and the binned mean over sessions (thick)."""
    if episode_table.empty:
        return None
    colors = condition_colors(conditions)
    figure, axes = _panels(len(conditions), 3.4, 0.4, sharey=True)
    for ax, condition in zip(axes, conditions, strict=False):
        mine = episode_table[episode_table["condition"] == condition]
        for _, session in mine.groupby("session_id"):
            session = session.sort_values("end_s")
            ax.plot(
                session["end_s"] / 60.0, session["episode_return"], color=colors[condition], alpha=0.3, linewidth=0.8
            )
        line = curves[curves["condition"] == condition].sort_values("bin")
        if not line.empty:
            x = (line["start_min"] + line["end_min"]).to_numpy(dtype=float) / 2
            ax.plot(x, line["mean"], color=colors[condition], linewidth=2.2, marker="o", markersize=3)
        ax.set_title(condition)
        ax.set_xlabel("session time (min)")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("episode return")
    return _finish(figure, axes, len(conditions), "Learning curves: teaching-episode returns over session time", path)


def plot_distributions(
    measures: pd.DataFrame, conditions: Sequence[str], rows: Sequence[Measure], *, title: str, path: Path
) -> Path | None:
    """A box plot per condition with every value as a point, one panel per measure of ``rows``."""
    panels = [m for m in rows if pd.to_numeric(measures[m.column], errors="coerce").notna().any()]
    if not panels:
        return None
    colors = condition_colors(conditions)
    figure, axes = _panels(len(panels), 3.2, 0.4)
    for ax, measure in zip(axes, panels, strict=False):
        groups = [
            pd.to_numeric(measures.loc[measures["condition"] == c, measure.column], errors="coerce").dropna()
            for c in conditions
        ]
        positions = [i + 1 for i, g in enumerate(groups) if len(g)]
        ax.boxplot(
            [g.to_numpy() for g in groups if len(g)],
            positions=positions,
            widths=0.5,
            showfliers=False,
            medianprops={"color": "black"},
        )
        for i, (condition, values) in enumerate(zip(conditions, groups, strict=True), start=1):
            offsets = np.linspace(-0.15, 0.15, len(values)) if len(values) > 1 else np.zeros(len(values))
            ax.scatter(i + offsets, values, s=12, color=colors[condition], zorder=3)
        ax.set_xticks(range(1, len(conditions) + 1), list(conditions))
        ax.set_xlim(0.4, len(conditions) + 0.6)
        ax.set_title(measure.label)
        ax.grid(alpha=0.3, axis="y")
    return _finish(figure, axes, len(panels), title, path)


def draw_figures(analysis: Analysis, directory: Path) -> dict[str, Path | None]:
    """Every figure of ``FIGURES`` into ``directory`` (None for those without data)."""
    conditions = analysis.data.conditions
    return {
        "uncertain_ratio": plot_curves(
            analysis.uncertain_curves,
            conditions,
            UNCERTAINTY_TITLES,
            ylabel="uncertain-state ratio",
            title="Uncertain-state ratio over session time",
            path=directory / "uncertain_ratio.png",
        ),
        "feedback_rate": plot_curves(
            analysis.feedback_curves,
            conditions,
            {s: FEEDBACK_TITLES[s] for s in FEEDBACK_SERIES},
            ylabel="per minute",
            title="Feedback per minute by kind",
            path=directory / "feedback_rate.png",
        ),
        "learning_curves": plot_learning_curves(
            analysis.episode_times, analysis.learning_curves, conditions, path=directory / "learning_curves.png"
        ),
        "questionnaires": _distributions(
            analysis, "subjective", "Questionnaire scores per condition", directory / "questionnaires.png"
        ),
        "objective_measures": _distributions(
            analysis, "objective", "Objective measures per condition", directory / "objective_measures.png"
        ),
    }


def _distributions(analysis: Analysis, group: str, title: str, path: Path) -> Path | None:
    """The distributions of the measures of ``group`` per condition (None without measures or conditions)."""
    rows = [m for m in analysis.measure_rows if m.group == group]
    if not (rows and analysis.data.conditions):
        return None
    return plot_distributions(analysis.data.measures, analysis.data.conditions, rows, title=title, path=path)
