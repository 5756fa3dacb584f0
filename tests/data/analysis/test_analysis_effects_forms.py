"""Medians and quartiles, Wilcoxon Z and r = Z / sqrt(N), the demographics summary and the final ranking.

Known answers by hand, cross-checked with scipy.stats where it computes the same
number; and the report shows the new sections only when such forms are stored.
"""

import dataclasses
import json
import math

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from data.analysis.demographics import demographics_summary
from data.analysis.errors import AnalysisError
from data.analysis.rankings import ranking_frame, ranking_result
from data.analysis.report import write_report
from data.analysis.results import analyze
from data.analysis.sections import render_markdown
from data.analysis.stats import describe, wilcoxon_signed_rank, wilcoxon_z
from data.analysis.study import form_answers, load_study, rankings_from_orders
from data.store import StudyStore


# ---------------------------------------------------------------------- median and quartiles
def test_describe_gives_the_median_and_type_7_quartiles():
    result = describe([7.0, 1.0, float("nan"), 3.0, 5.0])  # sorted 1, 3, 5, 7
    assert result.median == pytest.approx(4.0)
    assert result.q1 == pytest.approx(2.5)  # position 0.75: 1 + 0.75 * 2
    assert result.q3 == pytest.approx(5.5)  # position 2.25: 5 + 0.25 * 2
    assert result.iqr == pytest.approx(3.0)
    odd = describe([10.0, 20.0, 30.0, 40.0, 50.0])
    assert (odd.median, odd.q1, odd.q3) == (30.0, 20.0, 40.0)
    one = describe([2.5])
    assert (one.median, one.q1, one.q3, one.iqr) == (2.5, 2.5, 2.5, 0.0)
    empty = describe([])
    assert math.isnan(empty.median) and math.isnan(empty.iqr)


# ---------------------------------------------------------------------- Wilcoxon Z and r
def test_wilcoxon_z_without_ties_by_hand_and_as_scipy():
    d = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0]
    # W+ = 36, E = 8 * 9 / 4 = 18, Var = 8 * 9 * 17 / 24 = 51
    assert wilcoxon_z(d) == pytest.approx(18 / math.sqrt(51))
    scipy_z = stats.wilcoxon(d, method="asymptotic", correction=False).zstatistic
    assert abs(wilcoxon_z(d)) == pytest.approx(abs(scipy_z))
    assert wilcoxon_z([-x for x in d]) == pytest.approx(-18 / math.sqrt(51))


def test_wilcoxon_z_with_ties_uses_the_tie_correction():
    d = [1.0, 1.0, -2.0, 3.0, 3.0, 3.0]
    # |d| ranks: 1.5, 1.5, 3, 5, 5, 5; W+ = 18; ties t = 2 and 3: sum(t^3 - t) = 6 + 24 = 30
    variance = 6 * 7 * 13 / 24 - 30 / 48
    assert wilcoxon_z(d) == pytest.approx((18 - 6 * 7 / 4) / math.sqrt(variance))
    scipy_z = stats.wilcoxon(d, method="asymptotic", correction=False).zstatistic
    assert abs(wilcoxon_z(d)) == pytest.approx(abs(scipy_z))
    assert wilcoxon_z([]) == 0.0
    assert wilcoxon_z([2.0, -2.0]) == 0.0  # W+ equals its expectation
    with pytest.raises(AnalysisError, match="non-zero"):
        wilcoxon_z([1.0, 0.0])


def test_effect_r_is_z_over_the_root_of_the_pairs_zero_differences_included():
    x = [10.0, 10.0, 10.0, 10.0, 10.0]
    y = [11.0, 12.0, 13.0, 14.0, 10.0]  # one zero difference: m = 4 non-zero, N = 5 pairs
    result = wilcoxon_signed_rank(x, y)
    z = (10 - 4 * 5 / 4) / math.sqrt(4 * 5 * 9 / 24)
    assert result.z == pytest.approx(z)
    assert result.effect_r == pytest.approx(z / math.sqrt(5))
    assert wilcoxon_signed_rank(x, x).effect_r == 0.0


# ---------------------------------------------------------------------- demographics
def test_demographics_counts_participants_per_answer_with_their_last_answer():
    long = pd.DataFrame(
        [
            ("P1", "age_band", "18-24"),
            ("P2", "age_band", "25-34"),
            ("P3", "age_band", "18-24"),
            ("P1", "gender", "woman"),
            ("P2", "gender", "prefer not to say"),
            ("P3", "gender", " "),  # left empty: not an answer
            ("P2", "age_band", "18-24"),  # P2 redid the form: the last answer counts
            ("P1", "gaming", 3),
            ("P2", "gaming", 3),
            ("P3", "gaming", None),
        ],
        columns=["participant_id", "item", "answer"],
    )
    summary = demographics_summary(long)
    assert summary.values.tolist() == [
        ["age_band", "18-24", 3, 1.0, 3],
        ["gender", "prefer not to say", 1, 0.5, 2],
        ["gender", "woman", 1, 0.5, 2],
        ["gaming", "3", 2, 1.0, 2],
    ]
    assert demographics_summary(long.iloc[:0]).empty
    with pytest.raises(AnalysisError, match="participant_id"):
        demographics_summary(long.rename(columns={"answer": "value"}))


# ---------------------------------------------------------------------- rankings
CONDITIONS = ("A", "B", "C", "D")
RANKS = {  # 1 = liked best
    "P1": (1, 2, 3, 4),
    "P2": (2, 1, 3, 4),
    "P3": (1, 3, 2, 4),
    "P4": (1, 2, 4, 3),
    "P5": (2, 1, 4, 3),
}


def rank_table(ranks):
    return pd.DataFrame(
        [(pid, c, r) for pid, row in ranks.items() for c, r in zip(CONDITIONS, row, strict=True)],
        columns=["participant_id", "condition", "rank"],
    )


def test_mean_ranks_and_friedman_on_ranks_by_hand_and_as_scipy():
    result = ranking_result(rank_table(RANKS), CONDITIONS)
    # rank sums R = 7, 9, 16, 18; N = 5, k = 4: chi2 = 12 / (N k (k + 1)) sum R^2 - 3 N (k + 1)
    assert result.mean_ranks == pytest.approx((7 / 5, 9 / 5, 16 / 5, 18 / 5))
    chi2 = 12 / (5 * 4 * 5) * (49 + 81 + 256 + 324) - 3 * 5 * 5
    assert chi2 == pytest.approx(10.2)
    assert result.friedman.chi2 == pytest.approx(chi2)
    expected = stats.friedmanchisquare(*np.array(list(RANKS.values()), dtype=float).T)
    assert result.friedman.chi2 == pytest.approx(expected.statistic)
    assert result.friedman.p_value == pytest.approx(expected.pvalue)
    assert result.friedman.kendalls_w == pytest.approx(10.2 / (5 * 3))
    assert ranking_frame(result)["times_first"].tolist() == [3, 2, 0, 0]
    assert result.dropped == ()


def test_incomplete_or_repeated_rankings_are_left_out_and_named():
    table = rank_table({**RANKS, "P6": (1, 1, 2, 3), "P7": (1, 2, 3, 4)})
    table = table[~((table["participant_id"] == "P7") & (table["condition"] == "D"))]
    extra = pd.DataFrame([("P8", c, r) for c, r in zip((*CONDITIONS, "E"), (1, 2, 3, 4, 5), strict=True)])
    extra.columns = table.columns
    result = ranking_result(pd.concat([table, extra]), CONDITIONS)
    assert result.participants == ("P1", "P2", "P3", "P4", "P5")
    assert dict(result.dropped) == {
        "P6": "expected the ranks 1..4 once each, got 1, 1, 2, 3",
        "P7": "no rank for D",
        "P8": "ranks an unknown condition E",
    }
    assert result.friedman.chi2 == pytest.approx(10.2)


def test_two_rankings_of_two_conditions_give_mean_ranks_but_no_friedman():
    two = pd.DataFrame(
        [("P1", "A", 1), ("P1", "B", 2), ("P2", "A", 2), ("P2", "B", 1)], columns=["participant_id", "condition", "rank"]
    )
    result = ranking_result(two, ("A", "B"))
    assert result.mean_ranks == (1.5, 1.5) and result.friedman is None
    empty = ranking_result(two.iloc[:0], ("A", "B"))
    assert empty.n == 0 and all(math.isnan(r) for r in empty.mean_ranks)


# ---------------------------------------------------------------------- the stored forms and the report
def section(text, heading_start):
    """The text from the heading that starts with ``heading_start`` up to the next heading."""
    body = text.split(f"\n{heading_start}", 1)[1]
    return body.split("\n#", 1)[0]


def cells(text, prefix):
    """The cells after the first one of the one table row starting with ``prefix``."""
    (line,) = [row for row in text.splitlines() if row.startswith(prefix)]
    return [c.strip() for c in line.strip().strip("|").split(" | ")][1:]


PARTICIPANTS = pd.DataFrame({"participant_id": ["P1", "P2", "S1"], "kind": ["human", "human", "scripted"]})


def test_form_answers_give_choice_labels_free_text_and_declines_in_item_order():
    answers = pd.DataFrame(
        {
            "participant_id": ["P1", "P1", "S1", "P2", "P2"],
            "instrument": ["demographics", "demographics", "demographics", "sus", "demographics"],
            "version": ["1", "1", "1", "1", "1"],
            "form_id": [1, 1, 2, 3, 4],
            "item": ["video_games", "age_band", "age_band", "q1", "age_band"],
            "value": [5, 2, 1, 4, 9],  # P2's 9 names no option: kept as stored
        }
    )
    texts = pd.DataFrame(
        {
            "form_id": [1, 4],
            "participant_id": ["P1", "P2"],
            "instrument": ["demographics", "demographics"],
            "version": ["1", "1"],
            "item": ["gender", "gender"],
            "kind": ["free_text", "free_text"],
            "text": ["woman", None],
        }
    )
    items = {"1": {"age_band": ("18-24", "25-34"), "gender": (), "video_games": tuple("abcde")}}
    got = form_answers(answers, texts, PARTICIPANTS, "demographics", items)
    assert got.values.tolist() == [
        ["P1", "age_band", "25-34"],
        ["P1", "gender", "woman"],
        ["P1", "video_games", "e"],
        ["P2", "age_band", 9],
        ["P2", "gender", "prefer not to say"],
    ]
    summary = demographics_summary(got)
    assert summary.loc[summary["item"] == "gender", "answer"].tolist() == ["prefer not to say", "woman"]
    assert form_answers(answers.iloc[:0], texts.iloc[:0], PARTICIPANTS, "demographics").empty


def test_rankings_come_from_the_stored_orders_last_form_first_rank_first():
    def order(*conditions):
        return json.dumps([{"option": c, "label": f"Teaching session {n}"} for n, c in enumerate(conditions, 1)])

    texts = pd.DataFrame(
        {
            "form_id": [1, 2, 3, 4],
            "participant_id": ["P1", "P2", "P2", "S1"],
            "instrument": ["ranking"] * 4,
            "version": ["1"] * 4,
            "item": ["conditions"] * 4,
            "kind": ["ranking"] * 4,
            "text": [order("EQ", "PL", "AQ"), order("PL", "AQ", "EQ"), order("AQ", "PL", "EQ"), order("PL", "EQ", "AQ")],
        }
    )
    got = rankings_from_orders(texts, PARTICIPANTS, "ranking")
    assert got.values.tolist() == [
        ["P1", "EQ", 1],
        ["P1", "PL", 2],
        ["P1", "AQ", 3],
        ["P2", "AQ", 1],  # P2 ranked twice: the last form counts
        ["P2", "PL", 2],
        ["P2", "EQ", 3],
    ]
    result = ranking_result(got, ("PL", "EQ", "AQ"))
    assert result.mean_ranks == pytest.approx((2.0, 2.0, 2.0))


def test_the_report_shows_effect_sizes_and_medians_and_is_silent_without_forms(known_report):
    text = known_report.report.read_text(encoding="utf-8")
    assert "### Questionnaire scales: median [Q1, Q3]" in text
    assert "### Effect sizes of the pairwise tests (r = Z / √N)" in text
    pairs = pd.read_csv(known_report.report.parent / "tables" / "wilcoxon.csv")
    sus = pairs[pairs["measure"] == "sus_score"]
    assert sus["effect_r"].to_numpy() == pytest.approx((sus["z"] / np.sqrt(sus["n"])).to_numpy())
    assert cells(section(text, "### Effect sizes"), "| SUS |")[1:] == [f"{r:.2f}" for r in sus["effect_r"]]
    t5 = pd.read_csv(known_report.report.parent / "tables" / "table5.csv")
    first = t5[t5["measure"] == "sus_score"].iloc[0]
    shown = cells(section(text, "### Questionnaire scales"), "| SUS |")[0]
    assert shown == f"{first['median']:.2f} [{first['q1']:.2f}, {first['q3']:.2f}]"
    assert "### Demographics" not in text and "### Final ranking of the conditions" not in text
    assert not (known_report.report.parent / "tables" / "ranking.csv").exists()


def test_the_report_shows_demographics_and_ranking_when_they_are_stored(known_study, tmp_path):
    with StudyStore.open(known_study.path, read_only=True) as store:
        data = load_study(store)
    conditions = data.conditions
    ranks = {pid: tuple(1 + (i + j) % 5 for j in range(5)) for i, pid in enumerate(("P01", "P02", "P03"))}
    ranks["P04"] = (1, 2, 3, 4, 5)
    rankings = pd.DataFrame(
        [(pid, c, r) for pid, row in ranks.items() for c, r in zip(conditions, row, strict=True)],
        columns=["participant_id", "condition", "rank"],
    )
    demographics = pd.DataFrame(
        [("P01", "age_band", "18-24"), ("P02", "age_band", "18-24"), ("P03", "age_band", "35-44")],
        columns=["participant_id", "item", "answer"],
    )
    analysis = analyze(dataclasses.replace(data, demographics=demographics, rankings=rankings), bin_seconds=5.0)
    text = render_markdown(analysis, {})
    demo = text.split("### Demographics\n", 1)[1].split("\n## ", 1)[0]
    assert "| age_band | 18-24 | 2 | 67% | 3 |" in demo and "|  | 35-44 | 1 | 33% | 3 |" in demo
    ranking = text.split("### Final ranking of the conditions\n", 1)[1].split("\n## ", 1)[0]
    expected = stats.friedmanchisquare(*np.array(list(ranks.values()), dtype=float).T)
    assert f"χ²(4) = {expected.statistic:.2f}" in ranking and "N = 4" in ranking
    mean_ranks = np.array(list(ranks.values()), dtype=float).mean(axis=0)
    assert "| Mean rank | " + " | ".join(f"{r:.2f}" for r in mean_ranks) + " |" in ranking
    files = write_report(analysis, tmp_path / "out")
    names = {p.name for p in files.tables}
    assert {"demographics.csv", "ranking.csv"} <= names
    assert "[tables/ranking.csv](tables/ranking.csv)" in (tmp_path / "out" / "report.md").read_text(encoding="utf-8")
    # a later run without such forms removes the two tables
    write_report(analyze(data, bin_seconds=5.0), tmp_path / "out")
    assert not (tmp_path / "out" / "tables" / "ranking.csv").exists()
    assert not (tmp_path / "out" / "tables" / "demographics.csv").exists()


def test_the_report_names_sessions_whose_evaluation_was_abandoned(known_study):
    with StudyStore.open(known_study.path, read_only=True) as store:
        data = load_study(store)
    assert data.abandoned_evaluations == ()
    assert "was abandoned" not in render_markdown(analyze(data, bin_seconds=5.0), {})
    sessions = tuple(int(s) for s in data.analysed_sessions["session_id"][:2])
    text = render_markdown(analyze(dataclasses.replace(data, abandoned_evaluations=sessions), bin_seconds=5.0), {})
    assert "The final evaluation of 2 session(s) was abandoned" in text
    assert f"(sessions {sessions[0]}, {sessions[1]};" in text


def test_abandoned_evaluations_are_read_from_the_store(study_builder, tmp_path):
    from data import EventRecord

    built = study_builder(tmp_path / "two.sqlite", ("P01", "P02"), simulated=False)
    with StudyStore.open(built.path, read_only=True) as store:
        first = int(load_study(store).analysed_sessions["session_id"].iloc[0])
    with StudyStore.open(built.path) as store:
        event = EventRecord("evaluation_abandoned", 1.0, participant_id="P01", session_id=first, payload={})
        store.log_event(event)
    with StudyStore.open(built.path, read_only=True) as store:
        assert load_study(store).abandoned_evaluations == (first,)
