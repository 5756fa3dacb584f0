"""The one teaching loop, for people and simulated teachers alike (no pygame, no wall clock of its own).

- ``session.teacher``: the ``Teacher`` protocol and the ``TeachingView`` a teacher decides on.
- ``session.gate``: a person's key presses as a ``Teacher`` (``FeedbackGate``).
- ``session.simulated``: the oracle teacher with mistakes of Sect. 4.1.1 (``SimulatedTeacher``).
- ``session.scripted``: the scripted participant's tapping rules of headless study runs (``ScriptedTeacher``,
  ``TappingSettings``).
- ``session.humanlike``: a scripted participant that holds corrections and taps evaluations as people do
  (``HumanLikeParticipant``, its key actions, ``apply_key_actions``).
- ``session.oracle``: a task's oracle consulted at looks, reset once per episode (``EpisodeOracle``).
- ``session.loop``: ``TeachingSession``, decide -> feedback -> step -> record -> episode end -> update.
- ``session.evaluation``: the one greedy evaluation of a final policy.
- ``session.background``: a final evaluation that goes on after its session closed, stored when done.
- ``session.recorders``: every step to the study store, or episodes only for sweeps.
- ``session.audit``: the labels of a simulated run against the oracle (``LabelAudit``); ``session.informativeness``:
  whether the agent's queries fall where it is wrong (``InformativenessAudit``, ``InformativenessReport``).
- ``session.plan``: a teaching session's plan; ``session.clock``: simulated time and decision ticks.
- ``session.live``: the sessions behind the app's game screens, paced by its frame loop (``LiveSession``).
"""

from session.audit import LabelAudit, LabelTally
from session.clock import DecisionTicker, SessionLength, SimulatedClock
from session.environment import EpisodeEnvironment
from session.errors import EvaluationCancelled, SessionError
from session.evaluation import EvaluationEpisode, EvaluationProgress, PolicyEvaluator, evaluate_policy
from session.gate import FeedbackGate, Given, feedback_kind
from session.humanlike import (
    HumanLikeParticipant,
    HumanLikeSettings,
    HumanLikeTally,
    KeyAction,
    KeyTarget,
    PressCorrection,
    ReleaseCorrection,
    Tap,
    apply_key_actions,
)
from session.informativeness import InformativenessAudit, InformativenessReport
from session.loop import SessionCounts, TeachingSession
from session.oracle import EpisodeOracle
from session.plan import TeachingPlan
from session.recorders import EPISODE_LOG_COLUMNS, EpisodeLog, Recorder, StoreRecorder, WallTime
from session.scripted import ScriptedTeacher, TappingSettings
from session.simulated import TEACHER_MODELS, SimulatedTeacher, TeacherConfig, TeacherObservation, TeacherTally
from session.teacher import Teacher, TeachingView

__all__ = [
    "EPISODE_LOG_COLUMNS",
    "TEACHER_MODELS",
    "DecisionTicker",
    "EpisodeEnvironment",
    "EpisodeLog",
    "EpisodeOracle",
    "EvaluationCancelled",
    "EvaluationEpisode",
    "EvaluationProgress",
    "FeedbackGate",
    "Given",
    "HumanLikeParticipant",
    "HumanLikeSettings",
    "HumanLikeTally",
    "InformativenessAudit",
    "InformativenessReport",
    "KeyAction",
    "KeyTarget",
    "LabelAudit",
    "LabelTally",
    "PolicyEvaluator",
    "PressCorrection",
    "Recorder",
    "ReleaseCorrection",
    "ScriptedTeacher",
    "TappingSettings",
    "SessionCounts",
    "SessionError",
    "SessionLength",
    "SimulatedClock",
    "SimulatedTeacher",
    "StoreRecorder",
    "Tap",
    "TeacherConfig",
    "TeacherObservation",
    "TeacherTally",
    "Teacher",
    "TeachingPlan",
    "TeachingSession",
    "TeachingView",
    "WallTime",
    "apply_key_actions",
    "evaluate_policy",
    "feedback_kind",
]
