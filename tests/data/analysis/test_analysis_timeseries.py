"""Curves over session time on small hand-made steps and episodes: bins, rates of partial bins, weighting."""

import numpy as np
import pandas as pd
import pytest

from data.analysis.errors import AnalysisError
from data.analysis.figures import curves_figure
from data.analysis.timeseries import (
    RATE_LIMITS,
    SESSION_COLUMNS,
    SHARE_LIMITS,
    bin_count,
    condition_curves,
    curve_band,
    episode_times,
    feedback_rate_by_session,
    learning_curve_by_session,
    session_durations,
    session_time,
    time_bins,
    uncertain_ratio_by_session,
)

SESSIONS = pd.DataFrame(
    {"session_id": [1, 2], "participant_id": ["A", "B"], "condition": ["X", "X"], "position": [1, 1]}
)


def steps_frame():
    """Session 1: 7 steps 10 s apart from t = 500 (two episodes: 4 + 3 steps); session 2: 3 steps 30 s apart."""
    rows = []
    kinds = ["correction", None, "reward", "punishment", "correction", None, "hold"]
    for k in range(7):
        rows.append(
            {
                "session_id": 1,
                "step_index": k,
                "episode_index": 0 if k < 4 else 1,
                "monotonic_time": 500.0 + 10 * k,
                "feedback_kind": kinds[k],
                "passive": int(k == 5),
                "query": int(k in (1, 6)),
                "query_cause": "epistemic" if k in (1, 6) else None,
            }
        )
    for k in range(3):
        rows.append(
            {
                "session_id": 2,
                "step_index": k,
                "episode_index": 0,
                "monotonic_time": 7.0 + 30 * k,
                "feedback_kind": "reward",
                "passive": 0,
                "query": 0,
                "query_cause": None,
            }
        )
    return pd.DataFrame(rows)


def episodes_frame():
    return pd.DataFrame(
        {
            "session_id": [1, 1, 1, 2],
            "episode_index": [0, 1, 2, 0],
            "episode_return": [-10.0, -4.0, 99.0, -7.0],
            "length": [4, 3, 50, 3],
            "uncertain_ratio_epistemic": [0.5, 0.2, 0.9, 1.0],
            "uncertain_ratio_aleatoric": [0.25, 0.0, 0.9, 0.0],
            "uncertain_ratio_any": [0.75, 0.2, 0.9, 1.0],
            "evaluation": [0, 0, 1, 0],
        }
    )


def test_session_time_and_duration():
    steps = steps_frame()
    assert session_time(steps).tolist() == [0, 10, 20, 30, 40, 50, 60, 0, 30, 60]
    assert session_durations(steps).to_dict() == {1: 70.0, 2: 90.0}  # last - first + the median interval
    assert time_bins([0.0, 29.9, 30.0, 61.0], 30).tolist() == [0, 0, 1, 2]


def test_bin_width_must_be_positive():
    with pytest.raises(AnalysisError, match="seconds > 0, got 0"):
        time_bins([1.0], 0)


def test_feedback_rate_divides_by_the_minutes_each_bin_covers():
    rates = feedback_rate_by_session(steps_frame(), SESSIONS, 30.0)
    one = rates[rates["session_id"] == 1].pivot(index="bin", columns="series", values="value")
    # session 1 lasts 70 s: bins [0,30) [30,60) full, [60,70) covers 10 s
    assert one.loc[0, "corrections"] == pytest.approx(1 / 30 * 60)  # steps at 0, 10, 20
    assert one.loc[1, "corrections"] == pytest.approx(1 / 30 * 60)  # step at 40
    assert one.loc[1, "punishments"] == pytest.approx(2.0) and one.loc[1, "passive_rewards"] == pytest.approx(2.0)
    assert one.loc[2, "queries"] == pytest.approx(1 / 10 * 60)  # step at 60, alone in 10 s
    assert one.loc[2, "rewards"] == 0.0  # holds are not counted
    two = rates[(rates["session_id"] == 2) & (rates["series"] == "rewards")]["value"].tolist()
    assert two == pytest.approx([2.0, 2.0, 2.0])  # one reward per 30 s over 90 s


def test_uncertain_ratio_is_step_weighted_and_skips_evaluation_episodes():
    ratios = uncertain_ratio_by_session(steps_frame(), episodes_frame(), SESSIONS, 35.0)
    one = ratios[(ratios["session_id"] == 1) & (ratios["series"] == "epistemic")].set_index("bin")["value"]
    # bin 0: steps at 0..30 of episode 0 (0.5); bin 1: steps at 40, 50, 60 of episode 1 (0.2)
    assert one.to_dict() == pytest.approx({0: 0.5, 1: 0.2})
    wide = uncertain_ratio_by_session(steps_frame(), episodes_frame(), SESSIONS, 45.0)
    any_ratio = wide[(wide["session_id"] == 1) & (wide["series"] == "any")].set_index("bin")["value"]
    assert any_ratio[0] == pytest.approx((4 * 0.75 + 1 * 0.2) / 5)  # steps 0..40: four of episode 0, one of 1


def test_learning_curve_places_episodes_at_their_last_step():
    table = episode_times(steps_frame(), episodes_frame(), SESSIONS)
    assert table[["session_id", "episode_index", "end_s", "episode_return"]].values.tolist() == [
        [1, 0, 30.0, -10.0],
        [1, 1, 60.0, -4.0],
        [2, 0, 60.0, -7.0],
    ]
    curve = learning_curve_by_session(table, SESSIONS, 60.0)
    assert curve[["session_id", "bin", "value"]].values.tolist() == [[1, 0, -10.0], [1, 1, -4.0], [2, 1, -7.0]]
    means = condition_curves(curve, ["X"])
    assert means[["bin", "n_sessions", "mean"]].values.tolist() == [[0, 1, -10.0], [1, 2, -5.5]]
    assert means.loc[1, "sd"] == pytest.approx(pd.Series([-4.0, -7.0]).std())
    assert means.loc[1, ["start_min", "end_min"]].tolist() == [1.0, 2.0]


def minute_of_corrections(times):
    """One session whose steps at ``times`` are all corrections."""
    n = len(times)
    return pd.DataFrame(
        {
            "session_id": [1] * n,
            "step_index": range(n),
            "episode_index": [0] * n,
            "monotonic_time": times,
            "feedback_kind": ["correction"] * n,
            "passive": [0] * n,
            "query": [0] * n,
            "query_cause": [None] * n,
        }
    )


def corrections_per_bin(rates):
    return rates[rates["series"] == "corrections"].set_index("bin")["value"]


def test_600_decisions_of_a_minute_make_six_full_bins_despite_float_sums():
    times = np.cumsum([0.0] + [0.1] * 599)  # 59.90000000000058: the sum is not exact
    assert bin_count(times[-1] + 0.1, 10.0) == 6 and bin_count(60.00001, 10.0) == 7
    per_bin = corrections_per_bin(feedback_rate_by_session(minute_of_corrections(times), SESSIONS, 10.0))
    assert per_bin.to_dict() == pytest.approx(dict.fromkeys(range(6), 600.0))  # 100 in each 10 s bin


def test_steps_at_or_after_the_planned_end_count_in_the_last_bin():
    times = [i / 10 for i in range(601)]  # a store of the old app: a decision at exactly t = 60 s
    steps = minute_of_corrections(times)
    unplanned = corrections_per_bin(feedback_rate_by_session(steps, SESSIONS, 10.0))
    assert unplanned[6] == pytest.approx(600.0)  # one step over 0.1 s: the extrapolated bin of the finding
    planned = corrections_per_bin(feedback_rate_by_session(steps, SESSIONS, 10.0, session_seconds=60.0))
    assert planned.to_dict() == pytest.approx({**dict.fromkeys(range(5), 600.0), 5: 101 / 10 * 60})
    assert time_bins([0.0, 59.9, 60.0, 61.0], 10.0, 60.0).tolist() == [0, 5, 5, 5]
    with pytest.raises(AnalysisError, match="session length: expected a number of seconds > 0 or None, got 0"):
        time_bins([1.0], 10.0, 0)


def test_bands_stay_within_the_values_a_measure_can_take():
    low, high = curve_band([0.05, 0.9, 0.5], [0.2, 0.3, float("nan")], SHARE_LIMITS)
    assert low.tolist() == pytest.approx([0.0, 0.6, 0.5]) and high.tolist() == pytest.approx([0.25, 1.0, 0.5])
    low, high = curve_band([1.0], [3.0], RATE_LIMITS)
    assert (low.tolist(), high.tolist()) == ([0.0], [4.0])


def test_the_plotted_uncertain_ratio_band_stays_between_0_and_1():
    ratios = [0.0, 0.0, 0.0, 0.3, 1.0, 1.0, 1.0, 0.7]  # per session: two bins, four sessions
    per_session = pd.DataFrame(
        {
            "session_id": [1, 2, 3, 4] * 2,
            "participant_id": ["A", "B", "C", "D"] * 2,
            "condition": ["X"] * 8,
            "bin": [0] * 4 + [1] * 4,
            "start_min": [0.0] * 4 + [1.0] * 4,
            "end_min": [1.0] * 4 + [2.0] * 4,
            "series": ["any"] * 8,
            "value": ratios,
        }
    )[SESSION_COLUMNS]
    unclipped = condition_curves(per_session, ["X"])
    assert (unclipped["mean"] - unclipped["sd"]).min() < 0 and (unclipped["mean"] + unclipped["sd"]).max() > 1
    curves = condition_curves(per_session, ["X"], SHARE_LIMITS)
    assert curves["band_low"].tolist() == pytest.approx([0.0, 0.775]) and curves["band_high"].max() == 1.0
    figure = curves_figure(curves, ["X"], {"any": "either"}, ylabel="ratio", title="t")
    (ax,) = [a for a in figure.axes if a.get_visible() and a.collections]
    band = np.concatenate([path.vertices[:, 1] for c in ax.collections for path in c.get_paths()])
    assert band.size and band.min() == pytest.approx(0.0) and band.max() == pytest.approx(1.0)
    assert ((band >= 0.0) & (band <= 1.0)).all()
