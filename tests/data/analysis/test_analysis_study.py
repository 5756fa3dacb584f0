"""The analysis of the known study (see conftest) against an independent computation from its formulas.

Scores are recomputed by hand from the raw answers (SUS, acceptance, raw TLX
rules of docs/instruments.md), counts and performance from the step and episode
formulas, the tests by the textbook formulas, the curves by plain loops; the
analysis is read from the CSV files the report writes.
"""

import math
import statistics
from collections import defaultdict

import pandas as pd
import pytest

from data import StudyStore

MEASURE_COLUMNS = [
    "sus_score",
    "acceptance_usefulness",
    "acceptance_satisfying",
    "tlx_mental_demand",
    "tlx_physical_demand",
    "tlx_temporal_demand",
    "tlx_performance",
    "tlx_effort",
    "tlx_frustration",
    "tlx_mean",
    "performance",
    "feedback_instances",
    "corrections",
    "rewards",
    "punishments",
    "passive_rewards",
    "queries",
]
HIGHER = {"sus_score", "acceptance_usefulness", "acceptance_satisfying", "performance"}
UNMARKED = {"passive_rewards", "queries"}


def hand_sus(answers):
    return 2.5 * sum(answers[f"q{n}"] - 1 if n % 2 else 5 - answers[f"q{n}"] for n in range(1, 11))


def hand_acceptance(answers):
    code = {n: answers[f"q{n}"] - 3 if n in (3, 6, 8) else 3 - answers[f"q{n}"] for n in range(1, 10)}
    return statistics.mean(code[n] for n in (1, 3, 5, 7, 9)), statistics.mean(code[n] for n in (2, 4, 6, 8))


def hand_scores(f, i, j):
    usefulness, satisfying = hand_acceptance(f.acceptance_answers(i, j))
    tlx = f.tlx_answers(i, j)
    scores = {
        "sus_score": hand_sus(f.sus_answers(i, j)),
        "acceptance_usefulness": usefulness,
        "acceptance_satisfying": satisfying,
        "tlx_mean": sum(tlx.values()) / 6,
    }
    scores.update({f"tlx_{scale}": float(v) for scale, v in tlx.items()})
    return scores


def recorded_episodes(f, i, j):
    n = f.n_steps(i, j)
    count = math.ceil(n / f.EPISODE_STEPS)
    cut = n % f.EPISODE_STEPS and f.cut_episode(i, j)
    return [e for e in range(count) if not (cut and e == count - 1)]


def hand_objective(f, i, j):
    fields = [f.step_fields(i, j, k) for k in range(f.n_steps(i, j))]
    kinds = [x.get("feedback_kind") for x in fields]
    counts = {
        "corrections": kinds.count("correction"),
        "rewards": kinds.count("reward"),
        "punishments": kinds.count("punishment"),
        "passive_rewards": sum(x.get("passive", False) for x in fields),
        "queries": sum(x.get("query", False) for x in fields),
    }
    counts["feedback_instances"] = counts["corrections"] + counts["rewards"] + counts["punishments"]
    evaluation = f.evaluation_returns(i, j)
    last = [f.episode_return(i, j, e) for e in recorded_episodes(f, i, j)[-3:]]
    counts["performance"] = statistics.mean(evaluation) if evaluation else statistics.mean(last)
    return {k: float(v) for k, v in counts.items()}


@pytest.fixture(scope="module")
def orders(known_study):
    with StudyStore.open(known_study.path, read_only=True) as store:
        return {pid: store.schedule(pid).conditions for pid in known_study.participant_index}


@pytest.fixture(scope="module")
def expected(known_study, formulas, orders):
    """{(participant, condition): {measure: value}} for every value the study holds, by hand."""
    values = {}
    for pid, i in known_study.participant_index.items():
        if pid == formulas.WITHDRAWN:
            continue
        done = orders[pid] if pid in formulas.COMPLETE else orders[pid][:2]
        for condition in done:
            j = formulas.CONDITIONS.index(condition)
            values[(pid, condition)] = {**hand_scores(formulas, i, j), **hand_objective(formulas, i, j)}
    return values


@pytest.fixture(scope="module")
def tables(known_report):
    folder = known_report.report.parent / "tables"
    return {path.stem: pd.read_csv(path) for path in folder.glob("*.csv")}


def test_completeness_names_who_finished_what(tables, formulas, orders):
    people = tables["participants"].set_index("participant_id")
    for pid in formulas.COMPLETE:
        assert people.loc[pid, "finished_conditions"] == ", ".join(orders[pid])
        assert bool(people.loc[pid, "complete"]) and people.loc[pid, "status"] == "finished"
    stopped = people.loc[formulas.STOPPED]
    assert stopped["finished_conditions"] == ", ".join(orders[formulas.STOPPED][:2])
    third = orders[formulas.STOPPED][2]
    assert stopped["not_finished"].startswith(f"{third} (session interrupted)")
    withdrawn = people.loc[formulas.WITHDRAWN]
    assert (withdrawn["status"], withdrawn["withdraw_reason"], withdrawn["n_finished"]) == (
        "withdrawn",
        "declined to continue",
        0,
    )
    assert "sim" not in people.index


def test_redone_phases_and_exclusions_are_listed(tables, known_study, orders):
    redone = tables["redone_phases"]
    assert sorted(zip(redone["participant_id"], redone["phase_id"], redone["attempts"], strict=True)) == [
        ("P03", f"session-2-{orders['P03'][1]}", 2),
        ("P04", f"questionnaire-3-{orders['P04'][2]}-sus", 2),
    ]
    excluded = tables["exclusions"]
    items = list(zip(excluded["participant_id"], excluded["item"], strict=True))
    assert ("sim", "participant and its 1 session(s)") in items
    assert ("(all)", "7 practice session(s)") in items
    assert ("P03", f"session {known_study.redone_session} (attempt 1, interrupted)") in items
    assert ("P07", f"session {known_study.stopped_session}: performance and feedback counts") in items
    assert ("P04", f"sus form {known_study.superseded_sus['form_id']} (attempt 1)") in items
    assert len(excluded) == 5


def test_measures_match_the_hand_computed_values(tables, expected):
    measures = tables["measures"]
    for (pid, condition), values in expected.items():
        row = measures[(measures["participant_id"] == pid) & (measures["condition"] == condition)].iloc[0]
        for column, value in values.items():
            assert row[column] == pytest.approx(value), (pid, condition, column)
    stopped = measures[(measures["participant_id"] == "P07") & (measures["session_status"] == "interrupted")]
    assert len(stopped) == 1 and stopped[MEASURE_COLUMNS].isna().all(axis=None)


def test_table5_is_the_mean_and_sd_per_condition_with_the_best_marked(tables, expected, formulas):
    t5 = tables["table5"]
    assert t5["measure"].drop_duplicates().tolist() == MEASURE_COLUMNS
    for column in MEASURE_COLUMNS:
        rows = t5[t5["measure"] == column].set_index("condition")
        means = {}
        for condition in formulas.CONDITIONS:
            values = [v[column] for (_, c), v in expected.items() if c == condition]
            means[condition] = statistics.mean(values)
            assert rows.loc[condition, "n"] == len(values)
            assert rows.loc[condition, "mean"] == pytest.approx(means[condition])
            assert rows.loc[condition, "sd"] == pytest.approx(statistics.stdev(values))
        marked = set(rows.index[rows["best"]])
        if column in UNMARKED:
            assert marked == set()
        else:
            target = (max if column in HIGHER else min)(means.values())
            assert marked == {c for c, m in means.items() if math.isclose(m, target)}, column


def complete_matrix(expected, formulas, column, orders=None):
    """Rows P01-P06; columns the conditions (or, with ``orders``, the positions)."""
    rows = []
    for pid in formulas.COMPLETE:
        levels = orders[pid] if orders else formulas.CONDITIONS
        rows.append([expected[(pid, c)][column] for c in levels])
    return rows


def test_friedman_and_kendalls_w_match_the_textbook_formula(tables, expected, formulas, textbook):
    friedman = tables["friedman"].set_index("measure")
    for column in MEASURE_COLUMNS:
        matrix = complete_matrix(expected, formulas, column)
        row = friedman.loc[column]
        assert (row["n"], row["k"], row["dropped"]) == (6, 5, 2)
        if all(len(set(r)) == 1 for r in matrix):
            assert math.isnan(row["chi2"]) and "no variation" in row["note"]
            continue
        chi2 = textbook.friedman(matrix)
        assert row["chi2"] == pytest.approx(chi2), column
        assert row["p_value"] == pytest.approx(textbook.chi2_sf_df4(chi2))
        assert row["kendalls_w"] == pytest.approx(chi2 / (6 * 4))
        ranks = [textbook.average_ranks(r) for r in matrix]
        for n, condition in enumerate(formulas.CONDITIONS):
            assert row[f"mean_rank_{condition}"] == pytest.approx(statistics.mean(r[n] for r in ranks))


def test_pairwise_wilcoxon_and_holm_match_enumeration(tables, expected, formulas, textbook):
    pairs = tables["wilcoxon"]
    assert len(pairs) == 10 * len(MEASURE_COLUMNS)
    for column in MEASURE_COLUMNS:
        matrix = complete_matrix(expected, formulas, column)
        mine = pairs[pairs["measure"] == column]
        raw = []
        for row in mine.itertuples(index=False):
            a, b = formulas.CONDITIONS.index(row.first), formulas.CONDITIONS.index(row.second)
            p, w_plus, w_minus = textbook.wilcoxon([r[a] for r in matrix], [r[b] for r in matrix])
            assert (row.w_plus, row.w_minus) == pytest.approx((w_plus, w_minus)), (column, row.first, row.second)
            assert row.p_value == pytest.approx(p)
            raw.append(p)
        assert mine["p_holm"].tolist() == pytest.approx(textbook.holm(raw))


def test_participants_missing_a_condition_are_reported(tables, orders, formulas):
    dropouts = tables["dropouts"]
    assert set(dropouts["measure"]) == set(MEASURE_COLUMNS)
    for column in MEASURE_COLUMNS:
        mine = dropouts[dropouts["measure"] == column].set_index("participant_id")["missing"]
        missing_p07 = [c for c in formulas.CONDITIONS if c not in orders["P07"][:2]]
        assert mine.to_dict() == {"P07": ", ".join(missing_p07), "P08": ", ".join(formulas.CONDITIONS)}


def test_order_effects_by_position(tables, expected, formulas, orders, textbook):
    friedman = tables["position_friedman"].set_index("measure")
    means = tables["position_means"]
    for column in MEASURE_COLUMNS:
        matrix = complete_matrix(expected, formulas, column, orders)
        if not all(len(set(r)) == 1 for r in matrix):
            assert friedman.loc[column, "chi2"] == pytest.approx(textbook.friedman(matrix)), column
        for position in range(1, 6):
            values = [v[column] for (pid, c), v in expected.items() if orders[pid].index(c) + 1 == position]
            row = means[(means["measure"] == column) & (means["position"] == position)].iloc[0]
            assert (row["n"], row["mean"]) == (len(values), pytest.approx(statistics.mean(values)))


def analysed(known_study, formulas, orders):
    """(participant index, condition index) of every analysed session."""
    for pid, i in known_study.participant_index.items():
        if pid in formulas.COMPLETE:
            done = orders[pid]
        elif pid == formulas.STOPPED:
            done = orders[pid][:2]
        else:
            continue
        for condition in done:
            yield i, formulas.CONDITIONS.index(condition)


def condition_means(per_session, f):
    """{(condition, series, bin): mean over sessions} of {(j, series, bin): [values]}."""
    return {(f.CONDITIONS[j], s, b): statistics.mean(v) for (j, s, b), v in per_session.items()}


def compare_curve(frame, means):
    got = {(r.condition, r.series, r.bin): r.mean for r in frame.itertuples(index=False)}
    assert got.keys() == means.keys()
    for key, value in means.items():
        assert got[key] == pytest.approx(value), key


def test_uncertain_ratio_curve_by_hand(tables, known_study, formulas, orders):
    width = 5.0
    per_session = defaultdict(list)
    for i, j in analysed(known_study, formulas, orders):
        recorded = set(recorded_episodes(formulas, i, j))
        bins = defaultdict(list)
        for k in range(formulas.n_steps(i, j)):
            e = k // formulas.EPISODE_STEPS
            if e in recorded:
                bins[math.floor(k * formulas.STEP_SECONDS / width)].append(formulas.episode_ratios(i, j, e))
        for b, ratios in bins.items():
            for n, series in enumerate(("epistemic", "aleatoric", "any")):
                per_session[(j, series, b)].append(statistics.mean(r[n] for r in ratios))
    compare_curve(tables["uncertain_ratio"], condition_means(per_session, formulas))


def test_feedback_rate_curve_by_hand(tables, known_study, formulas, orders):
    width = 5.0
    per_session = defaultdict(list)
    for i, j in analysed(known_study, formulas, orders):
        n = formulas.n_steps(i, j)
        duration = n * formulas.STEP_SECONDS  # (n - 1) intervals + one median interval
        for b in range(math.ceil(duration / width)):
            covered = min(width, duration - b * width)
            steps = [
                formulas.step_fields(i, j, k) for k in range(n) if math.floor(k * formulas.STEP_SECONDS / width) == b
            ]
            counts = {
                "corrections": sum(s.get("feedback_kind") == "correction" for s in steps),
                "rewards": sum(s.get("feedback_kind") == "reward" for s in steps),
                "punishments": sum(s.get("feedback_kind") == "punishment" for s in steps),
                "passive_rewards": sum(s.get("passive", False) for s in steps),
                "queries": sum(s.get("query", False) for s in steps),
            }
            for series, count in counts.items():
                per_session[(j, series, b)].append(count / covered * 60)
    compare_curve(tables["feedback_rate"], condition_means(per_session, formulas))


def test_learning_curve_by_hand(tables, known_study, formulas, orders):
    width = 5.0
    per_session = defaultdict(list)
    for i, j in analysed(known_study, formulas, orders):
        n = formulas.n_steps(i, j)
        bins = defaultdict(list)
        for e in recorded_episodes(formulas, i, j):
            end = (min((e + 1) * formulas.EPISODE_STEPS, n) - 1) * formulas.STEP_SECONDS
            bins[math.floor(end / width)].append(formulas.episode_return(i, j, e))
        for b, returns in bins.items():
            per_session[(j, "return", b)].append(statistics.mean(returns))
    compare_curve(tables["learning_curve"], condition_means(per_session, formulas))
    episodes = tables["learning_curve_episodes"]
    assert len(episodes) == sum(
        len(recorded_episodes(formulas, i, j)) for i, j in analysed(known_study, formulas, orders)
    )


def test_the_report_says_where_performance_comes_from(known_report, known_study, formulas, orders):
    sessions = list(analysed(known_study, formulas, orders))
    evaluation = sum(bool(formulas.evaluation_returns(i, j)) for i, j in sessions)
    text = known_report.report.read_text(encoding="utf-8")
    assert (
        f"evaluation episodes ({evaluation} session(s)), else of its last 3 episodes "
        f"({len(sessions) - evaluation} session(s);" in text
    )
