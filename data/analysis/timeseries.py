"""Curves over session time from the steps and episodes of the analysed sessions (Fig. 6/7 of the paper).

Session time is a step's ``monotonic_time`` minus the session's first step's;
bins are ``bin_seconds`` wide, a step at t falls in bin floor(t / width). Each
curve is first made per session (``*_by_session``: long frames with one value per
session x bin x series) and then averaged over the sessions of a condition that
have that bin (``condition_curves``: mean, SD, the number of sessions and the band
mean +- SD clipped to the range the values can take, e.g. [0, 1] for a share).

With the planned session length (``session_seconds``, the study's session minutes)
a session has the bins of that length and no more: a step at or after the end (a
press taken after the last decision, or the decision at exactly t = length that the
app stored before that was fixed: 601 decisions in a 60 s session at 10 Hz) counts
in the last bin instead of opening a bin of its own, whose rate would be
extrapolated from a fraction of a second. Bin counts compare with a tolerance (``TIME_TOLERANCE_S``),
since 600 steps 0.1 s apart do not add up to exactly 60 s in floating point.

- Uncertain-state ratio: every step carries the uncertain ratios of its episode
  (the share of the episode's steps with u_e > th_e, u_a > th_a, or either, as the
  agent's thresholds stood; ``data.records.summarize_episode``), and a bin's value
  is the mean over its steps, i.e. the share of uncertain steps weighted by steps.
  Steps of an episode without a record (none is written for a cut-off episode)
  are left out; evaluation episodes have no steps and are not part of the curve.
- Feedback per minute by kind: a bin's count of corrections, rewards,
  punishments, passive rewards and queries divided by the minutes of the bin the
  session covers (the session lasts from its first step to its last step plus
  the median interval between steps, so a partial last bin is not under-counted;
  at most the planned session length when it is given).
- Learning curve: the teaching episodes' returns, each at the session time of its
  last step; a bin's value is the mean return of the episodes ending in it.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from common.vocabulary import FeedbackKind
from data.analysis.errors import AnalysisError

UNCERTAINTY_SERIES = {
    "epistemic": "uncertain_ratio_epistemic",
    "aleatoric": "uncertain_ratio_aleatoric",
    "any": "uncertain_ratio_any",
}
FEEDBACK_SERIES = ("corrections", "rewards", "punishments", "passive_rewards", "queries")
SESSION_COLUMNS = ["session_id", "participant_id", "condition", "bin", "start_min", "end_min", "series", "value"]
CURVE_COLUMNS = [
    "condition",
    "bin",
    "start_min",
    "end_min",
    "series",
    "n_sessions",
    "mean",
    "sd",
    "band_low",
    "band_high",
]
SHARE_LIMITS = (0.0, 1.0)
"""The range of a share such as the uncertain-state ratio: its band never leaves [0, 1]."""
RATE_LIMITS = (0.0, None)
"""The range of a rate (feedback per minute): never below 0."""
TIME_TOLERANCE_S = 1e-6
"""Times closer than this are the same moment (sums of 0.1 s steps are not exact)."""
EPISODE_TIME_COLUMNS = ["session_id", "participant_id", "condition", "episode_index", "end_s", "episode_return"]


def check_bin_seconds(bin_seconds: float) -> float:
    """The bin width as a float, checked finite and positive."""
    if isinstance(bin_seconds, bool) or not isinstance(bin_seconds, int | float) or not math.isfinite(bin_seconds):
        raise AnalysisError(f"bin width: expected a number of seconds > 0, got {bin_seconds!r}")
    if bin_seconds <= 0:
        raise AnalysisError(f"bin width: expected a number of seconds > 0, got {bin_seconds}")
    return float(bin_seconds)


def session_time(steps: pd.DataFrame) -> pd.Series:
    """Seconds since the session's first decision, for every step."""
    return steps["monotonic_time"] - steps.groupby("session_id")["monotonic_time"].transform("min")


def check_session_seconds(session_seconds: float | None) -> float | None:
    """The planned session length as a float (None: unknown), checked finite and positive."""
    if session_seconds is None:
        return None
    if (
        isinstance(session_seconds, bool)
        or not isinstance(session_seconds, int | float)
        or not math.isfinite(session_seconds)
        or session_seconds <= 0
    ):
        raise AnalysisError(f"session length: expected a number of seconds > 0 or None, got {session_seconds!r}")
    return float(session_seconds)


def session_durations(steps: pd.DataFrame, session_seconds: float | None = None) -> pd.Series:
    """Per session: last step time - first step time + the median positive interval between steps.

    With ``session_seconds`` a duration is at most the planned length.
    """
    limit = check_session_seconds(session_seconds)

    def duration(times: pd.Series) -> float:
        values = np.sort(times.to_numpy(dtype=float))
        gaps = np.diff(values)
        gaps = gaps[gaps > 0]
        length = float(values[-1] - values[0] + (np.median(gaps) if gaps.size else 0.0))
        return length if limit is None else min(length, limit)

    return steps.groupby("session_id")["monotonic_time"].agg(duration)


def bin_count(duration: float, bin_seconds: float) -> int:
    """The bins a span of ``duration`` seconds touches: ceil(duration / width), with the time tolerance.

    60.000000000001 s in bins of 10 s are 6 bins, not 7 (a last bin of a picosecond).
    """
    width = check_bin_seconds(bin_seconds)
    return max(0, math.ceil((duration - TIME_TOLERANCE_S) / width))


def time_bins(seconds: pd.Series | np.ndarray, bin_seconds: float, session_seconds: float | None = None) -> np.ndarray:
    """The bin index floor(t / width) of each time; with ``session_seconds`` at most the session's last bin.

    A time within the tolerance below a bin's start is in that bin (10 steps of 0.1 s end at 9.99999999999998).
    """
    width = check_bin_seconds(bin_seconds)
    bins = np.floor((np.asarray(seconds, dtype=float) + TIME_TOLERANCE_S) / width).astype(int)
    limit = check_session_seconds(session_seconds)
    if limit is None:
        return bins
    return np.minimum(bins, max(bin_count(limit, width) - 1, 0))


def _finish(frame: pd.DataFrame, sessions: pd.DataFrame, bin_seconds: float) -> pd.DataFrame:
    if frame.empty:
        return pd.DataFrame(columns=SESSION_COLUMNS)
    frame = frame.merge(sessions[["session_id", "participant_id", "condition"]], on="session_id", how="inner")
    frame["start_min"] = frame["bin"] * bin_seconds / 60.0
    frame["end_min"] = (frame["bin"] + 1) * bin_seconds / 60.0
    return frame[SESSION_COLUMNS].sort_values(["session_id", "series", "bin"]).reset_index(drop=True)


def _timed_steps(steps: pd.DataFrame, bin_seconds: float, session_seconds: float | None) -> pd.DataFrame:
    timed = steps.copy()
    timed["t"] = session_time(timed)
    timed["bin"] = time_bins(timed["t"], bin_seconds, session_seconds)
    return timed


def uncertain_ratio_by_session(
    steps: pd.DataFrame,
    episodes: pd.DataFrame,
    sessions: pd.DataFrame,
    bin_seconds: float,
    session_seconds: float | None = None,
) -> pd.DataFrame:
    """Per session x bin, the step-weighted uncertain ratios (series 'epistemic', 'aleatoric', 'any')."""
    bin_seconds = check_bin_seconds(bin_seconds)
    if steps.empty or episodes.empty:
        return pd.DataFrame(columns=SESSION_COLUMNS)
    teaching = episodes[~episodes["evaluation"].astype(bool)]
    ratios = teaching[["session_id", "episode_index", *UNCERTAINTY_SERIES.values()]]
    timed = _timed_steps(steps, bin_seconds, session_seconds).merge(
        ratios, on=["session_id", "episode_index"], how="inner"
    )
    if timed.empty:
        return pd.DataFrame(columns=SESSION_COLUMNS)
    means = timed.groupby(["session_id", "bin"])[list(UNCERTAINTY_SERIES.values())].mean().reset_index()
    long = means.melt(id_vars=["session_id", "bin"], var_name="series", value_name="value")
    long["series"] = long["series"].map({column: name for name, column in UNCERTAINTY_SERIES.items()})
    return _finish(long, sessions, bin_seconds)


def feedback_rate_by_session(
    steps: pd.DataFrame, sessions: pd.DataFrame, bin_seconds: float, session_seconds: float | None = None
) -> pd.DataFrame:
    """Per session x bin, feedback per minute of each kind (series ``FEEDBACK_SERIES``); empty bins are 0."""
    bin_seconds = check_bin_seconds(bin_seconds)
    if steps.empty:
        return pd.DataFrame(columns=SESSION_COLUMNS)
    timed = _timed_steps(steps, bin_seconds, session_seconds)
    timed["corrections"] = timed["feedback_kind"] == FeedbackKind.CORRECTION
    timed["rewards"] = timed["feedback_kind"] == FeedbackKind.REWARD
    timed["punishments"] = timed["feedback_kind"] == FeedbackKind.PUNISHMENT
    timed["passive_rewards"] = timed["passive"].astype(bool)
    timed["queries"] = timed["query"].astype(bool)
    counts = timed.groupby(["session_id", "bin"])[list(FEEDBACK_SERIES)].sum()
    rows = []
    for session_id, duration in session_durations(steps, session_seconds).items():
        for b in range(bin_count(duration, bin_seconds)):
            covered = min(bin_seconds, duration - b * bin_seconds)
            key = (session_id, b)
            for series in FEEDBACK_SERIES:
                count = float(counts.loc[key, series]) if key in counts.index else 0.0
                rows.append({"session_id": session_id, "bin": b, "series": series, "value": count / covered * 60.0})
    return _finish(pd.DataFrame(rows, columns=["session_id", "bin", "series", "value"]), sessions, bin_seconds)


def episode_times(steps: pd.DataFrame, episodes: pd.DataFrame, sessions: pd.DataFrame) -> pd.DataFrame:
    """The teaching episodes with the session time of their last step (``EPISODE_TIME_COLUMNS``)."""
    if steps.empty or episodes.empty:
        return pd.DataFrame(columns=EPISODE_TIME_COLUMNS)
    timed = steps.copy()
    timed["t"] = session_time(timed)
    ends = timed.groupby(["session_id", "episode_index"])["t"].max().rename("end_s").reset_index()
    teaching = episodes[~episodes["evaluation"].astype(bool)][["session_id", "episode_index", "episode_return"]]
    table = teaching.merge(ends, on=["session_id", "episode_index"], how="inner")
    table = table.merge(sessions[["session_id", "participant_id", "condition"]], on="session_id", how="inner")
    return table[EPISODE_TIME_COLUMNS].sort_values(["session_id", "episode_index"]).reset_index(drop=True)


def learning_curve_by_session(
    episode_table: pd.DataFrame, sessions: pd.DataFrame, bin_seconds: float, session_seconds: float | None = None
) -> pd.DataFrame:
    """Per session x bin, the mean return of the teaching episodes ending in the bin (series 'return')."""
    bin_seconds = check_bin_seconds(bin_seconds)
    if episode_table.empty:
        return pd.DataFrame(columns=SESSION_COLUMNS)
    table = episode_table.copy()
    table["bin"] = time_bins(table["end_s"], bin_seconds, session_seconds)
    means = table.groupby(["session_id", "bin"])["episode_return"].mean().rename("value").reset_index()
    means["series"] = "return"
    return _finish(means, sessions, bin_seconds)


def curve_band(
    mean: np.ndarray | pd.Series, sd: np.ndarray | pd.Series, limits: tuple[float | None, float | None] = (None, None)
) -> tuple[np.ndarray, np.ndarray]:
    """The band mean -+ SD, clipped to ``limits`` (low, high; None: open); a missing SD (one session) is 0.

    A share of 0.05 +- 0.2 has the band [0, 0.25], not [-0.15, 0.25]: no value of a share lies below 0.
    """
    low_limit, high_limit = limits
    mean = np.asarray(mean, dtype=float)
    sd = np.nan_to_num(np.asarray(sd, dtype=float))
    low, high = mean - sd, mean + sd
    if low_limit is not None:
        low, high = np.maximum(low, low_limit), np.maximum(high, low_limit)
    if high_limit is not None:
        low, high = np.minimum(low, high_limit), np.minimum(high, high_limit)
    return low, high


def condition_curves(
    per_session: pd.DataFrame,
    conditions: list[str] | tuple[str, ...],
    limits: tuple[float | None, float | None] = (None, None),
) -> pd.DataFrame:
    """Mean, SD (ddof 1), number of sessions and band per condition x series x bin, conditions in the given order.

    ``band_low`` / ``band_high`` are ``curve_band`` of the mean and SD within ``limits``
    (``SHARE_LIMITS`` for a share, ``RATE_LIMITS`` for a rate): what the figure shades.
    """
    if per_session.empty:
        return pd.DataFrame(columns=CURVE_COLUMNS)
    grouped = per_session.groupby(["condition", "series", "bin", "start_min", "end_min"])["value"]
    table = grouped.agg(n_sessions="count", mean="mean", sd=lambda v: v.std(ddof=1) if len(v) > 1 else np.nan)
    table = table.reset_index()
    table["band_low"], table["band_high"] = curve_band(table["mean"], table["sd"], limits)
    order = {c: i for i, c in enumerate(conditions)}
    table["_order"] = table["condition"].map(order)
    table = table.sort_values(["_order", "series", "bin"]).drop(columns="_order")
    return table[CURVE_COLUMNS].reset_index(drop=True)
