"""The written report: its sections, files, links and numbers; bad input; the ``icreate analyze`` command."""

import re

import pandas as pd
import pytest

from app.cli import main
from data import NotAStoreError, StoreNotFoundError, StudyLedger, StudyStore
from data.analysis.command import default_out
from data.analysis.errors import AnalysisError
from data.analysis.figures import FIGURES
from data.analysis.report import run_analysis
from data.analysis.results import TABLES, analyze
from data.analysis.sections import render_markdown
from data.analysis.study import load_study
from study_protocol import default_config

PNG = b"\x89PNG\r\n\x1a\n"
SECTIONS = [
    "## 1. Completeness",
    "### Participants",
    "### Conditions per participant",
    "### Redone phases",
    "### Excluded data",
    "## 2. Results per condition (Table 5)",
    "## 3. Within-subject statistics",
    "### Friedman tests",
    "### Participants left out of the tests",
    "### Pairwise Wilcoxon signed-rank tests (Holm-adjusted p)",
    "## 4. Order effects",
    "### Friedman tests across positions",
    "### Means by position",
    "## 5. Figures",
    "## Files",
    "## Method",
]


def links(text):
    return re.findall(r"\]\(([^)]+)\)", text)


def section(text, heading):
    """The text under ``heading`` up to the next heading."""
    body = text.split(f"\n{heading}\n", 1)[1]
    return re.split(r"\n#{1,3} ", body, maxsplit=1)[0]


def table_row(text, first_cells):
    """The cells of the Markdown table row that starts with ``first_cells`` (exactly one such row)."""
    prefix = "| " + " | ".join(first_cells) + " |"
    (line,) = [line for line in text.splitlines() if line.startswith(prefix)]
    return [cell.strip() for cell in line.strip("|").split(" | ")][len(first_cells) :]


def test_the_report_has_every_section_in_order(known_report):
    text = known_report.report.read_text(encoding="utf-8")
    positions = [text.index(f"\n{heading}\n") for heading in SECTIONS]
    assert positions == sorted(positions)
    assert known_report.problems == ()


def test_every_table_and_figure_is_written_and_linked(known_report):
    folder = known_report.report.parent
    text = known_report.report.read_text(encoding="utf-8")
    assert sorted(p.name for p in known_report.tables) == sorted(f"{name}.csv" for name in TABLES)
    assert sorted(p.name for p in known_report.figures) == sorted(f"{name}.png" for name in FIGURES)
    for figure in known_report.figures:
        assert figure.read_bytes()[:8] == PNG
        assert "![" in text and f"(figures/{figure.name})" in text
    for target in links(text):
        assert (folder / target).is_file(), target
    assert {f"tables/{name}.csv" for name in TABLES} <= set(links(text))


def test_report_numbers_are_those_of_the_csv_files(known_report):
    text = known_report.report.read_text(encoding="utf-8")
    folder = known_report.report.parent / "tables"
    t5 = pd.read_csv(folder / "table5.csv")
    conditions = list(dict.fromkeys(t5["condition"]))
    for (group, label), rows in t5.groupby(["group", "label"], sort=False):
        cells = table_row(text, [group, label])
        for cell, row in zip(cells, rows.itertuples(index=False), strict=False):
            shown = f"{row.mean:.2f} ± {row.sd:.2f}"
            assert cell.startswith(f"**{shown}**" if row.best else shown), (label, row.condition, cell)
            assert cell.endswith(f"(n={row.n})") == (rows["n"].nunique() > 1)
    friedman = pd.read_csv(folder / "friedman.csv")
    for row in friedman.itertuples(index=False):
        cells = table_row(section(text, "### Friedman tests"), [row.label, str(row.n)])
        assert cells[0] == ("–" if pd.isna(row.chi2) else f"{row.chi2:.2f}")
        if not pd.isna(row.p_value):
            assert cells[2] == ("< 0.001" if row.p_value < 0.001 else f"{row.p_value:.3f}")
            assert cells[3] == f"{row.kendalls_w:.3f}"
        ranks = [getattr(row, f"mean_rank_{c}") for c in conditions]
        assert cells[4] == " / ".join(f"{r:.2f}" for r in ranks)


def test_pairwise_matrix_shows_the_holm_adjusted_p(known_report):
    text = known_report.report.read_text(encoding="utf-8")
    pairs = pd.read_csv(known_report.report.parent / "tables" / "wilcoxon.csv")
    performance = pairs[pairs["measure"] == "performance"]
    cells = table_row(section(text, "### Pairwise Wilcoxon signed-rank tests (Holm-adjusted p)"), ["Performance", "6"])
    expected = [("< 0.001" if p < 0.001 else f"{p:.3f}") + (" *" if p < 0.05 else "") for p in performance["p_holm"]]
    assert cells == expected


def test_the_report_is_deterministic(known_study, known_report):
    written = {path.stem: path for path in known_report.figures}
    texts, tables = [], []
    for _ in range(2):
        with StudyStore.open(known_study.path, read_only=True) as store:
            analysis = analyze(load_study(store), bin_seconds=5.0)
        texts.append(render_markdown(analysis, written))
        tables.append({name: frame.to_csv(index=False) for name, frame in analysis.tables().items()})
    assert texts[0] == texts[1] == known_report.report.read_text(encoding="utf-8")
    assert tables[0] == tables[1]
    for name, text in tables[0].items():
        assert (known_report.report.parent / "tables" / f"{name}.csv").read_text() == text, name


def test_a_one_participant_study_writes_what_it_can(study_builder, tmp_path, capsys):
    built = study_builder(tmp_path / "one.sqlite", ("P01",), simulated=False)
    assert main(["analyze", str(built.path), "--bin-seconds", "10"]) == 0
    out = default_out(built.path)
    assert out == tmp_path / "one-analysis"
    captured = capsys.readouterr()
    assert f"report: {out / 'report.md'}" in captured.out
    (warning,) = captured.err.splitlines()
    problem = warning.removeprefix("icreate analyze: warning: ")
    assert problem.startswith("statistics need at least 2 complete participants") and "has 1 (P01)" in problem
    text = (out / "report.md").read_text(encoding="utf-8")
    assert f"- {problem}" in text and "Time bins of 10 s" in text
    assert table_row(section(text, "### Friedman tests"), ["SUS", "1"])[-1] == (
        "needs at least 2 complete participants, got 1"
    )
    t5 = pd.read_csv(out / "tables" / "table5.csv")
    sus = t5[t5["measure"] == "sus_score"]
    assert (sus["n"] == 1).all() and sus["sd"].isna().all()
    cells = table_row(text, ["subjective", "SUS"])
    assert [c.strip("*") for c in cells[:5]] == [f"{m:.2f}" for m in sus["mean"]]
    assert sorted(p.name for p in (out / "figures").iterdir()) == sorted(f"{name}.png" for name in FIGURES)
    assert pd.read_csv(out / "tables" / "wilcoxon.csv").empty


def test_an_empty_study_writes_the_report_and_says_why_there_are_no_statistics(tmp_path):
    path = tmp_path / "empty.sqlite"
    StudyStore.create(path, default_config(), sync_interval_s=None).close()
    files = run_analysis(path, tmp_path / "out")
    assert files.problems[0] == "the study has no participants yet"
    assert "has 0:" in files.problems[1]
    text = files.report.read_text(encoding="utf-8")
    assert "_No participants._" in text and "## 2. Results per condition (Table 5)" in text
    assert table_row(text, ["subjective", "SUS"])[:5] == ["–"] * 5
    assert files.figures == ()
    assert "_No steps of teaching episodes: no curve._" in text


def test_a_store_of_simulated_runs_is_not_a_study(tmp_path, capsys):
    path = tmp_path / "sim.sqlite"
    with StudyStore.create(path, None, sync_interval_s=None) as store:
        StudyLedger(store).add_simulated_participant("sim")
    out = tmp_path / "out"
    assert main(["analyze", str(path), "--out", str(out)]) == 0
    captured = capsys.readouterr()
    assert "warning:" in captured.err and "holds no study configuration" in captured.err
    text = (out / "report.md").read_text(encoding="utf-8")
    assert "# Study analysis: no study configuration" in text and "holds no study configuration" in text
    exclusions = pd.read_csv(out / "tables" / "exclusions.csv")
    assert exclusions["participant_id"].tolist() == ["sim"]


def test_a_file_that_is_not_a_store_gives_one_clear_error(tmp_path, capsys):
    path = tmp_path / "notes.sqlite"
    path.write_text("not a database")
    with pytest.raises(NotAStoreError, match="is not a study store"):
        run_analysis(path, tmp_path / "out")
    assert main(["analyze", str(path)]) == 2
    assert "icreate analyze: error:" in capsys.readouterr().err
    with pytest.raises(StoreNotFoundError):
        run_analysis(tmp_path / "missing.sqlite", tmp_path / "out")
    assert not (tmp_path / "out").exists()


def test_the_bin_width_is_checked(known_study, tmp_path, capsys):
    with pytest.raises(AnalysisError, match="seconds > 0, got -1"):
        run_analysis(known_study.path, tmp_path, bin_seconds=-1)
    with pytest.raises(SystemExit):
        main(["analyze", str(known_study.path), "--bin-seconds", "0"])
    assert "expected a number of seconds > 0" in capsys.readouterr().err


def test_figures_of_an_earlier_run_without_data_now_are_removed(tmp_path):
    stale = tmp_path / "figures" / "uncertain_ratio.png"
    stale.parent.mkdir()
    stale.write_bytes(PNG)
    empty = tmp_path / "empty.sqlite"
    StudyStore.create(empty, default_config(), sync_interval_s=None).close()
    run_analysis(empty, tmp_path)
    assert not stale.exists()


def test_performance_uses_the_last_episodes_option(known_study, formulas):
    with StudyStore.open(known_study.path, read_only=True) as store:
        measures = load_study(store, last_episodes=1).measures
    row = measures[(measures["participant_id"] == "P01") & (measures["condition"] == "EQ")].iloc[0]
    i, j = 0, formulas.CONDITIONS.index("EQ")  # EQ has no evaluation episodes: the last recorded one counts
    assert formulas.evaluation_returns(i, j) == []
    n = formulas.n_steps(i, j)
    last = (n - 1) // formulas.EPISODE_STEPS
    if n % formulas.EPISODE_STEPS and formulas.cut_episode(i, j):
        last -= 1
    assert (row["performance"], row["performance_source"]) == (formulas.episode_return(i, j, last), "last_episodes")


def test_an_output_folder_that_cannot_be_written_is_named(tmp_path):
    empty = tmp_path / "empty.sqlite"
    StudyStore.create(empty, default_config(), sync_interval_s=None).close()
    blocked = tmp_path / "blocked"
    blocked.write_text("a file where the folder should go")
    with pytest.raises(AnalysisError, match=f"cannot write the report to {blocked}"):
        run_analysis(empty, blocked)


def test_a_session_outside_the_frame_budget_is_listed_for_the_experimenter(study_builder, known_report, tmp_path):
    from data import EventRecord, StudyStore
    from data.analysis.report import run_analysis

    assert "Sessions outside the frame budget" not in known_report.report.read_text(encoding="utf-8")
    built = study_builder(tmp_path / "study.sqlite", ("P01", "P02"), simulated=False)
    with StudyStore.open(built.path) as store:
        session = next(s for s in store.sessions("P02") if s.kind == "teaching")
        late = {"frames": 9000, "missed_share": 0.031, "longest_frame_s": 0.52, "within_budget": False}
        store.log_event(EventRecord("frame_timing", 2e9, "P02", session.session_id, payload=late))
    text = run_analysis(built.path, tmp_path / "report").report.read_text(encoding="utf-8")
    section = text[text.index("### Sessions outside the frame budget") :]
    assert f"| P02 | {session.session_id} | {session.condition} | 9000 | 3.10% | 0.520 |" in section
