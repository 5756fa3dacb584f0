"""The ICREATe learner (Celemin & Kober), its ablations and baselines.

The public surface that other packages use::

    from learner import Agent, CONDITIONS, Correction, Evaluation, HOLD_ON, HOLD_OFF, UNSURE

    agent = Agent(obs_shape, n_actions, CONDITIONS["ICREATe"], seed=0)
    result = agent.step(obs, [Correction(1)], now=12.3)   # one pass of Algorithm 3
    env.step(result.action)
    summary = agent.end_episode()                         # lines 36-37
"""

from learner.agent import Agent
from learner.conditions import CONDITIONS, Condition, ModelKind, get_condition
from learner.errors import (
    AgentStateError,
    ConditionError,
    FeedbackError,
    LearnerError,
    ObservationError,
    SettingsError,
    UpdateCancelled,
)
from learner.feedback import (
    HOLD_OFF,
    HOLD_ON,
    PUNISHMENT,
    REWARD,
    UNSURE,
    Correction,
    Evaluation,
    Feedback,
    Hold,
    Unsure,
)
from learner.grace import ResponseTimeModel, grace_period
from learner.queries import QueryThresholds
from learner.records import EpisodeSummary, Prediction, StepResult
from learner.settings import LEARNER_PROFILES, Architecture, LearnerSettings, profile_settings
from learner.training import UpdateReport

__all__ = [
    "Agent",
    "AgentStateError",
    "Architecture",
    "CONDITIONS",
    "Condition",
    "ConditionError",
    "Correction",
    "EpisodeSummary",
    "Evaluation",
    "Feedback",
    "FeedbackError",
    "HOLD_OFF",
    "HOLD_ON",
    "Hold",
    "LearnerError",
    "LEARNER_PROFILES",
    "LearnerSettings",
    "profile_settings",
    "ModelKind",
    "ObservationError",
    "PUNISHMENT",
    "Prediction",
    "QueryThresholds",
    "REWARD",
    "ResponseTimeModel",
    "SettingsError",
    "StepResult",
    "UNSURE",
    "UpdateCancelled",
    "Unsure",
    "UpdateReport",
    "get_condition",
    "grace_period",
]
