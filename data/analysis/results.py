"""Every result of the experimenter's report of a study, computed from a ``StudyData`` without touching files.

``analyze`` (pure) gives the ``Analysis``: completeness, Table 5, the within-subject tests (Friedman with
Kendall's W, pairwise Wilcoxon with Holm), order effects, the curves over session time, the demographics
summary and the final ranking of the conditions; ``Analysis.tables`` names every CSV of the report.
"""

from __future__ import annotations

from dataclasses import dataclass

import pandas as pd

from data.analysis.completeness import condition_status, participant_summary, redone_phases
from data.analysis.demographics import demographics_summary
from data.analysis.measures import Measure, available_measures
from data.analysis.rankings import RankingResult, ranking_frame, ranking_result
from data.analysis.study import StudyData
from data.analysis.table5 import Table5, table5
from data.analysis.timeseries import (
    RATE_LIMITS,
    SHARE_LIMITS,
    check_bin_seconds,
    condition_curves,
    episode_times,
    feedback_rate_by_session,
    learning_curve_by_session,
    uncertain_ratio_by_session,
)
from data.analysis.within import (
    MIN_COMPLETE,
    MeasureTests,
    condition_tests,
    dropouts_frame,
    friedman_frame,
    position_means,
    position_tests,
    wilcoxon_frame,
)

DEFAULT_BIN_SECONDS = 60.0
TABLES = (
    "participants",
    "conditions",
    "redone_phases",
    "exclusions",
    "measures",
    "table5",
    "friedman",
    "dropouts",
    "wilcoxon",
    "position_friedman",
    "position_means",
    "uncertain_ratio",
    "uncertain_ratio_sessions",
    "feedback_rate",
    "feedback_rate_sessions",
    "learning_curve",
    "learning_curve_sessions",
    "learning_curve_episodes",
)
OPTIONAL_TABLES = ("demographics", "ranking")
"""Tables written only when the store holds such forms (a stale one of an earlier run is removed)."""


@dataclass(frozen=True)
class Analysis:
    """Every result of the report, computed from a ``StudyData`` without touching files."""

    data: StudyData
    bin_seconds: float
    status: pd.DataFrame
    """``completeness.condition_status``."""
    participants: pd.DataFrame
    """``completeness.participant_summary``."""
    redone: pd.DataFrame
    table5: Table5
    tests: tuple[MeasureTests, ...]
    position_tests: tuple[MeasureTests, ...]
    position_means: pd.DataFrame
    uncertain_sessions: pd.DataFrame
    uncertain_curves: pd.DataFrame
    feedback_sessions: pd.DataFrame
    feedback_curves: pd.DataFrame
    episode_times: pd.DataFrame
    learning_sessions: pd.DataFrame
    learning_curves: pd.DataFrame
    problems: tuple[str, ...]
    demographics: pd.DataFrame | None = None
    """``demographics.demographics_summary`` of the stored demographics answers; None without any."""
    ranking: RankingResult | None = None
    """The final rankings of the conditions; None without any."""

    @property
    def measure_rows(self) -> tuple[Measure, ...]:
        """The measures of the study (rows of Table 5)."""
        return tuple(row.measure for row in self.table5.rows)

    @property
    def complete_participants(self) -> tuple[str, ...]:
        """Participants who finished every condition."""
        done = self.participants[self.participants["complete"].astype(bool)]
        return tuple(done["participant_id"])

    def tables(self) -> dict[str, pd.DataFrame]:
        """Every CSV of the report by name (``TABLES``, then those of ``OPTIONAL_TABLES`` with data)."""
        optional = {}
        if self.demographics is not None:
            optional["demographics"] = self.demographics
        if self.ranking is not None:
            optional["ranking"] = ranking_frame(self.ranking)
        return {
            "participants": self.participants,
            "conditions": self.status,
            "redone_phases": self.redone,
            "exclusions": self.data.exclusions,
            "measures": self.data.measures,
            "table5": self.table5.frame(),
            "friedman": friedman_frame(self.tests),
            "dropouts": dropouts_frame(self.tests),
            "wilcoxon": wilcoxon_frame(self.tests),
            "position_friedman": friedman_frame(self.position_tests),
            "position_means": self.position_means,
            "uncertain_ratio": self.uncertain_curves,
            "uncertain_ratio_sessions": self.uncertain_sessions,
            "feedback_rate": self.feedback_curves,
            "feedback_rate_sessions": self.feedback_sessions,
            "learning_curve": self.learning_curves,
            "learning_curve_sessions": self.learning_sessions,
            "learning_curve_episodes": self.episode_times,
            **optional,
        }


def _problems(data: StudyData, participants: pd.DataFrame) -> tuple[str, ...]:
    problems = list(data.problems)
    complete = participants.loc[participants["complete"].astype(bool), "participant_id"].tolist()
    if data.conditions and len(complete) < MIN_COMPLETE:
        who = f" ({', '.join(complete)})" if complete else ""
        problems.append(
            f"statistics need at least {MIN_COMPLETE} complete participants (every condition finished); "
            f"the study has {len(complete)}{who}: no Friedman or Wilcoxon tests for the study as a whole"
        )
    return tuple(problems)


def analyze(data: StudyData, *, bin_seconds: float = DEFAULT_BIN_SECONDS) -> Analysis:
    """Completeness, Table 5, the within-subject tests, order effects and the curves of a study."""
    bin_seconds = check_bin_seconds(bin_seconds)
    conditions = data.conditions
    status = condition_status(data.scores, data.phases, data.forms, data.questionnaires)
    people = participant_summary(data.participants, status, conditions)
    rows = available_measures(data.measures.columns)
    expected = tuple(people["participant_id"])
    sessions = data.analysed_sessions
    length = None if data.session_minutes is None else 60.0 * data.session_minutes  # no bins past the end
    uncertain = uncertain_ratio_by_session(data.steps, data.episodes, sessions, bin_seconds, length)
    feedback = feedback_rate_by_session(data.steps, sessions, bin_seconds, length)
    episodes = episode_times(data.steps, data.episodes, sessions)
    learning = learning_curve_by_session(episodes, sessions, bin_seconds, length)
    return Analysis(
        data=data,
        bin_seconds=bin_seconds,
        status=status,
        participants=people,
        redone=redone_phases(data.phases),
        table5=table5(data.measures, conditions, rows),
        tests=condition_tests(data.measures, conditions, rows, expected) if conditions else (),
        position_tests=position_tests(data.measures, len(conditions), rows, expected) if conditions else (),
        position_means=position_means(data.measures, len(conditions), rows),
        uncertain_sessions=uncertain,
        uncertain_curves=condition_curves(uncertain, conditions, SHARE_LIMITS),
        feedback_sessions=feedback,
        feedback_curves=condition_curves(feedback, conditions, RATE_LIMITS),
        episode_times=episodes,
        learning_sessions=learning,
        learning_curves=condition_curves(learning, conditions),
        problems=_problems(data, people),
        demographics=None if data.demographics.empty else demographics_summary(data.demographics),
        ranking=None if data.rankings.empty or len(conditions) < 2 else ranking_result(data.rankings, conditions),
    )
