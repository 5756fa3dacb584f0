"""``icreate reproduce claims``: the claims of every setting folder in one table."""

import numpy as np
import pandas as pd

from app.cli import main
from experiments.claims import TABLE1_CLAIMS, evaluate_claims, fig6_shape
from experiments.summary import claims_summary


def _setting(folder, returns, seeds):
    folder.mkdir(parents=True)
    comparisons, _ = evaluate_claims(TABLE1_CLAIMS, returns)
    pd.DataFrame(comparisons).to_csv(folder / "table1-claims.csv", index=False)
    pd.DataFrame([{"number": n, "seeds": seeds} for n in returns]).to_csv(folder / "table1.csv", index=False)


def test_the_summary_gives_each_claim_its_verdict_per_setting(tmp_path):
    better = {15: [200.0] * 10, 16: [150.0 + i for i in range(10)]}
    _setting(tmp_path / "paper-expressive", better, 10)
    _setting(tmp_path / "error_driven-expressive", {15: [100.0] * 5, 16: [100.0] * 5}, 5)
    n = 30
    shape = fig6_shape(np.linspace(1, 0, n), np.concatenate([np.linspace(0, 0.8, 10), np.linspace(0.8, 0.1, n - 10)]))
    pd.DataFrame([{"row": 16, "no_mistakes_in_aq": False, **shape, "aleatoric_mixed_share": 0.25}]).to_csv(
        tmp_path / "paper-expressive" / "fig6-shape.csv", index=False
    )
    # a fig6-shape.csv written before the share existed
    pd.DataFrame([{"row": 16, "no_mistakes_in_aq": False, **shape}]).to_csv(
        tmp_path / "error_driven-expressive" / "fig6-shape.csv", index=False
    )
    text = claims_summary(tmp_path).read_text()
    lines = [line for line in text.splitlines() if line.startswith("| (d)")]
    assert len(lines) == 2
    assert "| error_driven-expressive | table1 | 5 | not reproduced | 0 of 1 | 0.062 (cannot hold) | 15 > 16: 100.0 vs 100.0" in lines[0]
    assert "| paper-expressive | table1 | 10 | reproduced | 1 of 1 | 0.002 | 15 > 16: 200.0 vs 154.5" in lines[1]
    assert "| paper-expressive | 16 (mistakes in AQ) | 0.93 -> 0.16 (falls) | 0.00 -> peak 0.76 at episode 13" in text
    assert "rises then falls | 25% |" in text
    assert "| error_driven-expressive | 16 (mistakes in AQ) |" in text and "rises then falls | not stored |" in text


def test_claims_needs_a_results_folder(tmp_path, capsys):
    assert main(["reproduce", "claims", "--out", str(tmp_path / "missing")]) == 2
    assert "--out must be a results folder" in capsys.readouterr().err


def test_each_claim_shows_how_informative_the_queries_of_its_asking_rows_were(tmp_path):
    folder = tmp_path / "paper-bootstrapped"
    _setting(folder, {15: [200.0] * 10, 16: [150.0 + i for i in range(10)]}, 10)
    table = pd.read_csv(folder / "table1.csv")
    table["query_share"] = [0.4, 0.0]
    table["auroc_epistemic_agent_wrong"] = [0.71, np.nan]
    table["lift_epistemic"] = [1.83, np.nan]
    table["epistemic_query_share_first_tenth"] = [0.6, np.nan]
    table["epistemic_query_share_last_quarter"] = [0.2, np.nan]
    table["auroc_aleatoric_label_wrong"] = [np.nan, np.nan]
    table.to_csv(folder / "table1.csv", index=False)
    text = claims_summary(tmp_path).read_text()
    line = next(line for line in text.splitlines() if line.startswith("| (d)"))
    assert line.endswith("| 15: u_e AUROC 0.71, lift 1.83, EQ 0.60->0.20; u_a AUROC (label wrong) - |")


def test_tables_written_before_the_measures_show_a_dash(tmp_path):
    _setting(tmp_path / "paper-expressive", {15: [200.0] * 10, 16: [150.0 + i for i in range(10)]}, 10)
    line = next(line for line in claims_summary(tmp_path).read_text().splitlines() if line.startswith("| (d)"))
    assert line.endswith("| - |")
