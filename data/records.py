"""Record types of the study store, as frozen dataclasses checked on construction.

One ``StepRecord`` per decision of the agent (Algorithm 3 of the paper: policy
action, epistemic and aleatoric uncertainty, the query and its cause, the
teacher's feedback, passive rewarding, whether an update ran), and for a
simulated run a ``StepAuditRecord`` beside it (the oracle's action, whether the
teacher's label was right, the teacher's region); one
``EpisodeRecord`` per episode with the counts the paper reports (Tables 1-5,
Fig. 6); questionnaire answers (``AnswerRecord``), events with a JSON payload
(``EventRecord``), participants, sessions and phase attempts. Times are supplied
by the caller: ``monotonic_time`` from the app's clock, ``wall_time`` as Unix time.
"""

from __future__ import annotations

import json
import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field, fields
from operator import attrgetter
from types import MappingProxyType
from typing import Any

from common.vocabulary import (
    EPISODE_COUNT_FIELDS,
    EpisodeCounts,
    FeedbackKind,
    ParticipantKind,
    ParticipantStatus,
    PhaseStatus,
    QueryCause,
    SessionKind,
    SessionStatus,
)
from data.checks import check_bool, check_choice, check_float, check_int, check_text, fail
from data.errors import RecordError
from data.observations import ObservationBlob

FEEDBACK_KINDS = tuple(kind.value for kind in FeedbackKind)
"""Feedback kinds of a step; the label is the corrected action, h = +1 / -1, or hold on (1) / off (0)."""
QUERY_CAUSES = tuple(cause.value for cause in QueryCause)
SESSION_KINDS = tuple(kind.value for kind in SessionKind)
SESSION_STATUSES = tuple(status.value for status in SessionStatus)
PARTICIPANT_KINDS = tuple(kind.value for kind in ParticipantKind)
PARTICIPANT_STATUSES = tuple(status.value for status in ParticipantStatus)
PHASE_STATUSES = tuple(status.value for status in PhaseStatus)
EVENT_KIND_PATTERN = re.compile(r"[a-z][a-z0-9_]{0,63}")
EVENT_KINDS = (
    "consent",
    "consent_declined",
    "pause",
    "resume",
    "phase_redone",
    "window_close",
    "session_interrupted",
    "withdrawn",
    "store_opened",
    "excluded",
    "experimenter_note",
    "erased",
    "informativeness",
)
"""Event kinds the project writes; any lower-case snake_case kind is accepted."""


def _frozen_json(record: str, name: str, value: Mapping[str, Any] | None) -> Mapping[str, Any]:
    """A read-only copy of a JSON object (checked serialisable now, not at write time)."""
    value = {} if value is None else value
    if not isinstance(value, Mapping):
        raise fail(record, name, "a mapping (a JSON object)", value)
    try:
        text = json.dumps(dict(value), allow_nan=False, sort_keys=True)
    except (TypeError, ValueError) as error:
        raise RecordError(f"{record}.{name}: expected JSON-serialisable values, got {value!r} ({error})") from error
    return MappingProxyType(json.loads(text))


def to_json(mapping: Mapping[str, Any]) -> str:
    """The canonical JSON text of a record's payload or settings."""
    return json.dumps(dict(mapping), allow_nan=False, sort_keys=True, separators=(",", ":"))


@dataclass(frozen=True, slots=True)
class StepRecord:
    """One decision of the agent in a session (one pass of Algorithm 3)."""

    session_id: int
    step_index: int
    """0-based decision index within the session (unique, increasing)."""
    episode_index: int
    episode_step: int
    """0-based decision index within the episode."""
    monotonic_time: float
    """Seconds from the app's monotonic origin (the clock handed to ``agent.step``)."""
    wall_time: float
    """Unix time of the decision."""
    policy_action: int
    """The action the policy chose."""
    executed_action: int
    """The action executed (the teacher's correction overrides the policy)."""
    env_reward: float = 0.0
    observation: ObservationBlob | None = None
    feedback_kind: str | None = None
    """'correction', 'reward', 'punishment', 'hold', 'unsure' or None (no feedback at this step)."""
    feedback_label: int | None = None
    """The corrected action, h (+1 / -1), or hold on (1) / off (0); None for 'unsure' and no feedback."""
    passive: bool = False
    """Passive rewarding labelled this step with h = +1 (Sect. 3.3)."""
    epistemic_uncertainty: float | None = None
    aleatoric_uncertainty: float | None = None
    query: bool = False
    """The agent asked for feedback (the smiley was shown)."""
    query_cause: str | None = None
    """'epistemic', 'aleatoric', 'both' when ``query``; None otherwise."""
    updated: bool = False
    """A policy update ran at this step."""

    def __post_init__(self) -> None:
        name = "StepRecord"
        for key in ("session_id", "step_index", "episode_index", "episode_step", "policy_action", "executed_action"):
            check_int(name, key, getattr(self, key), None if key.endswith("action") else 0)
        for key in ("monotonic_time", "wall_time", "env_reward"):
            check_float(name, key, getattr(self, key))
        for key in ("epistemic_uncertainty", "aleatoric_uncertainty"):
            check_float(name, key, getattr(self, key), optional=True)
        for key in ("passive", "query", "updated"):
            check_bool(name, key, getattr(self, key))
        if self.observation is not None and not isinstance(self.observation, ObservationBlob):
            raise fail(
                name,
                "observation",
                "an ObservationBlob (see encode_observation) or None",
                type(self.observation).__name__,
            )
        check_choice(name, "feedback_kind", self.feedback_kind, FEEDBACK_KINDS, optional=True)
        _check_feedback_label(self.feedback_kind, self.feedback_label)
        check_choice(name, "query_cause", self.query_cause, QUERY_CAUSES, optional=True)
        if self.query != (self.query_cause is not None):
            raise fail(name, "query_cause", "a cause exactly when query is True", (self.query, self.query_cause))


@dataclass(frozen=True, slots=True)
class StepAuditRecord:
    """What the oracle said of one stored decision of a simulated run (``session.InformativenessAudit``).

    Kept in a table of its own beside ``steps`` (``data.schema.STEP_AUDITS``), not as columns of
    ``StepRecord``: only a simulated teacher knows the oracle, so a person's steps have no audit,
    and a store made before audits existed keeps its steps table as it is. Whether the agent's
    action was the oracle's is ``policy_action == oracle_action`` of the step and its audit.
    """

    session_id: int
    step_index: int
    """The audited step (``StepRecord.step_index`` of the same session)."""
    oracle_action: int | None = None
    """The oracle expert's action in the step's state; None when it was not known."""
    label_right: bool | None = None
    """The step's teacher label agrees with the oracle where it lands (``session.audit.label_is_right``:
    a correction at s_t, an evaluation of (s_{t-1}, a_{t-1})); None without a label."""
    in_region: bool | None = None
    """The state is in the teacher's inconsistency region; None when the teacher has no region."""

    def __post_init__(self) -> None:
        name = "StepAuditRecord"
        check_int(name, "session_id", self.session_id)
        check_int(name, "step_index", self.step_index)
        if self.oracle_action is not None:
            check_int(name, "oracle_action", self.oracle_action, None)
        for key in ("label_right", "in_region"):
            if getattr(self, key) is not None:
                check_bool(name, key, getattr(self, key))

    def agent_right(self, step: StepRecord) -> bool | None:
        """Whether ``step``'s policy action is the oracle's (None when the oracle's is not known)."""
        if (step.session_id, step.step_index) != (self.session_id, self.step_index):
            raise RecordError(
                f"StepAuditRecord of step {self.step_index} of session {self.session_id}: expected that step, "
                f"got step {step.step_index} of session {step.session_id}"
            )
        return None if self.oracle_action is None else step.policy_action == self.oracle_action


def _check_feedback_label(kind: str | None, label: Any) -> None:
    expected = {
        None: (None,),
        FeedbackKind.UNSURE: (None,),
        FeedbackKind.REWARD: (1,),
        FeedbackKind.PUNISHMENT: (-1,),
        FeedbackKind.HOLD: (0, 1),
    }
    if kind == FeedbackKind.CORRECTION:
        check_int("StepRecord", "feedback_label", label, None)
        return
    allowed = expected[kind]
    if label not in allowed or isinstance(label, bool):
        shown = " or ".join("None" if a is None else str(a) for a in allowed)
        raise fail("StepRecord", "feedback_label", f"{shown} for feedback kind {kind!r}", label)


EPISODE_COLUMNS: tuple[str, ...] = (
    "session_id",
    "episode_index",
    "episode_return",
    *EPISODE_COUNT_FIELDS,
    "evaluation",
    "wall_time",
)
"""The columns of a stored episode (``data.schema``'s ``episodes``), in order: an ``EpisodeRecord``'s fields with
its ``EpisodeCounts`` spelled out."""
_COUNT_INTEGERS = tuple(f.name for f in fields(EpisodeCounts) if f.type == "int")
_COUNT_RATIOS = tuple(f.name for f in fields(EpisodeCounts) if f.type == "float")


@dataclass(frozen=True, slots=True, init=False)
class EpisodeRecord:
    """One episode of a session with the paper's counts (Tables 1-5) and uncertain ratios (Fig. 6).

    The counters are one ``EpisodeCounts`` (``counts``), the type the agent and the
    simulated runs count in; each of its fields reads as the record's own too
    (``record.corrections``), as the columns of the stored episode hold them
    (``EPISODE_COLUMNS``). Built with the counts as keywords,
    ``EpisodeRecord(session_id, episode_index, episode_return, length, corrections=1, ...)``,
    or from an ``EpisodeCounts`` (``from_counts``, or ``counts=``).
    """

    session_id: int
    episode_index: int
    episode_return: float
    """Sum of the environment's rewards."""
    counts: EpisodeCounts
    """The episode's counters: its length (decisions), feedback counts, queries and uncertain ratios."""
    evaluation: bool = False
    """Played without feedback to measure the final policy."""
    wall_time: float | None = None
    """Unix time at the end of the episode."""

    def __init__(
        self,
        session_id: int,
        episode_index: int,
        episode_return: float,
        length: int | None = None,
        *,
        counts: EpisodeCounts | None = None,
        evaluation: bool = False,
        wall_time: float | None = None,
        **count_fields: int | float,
    ) -> None:
        if counts is None:
            if length is None:
                raise TypeError("EpisodeRecord(): expected the episode's length (or its counts), got neither")
            counts = EpisodeCounts(length=length, **count_fields)
        elif length is not None or count_fields:
            raise TypeError("EpisodeRecord(): expected the counts either as counts= or as keywords, got both")
        given = {"session_id": session_id, "episode_index": episode_index, "episode_return": episode_return}
        for name, value in {**given, "counts": counts, "evaluation": evaluation, "wall_time": wall_time}.items():
            object.__setattr__(self, name, value)
        self._check()

    @classmethod
    def from_counts(
        cls,
        session_id: int,
        episode_index: int,
        episode_return: float,
        counts: EpisodeCounts,
        *,
        evaluation: bool = False,
        wall_time: float | None = None,
    ) -> EpisodeRecord:
        """The record of an episode with ``counts``."""
        return cls(
            session_id, episode_index, float(episode_return), counts=counts, evaluation=evaluation, wall_time=wall_time
        )

    def _check(self) -> None:
        name = "EpisodeRecord"
        for key in ("session_id", "episode_index", *_COUNT_INTEGERS):
            check_int(name, key, getattr(self, key))
        check_float(name, "episode_return", self.episode_return)
        check_float(name, "wall_time", self.wall_time, optional=True)
        check_bool(name, "evaluation", self.evaluation)
        for key in _COUNT_RATIOS:
            ratio = getattr(self, key)
            check_float(name, key, ratio)
            if not 0.0 <= ratio <= 1.0:
                raise fail(name, key, "a share between 0 and 1", ratio)
        low, high = max(self.queries_epistemic, self.queries_aleatoric), self.queries_epistemic + self.queries_aleatoric
        if not low <= self.queries_total <= high:
            raise fail(
                name, "queries_total", f"between {low} and {high} (from the per-cause counts)", self.queries_total
            )
        if self.queries_total > self.length:
            raise fail(name, "queries_total", f"at most the episode length {self.length}", self.queries_total)


for _name in EPISODE_COUNT_FIELDS:  # record.length, record.corrections, ...: the fields of its counts
    setattr(EpisodeRecord, _name, property(attrgetter(f"counts.{_name}"), doc=f"``counts.{_name}``."))
del _name


def summarize_episode(
    steps: Iterable[StepRecord],
    *,
    epistemic_threshold: float,
    aleatoric_threshold: float,
    evaluation: bool = False,
    wall_time: float | None = None,
) -> EpisodeRecord:
    """The ``EpisodeRecord`` of one episode's steps: return, length, counts and uncertain ratios.

    A step is uncertain when its uncertainty is strictly above the threshold; a
    missing uncertainty (None) counts as not uncertain.
    """
    steps = tuple(steps)
    if not steps:
        raise RecordError("summarize_episode: expected the steps of one episode, got none")
    keys = {(s.session_id, s.episode_index) for s in steps}
    if len(keys) != 1:
        raise RecordError(f"summarize_episode: expected steps of one episode, got (session, episode) {sorted(keys)}")
    ((session_id, episode_index),) = keys

    def above(value: float | None, threshold: float) -> bool:
        return value is not None and value > threshold

    epistemic = [above(s.epistemic_uncertainty, epistemic_threshold) for s in steps]
    aleatoric = [above(s.aleatoric_uncertainty, aleatoric_threshold) for s in steps]
    kinds = [s.feedback_kind for s in steps]
    counts = EpisodeCounts.from_tallies(
        len(steps),
        corrections=kinds.count(FeedbackKind.CORRECTION),
        rewards=kinds.count(FeedbackKind.REWARD),
        punishments=kinds.count(FeedbackKind.PUNISHMENT),
        passive_rewards=sum(s.passive for s in steps),
        queries_epistemic=sum(s.query_cause in (QueryCause.EPISTEMIC, QueryCause.BOTH) for s in steps),
        queries_aleatoric=sum(s.query_cause in (QueryCause.ALEATORIC, QueryCause.BOTH) for s in steps),
        queries_total=sum(s.query for s in steps),
        uncertain_epistemic=sum(epistemic),
        uncertain_aleatoric=sum(aleatoric),
        uncertain_any=sum(e or a for e, a in zip(epistemic, aleatoric, strict=True)),
    )
    return EpisodeRecord.from_counts(
        session_id,
        episode_index,
        float(sum(s.env_reward for s in steps)),
        counts,
        evaluation=evaluation,
        wall_time=wall_time,
    )


@dataclass(frozen=True, slots=True)
class ParticipantRecord:
    """A participant: a person of the user study, a pilot, the app's scripted participant, or a simulated
    teacher's runs ("sim")."""

    participant_id: str
    kind: str
    """'human', 'pilot', 'scripted' or 'simulated'."""
    created_wall: float
    participant_index: int | None = None
    """0-based registration index among the participants of the same kind (selects the order); None for simulated."""
    order_id: int | None = None
    practice_seed: int | None = None
    status: str = ParticipantStatus.ACTIVE
    """'active', 'withdrawn', 'finished' or 'erased'."""

    def __post_init__(self) -> None:
        check_text("ParticipantRecord", "participant_id", self.participant_id)
        check_choice("ParticipantRecord", "kind", self.kind, PARTICIPANT_KINDS)
        check_choice("ParticipantRecord", "status", self.status, PARTICIPANT_STATUSES)


@dataclass(frozen=True, slots=True)
class SessionRecord:
    """A teaching session of a participant with one condition, a practice phase, or a simulated run."""

    participant_id: str
    kind: str
    """'teaching', 'practice' or 'simulated'."""
    task: str
    started_wall: float
    condition: str | None = None
    """The condition (for simulated runs: the method, e.g. 'ICREATe', 'HG-DAgger')."""
    seed: int | None = None
    position: int | None = None
    """1-based position of the condition in the participant's order (teaching sessions)."""
    order_id: int | None = None
    phase_id: str | None = None
    attempt: int = 1
    """Attempt of the phase this session belongs to (2 and more: the phase was redone)."""
    settings: Mapping[str, Any] = field(default_factory=dict)
    """JSON object with anything else needed to reproduce the run (teacher model, decision rate...)."""
    session_id: int | None = None
    """Assigned by the store."""
    status: str = SessionStatus.RUNNING
    ended_wall: float | None = None

    def __post_init__(self) -> None:
        name = "SessionRecord"
        check_text(name, "participant_id", self.participant_id)
        check_choice(name, "kind", self.kind, SESSION_KINDS)
        check_text(name, "task", self.task)
        check_float(name, "started_wall", self.started_wall)
        check_text(name, "condition", self.condition, optional=self.kind == SessionKind.PRACTICE)
        if self.seed is not None:
            check_int(name, "seed", self.seed)
        check_int(name, "attempt", self.attempt, 1)
        check_choice(name, "status", self.status, SESSION_STATUSES)
        object.__setattr__(self, "settings", _frozen_json(name, "settings", self.settings))


@dataclass(frozen=True, slots=True)
class AnswerRecord:
    """One item of a submitted questionnaire form, with the raw value the participant chose."""

    participant_id: str
    instrument: str
    version: str
    item: str
    value: int
    wall_time: float
    condition: str | None = None
    phase_id: str | None = None
    attempt: int = 1
    session_id: int | None = None
    form_id: int | None = None
    """All items submitted together share a form id (assigned by the store)."""


TEXT_ANSWER_KINDS = ("free_text", "ranking")


@dataclass(frozen=True, slots=True)
class TextAnswerRecord:
    """One free-text or ranking item of a submitted form (table ``text_answers``, see ``data.schema``).

    ``kind`` 'free_text': ``text`` is what was typed ('' when left empty, None for
    "prefer not to say"). ``kind`` 'ranking': ``text`` is the JSON array of
    ``{"option", "label"}`` in rank order; ``ranking`` gives it as (option, label) pairs.
    """

    participant_id: str
    instrument: str
    version: str
    item: str
    kind: str
    text: str | None
    wall_time: float
    condition: str | None = None
    phase_id: str | None = None
    attempt: int = 1
    session_id: int | None = None
    form_id: int | None = None

    def __post_init__(self) -> None:
        check_choice("TextAnswerRecord", "kind", self.kind, TEXT_ANSWER_KINDS)

    @property
    def ranking(self) -> tuple[tuple[str, str], ...]:
        """(option id, label shown) in rank order, rank 1 first (a ranking item only)."""
        if self.kind != "ranking" or self.text is None:
            raise ValueError(f"item {self.item!r} of {self.instrument} is a {self.kind} answer, not a ranking")
        return tuple((entry["option"], entry["label"]) for entry in json.loads(self.text))


@dataclass(frozen=True, slots=True)
class EventRecord:
    """Something that happened: consent, a declined consent, pause, resume, a redone phase, window close..."""

    kind: str
    wall_time: float
    participant_id: str | None = None
    session_id: int | None = None
    monotonic_time: float | None = None
    payload: Mapping[str, Any] = field(default_factory=dict)
    event_id: int | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.kind, str) or not EVENT_KIND_PATTERN.fullmatch(self.kind):
            raise fail("EventRecord", "kind", "a lower-case snake_case name such as 'pause'", self.kind)
        check_float("EventRecord", "wall_time", self.wall_time)
        check_float("EventRecord", "monotonic_time", self.monotonic_time, optional=True)
        object.__setattr__(self, "payload", _frozen_json("EventRecord", "payload", self.payload))


@dataclass(frozen=True, slots=True)
class PhaseAttempt:
    """One attempt at a phase of the plan: started, and completed or not (interrupted)."""

    participant_id: str
    phase_id: str
    attempt: int
    kind: str
    started_wall: float
    status: str
    """'started' (still running, or interrupted) or 'completed'."""
    ended_wall: float | None = None
