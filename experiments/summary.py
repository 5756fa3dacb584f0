"""``icreate reproduce claims``: one table of the paper's claims over every setting of a results folder.

A results folder (``docs/results/v1``) holds one sub-folder per teacher and learner profile
(``paper-expressive``, ``error_driven-expressive``, ...), each with the tables that
``reproduce_table`` wrote (``table1.csv`` and ``table1-claims.csv``, ...) and Fig. 6's
``fig6-shape.csv``. ``claims_summary`` reads them all and writes ``claims.md`` beside them:
per claim, setting and table, the seeds behind it, the verdict (``experiments.claims.verdict``)
and every comparison with its means and Holm-adjusted p; beside it, for the claim's rows that ask
(queries on some steps), how informative their queries were (``informativeness``: the tables'
evidence columns of ``experiments.evidence``; "-" for tables written before they existed); then
Fig. 6's shape per panel. Nothing is rerun: the summary is only as complete as the folders are.
"""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from data.analysis.markdown import markdown_table
from experiments.claims import ALPHA, CLAIM_TEXTS, smallest_holm_p, verdict


def _setting_tables(folder: Path) -> list[tuple[str, pd.DataFrame, pd.DataFrame]]:
    """(table name, its rows, its comparisons) of one setting folder, by table name."""
    found = []
    for claims_file in sorted(folder.glob("*-claims.csv")):
        name = claims_file.name.removesuffix("-claims.csv")
        table_file = folder / f"{name}.csv"
        if not table_file.exists():
            continue
        try:
            comparisons = pd.read_csv(claims_file)
        except pd.errors.EmptyDataError:  # a table whose rows gave no comparison
            continue
        found.append((name, pd.read_csv(table_file), comparisons))
    return found


def _share(row, column: str) -> str:
    """A share column of ``fig6-shape.csv`` as a percentage; "not stored" for files written before it existed."""
    value = getattr(row, column, None)
    return "not stored" if value is None or pd.isna(value) else f"{100 * value:.0f}%"


def _number(value) -> str:
    return "-" if value is None or pd.isna(value) else f"{value:.2f}"


def informativeness(table: pd.DataFrame, rows: list[int]) -> str:
    """How informative the queries of ``rows`` were, for those that asked: AUROC of u_e for the agent's error,
    the lift of epistemic queries, the epistemic query share of the first tenth -> the last quarter, and the
    AUROC of u_a for the teacher's label being wrong (means over the row's seeds, ``experiments.evidence``)."""
    if "auroc_epistemic_agent_wrong" not in table.columns:
        return "-"
    parts = []
    for number in rows:
        found = table[table["number"] == number]
        if found.empty or not found.iloc[0]["query_share"] > 0:
            continue
        r = found.iloc[0]
        parts.append(
            f"{number}: u_e AUROC {_number(r['auroc_epistemic_agent_wrong'])}, lift {_number(r['lift_epistemic'])}, "
            f"EQ {_number(r['epistemic_query_share_first_tenth'])}->{_number(r['epistemic_query_share_last_quarter'])}; "
            f"u_a AUROC (label wrong) {_number(r['auroc_aleatoric_label_wrong'])}"
        )
    return "; ".join(parts) or "no row asks"


def claims_summary(root: Path | str) -> Path:
    """Write ``<root>/claims.md`` from every setting folder under ``root``; returns its path."""
    root = Path(root)
    settings = sorted(p for p in root.iterdir() if p.is_dir()) if root.is_dir() else []
    lines = [
        f"# The paper's claims in `{root}`",
        "",
        "One row per claim, setting (teacher model - learner profile) and table; `experiments.claims` defines the "
        "tests (paired Wilcoxon over seeds, Holm over a table's comparisons). Seeds: the fewest and most seeds "
        "behind the table's rows. A's mean ahead: comparisons whose mean difference points the paper's way "
        "(descriptive, no test). Smallest Holm p possible: what the table's seeds allow (2 / 2^pairs times its "
        "number of comparisons); where it is 0.05 or more no comparison can hold and the verdict could not be decided.",
        "",
        "Queries: for the claim's rows that ask, the AUROC of u_e for \"the agent's action is not the oracle's\", the "
        "lift of epistemic queries (P(agent wrong | query) / P(agent wrong | no query)), the epistemic query share of "
        "the first tenth of teaching -> its last quarter, and the AUROC of u_a for \"the teacher's label is wrong\" "
        "(`session.informativeness`; means over seeds; \"-\" for runs stored before these measures existed).",
        "",
    ]
    headers = [
        "claim", "setting", "table", "seeds", "verdict", "A's mean ahead", "smallest Holm p possible",
        "comparisons (mean A vs mean B, Holm p)", "queries",
    ]  # fmt: skip
    rows, shapes = [], []
    for folder in settings:
        for name, table, comparisons in _setting_tables(folder):
            low, high = int(table["seeds"].min()), int(table["seeds"].max())
            seeds = str(low) if low == high else f"{low}-{high}"
            floor = smallest_holm_p(int(comparisons["pairs"].max()), len(comparisons))
            possible = f"{floor:.2g}" + ("" if floor < ALPHA else " (cannot hold)")
            for claim, text in CLAIM_TEXTS.items():
                chosen = comparisons[comparisons["claim"] == claim]
                if chosen.empty:
                    continue
                detail = "; ".join(
                    f"{r.better_row} > {r.worse_row}: {r.mean_better:.1f} vs {r.mean_worse:.1f} (p {r.p_holm:.2g}, {r.outcome})"
                    for r in chosen.itertuples()
                )
                ahead = f"{int((chosen['mean_difference'] > 0).sum())} of {len(chosen)}"
                involved = sorted({int(n) for n in (*chosen["better_row"], *chosen["worse_row"])})
                rows.append(
                    [
                        f"({claim}) {text}", folder.name, name, seeds, verdict(list(chosen["outcome"])), ahead, possible,
                        detail, informativeness(table, involved),
                    ]  # fmt: skip
                )
        shape_file = folder / "fig6-shape.csv"
        if shape_file.exists():
            for r in pd.read_csv(shape_file).itertuples():
                shapes.append(
                    [
                        folder.name,
                        f"{r.row} ({'no ' if r.no_mistakes_in_aq else ''}mistakes in AQ)",
                        f"{r.epistemic_first5:.2f} -> {r.epistemic_last10:.2f} "
                        f"({'falls' if r.epistemic_falls else 'does not fall'})",
                        f"{r.aleatoric_first:.2f} -> peak {r.aleatoric_peak:.2f} at episode {r.aleatoric_peak_episode} "
                        f"-> {r.aleatoric_last10:.2f}",
                        r.aleatoric_shape,
                        _share(r, "aleatoric_mixed_share"),
                    ]
                )
    lines += markdown_table(headers, rows)
    if shapes:
        lines += [
            "",
            "(e) Fig. 6's shape (`experiments.claims.fig6_shape`; mean ratios over seeds, first 5 -> last 10 episodes; "
            "the last column: the share of teaching episodes whose aleatoric ratio is strictly between 0 and 1, "
            "`experiments.claims.mixed_episode_share`):",
            "",
            *markdown_table(
                [
                    "setting", "panel", "epistemic ratio", "aleatoric ratio", "aleatoric shape",
                    "episodes where A(s) tells states apart",
                ],  # fmt: skip
                shapes,
            ),
        ]
    path = root / "claims.md"
    root.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(lines) + "\n")
    return path
