"""``reproduce``: a table's Markdown and CSV agree with the stored runs; fig6 is drawn."""

import gzip
import json

import numpy as np
import pandas as pd
import pytest
from PIL import Image

from experiments.metrics import convergence_episode, final_return
from experiments.reproduce import reproduce_fig6, reproduce_table, row_spec, run_status, table_on_task
from experiments.tables import TABLES


def test_table_rows_report_our_numbers_beside_the_papers(tmp_path):
    path = reproduce_table("table1", tmp_path, seeds=2, episodes=2, rows=[15, 19], workers=1, progress=False)
    text = path.read_text()
    assert "| 15 | ICREATe | C+E | x |" in text and "| 19 | CEILing | C+E |  |" in text
    assert "199.5" in text and "17.85" in text  # the paper's Returns
    table = pd.read_csv(tmp_path / "table1.csv")
    for number in (15, 19):
        returns, episodes = [], []
        for seed in range(2):
            run = json.loads(gzip.decompress((tmp_path / "runs" / f"table1-{number}-seed{seed}.json.gz").read_bytes()))[
                "episodes"
            ]
            teaching = np.array([e["return"] for e in run if e["teaching"]])
            evaluation = np.array([e["return"] for e in run if not e["teaching"]])
            returns.append(final_return(teaching, evaluation))
            episodes.append(convergence_episode(teaching))
        row = table[table.number == number].iloc[0]
        assert row.return_mean == np.mean(returns) and row.episodes_mean == np.mean(episodes)
        assert f"{np.mean(returns):.1f} ± {np.std(returns):.1f}" in text


def test_fig6_is_a_png_plot(tmp_path):
    path = reproduce_fig6(tmp_path, seeds=1, episodes=2, workers=1, progress=False)
    with Image.open(path) as image:
        assert image.format == "PNG" and image.size[0] > 600


def test_fig6_on_skiing_is_drawn_from_table_2s_rows_7_and_8(tmp_path):
    path = reproduce_fig6(
        tmp_path, seeds=1, episodes=1, workers=1, progress=False, table="table2",
        learner_settings={"episode_update_steps": 5},
    )
    assert path.name == "fig6-table2.png"
    assert sorted(p.name for p in (tmp_path / "runs").iterdir()) == ["table2-7-seed0.json.gz", "table2-8-seed0.json.gz"]
    assert "fig6 in" in run_status("fig6", tmp_path, seeds=1, episodes=1, task="skiing", learner_settings={"episode_update_steps": 5})
    assert "1 of 1 stored" in run_status("fig6", tmp_path, seeds=1, episodes=1, task="skiing", learner_settings={"episode_update_steps": 5})
    with pytest.raises(ValueError, match="Fig. 6 is drawn from table1 or table2"):
        reproduce_fig6(tmp_path, seeds=1, table="table3")


@pytest.fixture(scope="module")
def fig6_command(tmp_path_factory):
    """``icreate reproduce fig6`` run once for the tests that read its output: (stdout, results folder)."""
    import contextlib
    import io

    from app.cli import main

    folder = tmp_path_factory.mktemp("fig6")
    argv = ["reproduce", "fig6", "--seeds", "1", "--episodes", "16", "--workers", "1", "--out", str(folder)]
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main(argv) == 0
    return out.getvalue(), folder


def test_the_fig6_command_prints_the_shape_of_claim_e_not_the_png(fig6_command):
    """It used to print the PNG as text and end with "error: utf-8" after the figure was written."""
    out, tmp_path = fig6_command
    assert out.startswith("row,no_mistakes_in_aq") and f"written: {tmp_path / 'fig6.png'}" in out


def test_fig6_shape_file_carries_the_mixed_episode_share_of_the_stored_runs(fig6_command):
    from experiments.claims import mixed_episode_share
    from experiments.sweep import read_result

    _, tmp_path = fig6_command
    shapes = pd.read_csv(tmp_path / "fig6-shape.csv").set_index("row")
    runs = {r.spec.key: r for r in map(read_result, (tmp_path / "runs").glob("*.json.gz"))}
    for number in (15, 16):
        run = runs[f"table1-{number}-seed0"]
        ratios = [e["uncertain_ratio_aleatoric"] for e in run.episodes if e["teaching"]]
        assert len(ratios) == 16
        assert shapes.loc[number, "aleatoric_mixed_share"] == mixed_episode_share(ratios)
        assert 0.0 <= shapes.loc[number, "epistemic_mixed_share"] <= 1.0


def test_fig7_objective_normalisation():
    from experiments.reproduce import normalised_objective

    assert normalised_objective("goalkeeper", 1.0, 20, 60) == 1.0
    assert normalised_objective("box_pushing", 0.0, 1200, 1200) == 0.0
    assert normalised_objective("pendulum_1d", -5.0, 50, 200) == 0.75  # stopped after 5 s of a 20 s cap
    assert normalised_objective("pendulum_2d", -20.0, 200, 200) == 0.0  # never stopped


@pytest.mark.slow
def test_fig7_plots_every_robot_task(tmp_path):
    from experiments.reproduce import reproduce_fig7

    path = reproduce_fig7(tmp_path, seeds=1, episodes=2, workers=1, progress=False)
    with Image.open(path) as image:
        assert image.format == "PNG"
    assert len(list((tmp_path / "runs").glob("fig7-*.json.gz"))) == 4


def test_a_table_run_with_rows_keeps_the_rows_an_earlier_command_finished(tmp_path):
    """A long table runs in row groups (``--rows 1,2`` then ``--rows 7``): each command rewrites the
    table, and it used to keep only its own rows."""
    reproduce_table("table1", tmp_path, seeds=1, episodes=2, rows=[15], workers=1, progress=False)
    reproduce_table("table1", tmp_path, seeds=1, episodes=2, rows=[19], workers=1, progress=False)
    assert sorted(pd.read_csv(tmp_path / "table1.csv").number) == [15, 19]
    text = (tmp_path / "table1.md").read_text()
    assert text.index("| 15 | ICREATe |") < text.index("| 19 | CEILing |")
    # a row needs every seed: with 2 seeds, row 15's single stored run does not make a row
    reproduce_table("table1", tmp_path, seeds=2, episodes=2, rows=[19], workers=1, progress=False)
    assert list(pd.read_csv(tmp_path / "table1.csv").number) == [19]


def test_runs_with_other_settings_are_not_a_tables_rows(tmp_path):
    reproduce_table("table1", tmp_path, seeds=1, episodes=2, rows=[15], workers=1, progress=False)
    reproduce_table("table1", tmp_path, seeds=1, episodes=3, rows=[19], workers=1, progress=False)
    assert list(pd.read_csv(tmp_path / "table1.csv").number) == [19]


def test_the_status_names_what_is_stored_and_what_is_still_to_run(tmp_path, capsys):
    from app.cli import main
    from experiments.reproduce import run_status

    reproduce_table("table1", tmp_path, seeds=1, episodes=2, rows=[15], workers=1, progress=False)
    text = run_status("table1", tmp_path, seeds=2, episodes=2, rows=[15, 19])
    assert "row 15 ICREATe (C+E, no mistakes in AQ): 1 of 2 stored; to run: seed 1\n" in text
    assert "row 19 CEILing (C+E): 0 of 2 stored; to run: seeds 0, 1\n" in text
    assert text.endswith("1 of 4 runs stored; 3 to run\n")
    assert "1 of 1 stored" in run_status("table1", tmp_path, seeds=1, episodes=2, rows=[15])
    assert run_status("table1", tmp_path, seeds=1, episodes=2, rows=[15]).endswith("; complete\n")
    other = run_status("table1", tmp_path, seeds=1, episodes=3, rows=[15])
    assert "0 of 1 stored; to run: seed 0 (seed 0 is stored with other settings)" in other
    assert "row 16" in run_status("fig6", tmp_path, seeds=1, episodes=2)
    files = sorted(p.name for p in tmp_path.rglob("*"))
    argv = ["reproduce", "table1", "--status", "--rows", "15", "--seeds", "1", "--episodes", "2", "--out", str(tmp_path)]
    argv += ["--profile", "regularised"]  # the command's default is the protocol's 'expressive'; these runs are not
    assert main(argv) == 0
    assert "1 of 1 runs stored; complete" in capsys.readouterr().out
    assert sorted(p.name for p in tmp_path.rglob("*")) == files  # nothing run or written
    with pytest.raises(ValueError, match="the status covers the tables and fig6"):
        run_status("fig7", tmp_path)


def test_a_table_draws_the_learning_curves_of_its_rows(tmp_path):
    reproduce_table("table1", tmp_path, seeds=2, episodes=3, rows=[15, 19], workers=1, progress=False)
    with Image.open(tmp_path / "table1-curves.png") as image:
        assert image.format == "PNG" and image.size[0] > 400


def test_a_table_runs_on_a_variant_of_its_task(tmp_path):
    table3 = TABLES["table3"]
    assert table_on_task(table3, None) is table3 and table_on_task(table3, "pong") is table3
    variant = table_on_task(table3, "pong_decoded")
    assert (variant.name, variant.task, variant.rows) == ("table3", "pong_decoded", table3.rows)
    assert row_spec(variant, variant.rows[1], 0, episodes=1, evaluation_episodes=1).task == "pong_decoded"
    with pytest.raises(ValueError, match="variant of table3's task 'pong' with its actions stay, fire, up"):
        table_on_task(table3, "enduro")
    status = run_status("table3", tmp_path, seeds=1, episodes=1, rows=[2], task="pong_decoded")
    assert "row  2 HG-DAgger (C): 0 of 1 stored" in status
