"""Curves over session time on small hand-made steps and episodes: bins, rates of partial bins, weighting."""

import pandas as pd
import pytest

from data.analysis.errors import AnalysisError
from data.analysis.timeseries import (
    condition_curves,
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
