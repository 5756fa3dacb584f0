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
import math
import re
import zlib
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np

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
from data.errors import RecordError

FEEDBACK_KINDS = tuple(kind.value for kind in FeedbackKind)
"""Feedback kinds of a step; the label is the corrected action, h = +1 / -1, or hold on (1) / off (0)."""
QUERY_CAUSES = tuple(cause.value for cause in QueryCause)
OBSERVATION_CODECS = ("raw", "zlib")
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
COMPRESS_ABOVE_BYTES = 4096
MAX_OBSERVATION_BYTES = 64 * 2**20
"""The largest observation a blob may hold (64 MiB; a stack of four 84x84 frames is 28 KiB, an RGB
Atari screen 100 KiB): a stored shape beyond it is refused before anything is decompressed."""


def _fail(record: str, name: str, expected: str, value: Any) -> RecordError:
    return RecordError(f"{record}.{name}: expected {expected}, got {value!r}")


def _check_int(record: str, name: str, value: Any, minimum: int | None = 0) -> None:
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        raise _fail(record, name, "an integer", value)
    if minimum is not None and value < minimum:
        raise _fail(record, name, f"an integer >= {minimum}", value)


def _check_float(record: str, name: str, value: Any, *, optional: bool = False) -> None:
    if value is None and optional:
        return
    if isinstance(value, bool) or not isinstance(value, int | float | np.floating | np.integer) or math.isnan(value):
        raise _fail(record, name, "a number" + (" or None" if optional else ""), value)


def _check_bool(record: str, name: str, value: Any) -> None:
    if not isinstance(value, bool | np.bool_):
        raise _fail(record, name, "True or False", value)


def _check_choice(record: str, name: str, value: Any, choices: tuple[str, ...], *, optional: bool = False) -> None:
    if value is None and optional:
        return
    if value not in choices:
        shown = ", ".join(repr(c) for c in choices) + (" or None" if optional else "")
        raise _fail(record, name, f"one of {shown}", value)


def _check_text(record: str, name: str, value: Any, *, optional: bool = False) -> None:
    if value is None and optional:
        return
    if not isinstance(value, str) or not value:
        raise _fail(record, name, "a non-empty string" + (" or None" if optional else ""), value)


def _frozen_json(record: str, name: str, value: Mapping[str, Any] | None) -> Mapping[str, Any]:
    """A read-only copy of a JSON object (checked serialisable now, not at write time)."""
    value = {} if value is None else value
    if not isinstance(value, Mapping):
        raise _fail(record, name, "a mapping (a JSON object)", value)
    try:
        text = json.dumps(dict(value), allow_nan=False, sort_keys=True)
    except (TypeError, ValueError) as error:
        raise RecordError(f"{record}.{name}: expected JSON-serialisable values, got {value!r} ({error})") from error
    return MappingProxyType(json.loads(text))


def to_json(mapping: Mapping[str, Any]) -> str:
    """The canonical JSON text of a record's payload or settings."""
    return json.dumps(dict(mapping), allow_nan=False, sort_keys=True, separators=(",", ":"))


@dataclass(frozen=True, slots=True)
class ObservationBlob:
    """An observation as stored: its bytes (raw or zlib-compressed), dtype string and shape."""

    data: bytes
    dtype: str
    """numpy dtype string with byte order, e.g. ``'|u1'``, ``'<f4'``."""
    shape: tuple[int, ...]
    codec: str = "raw"

    def __post_init__(self) -> None:
        _check_choice("ObservationBlob", "codec", self.codec, OBSERVATION_CODECS)
        if not isinstance(self.data, bytes):
            raise _fail("ObservationBlob", "data", "bytes", type(self.data).__name__)


def encode_observation(
    observation: np.ndarray | None, codec: str = "auto", *, compress_above: int = COMPRESS_ABOVE_BYTES
) -> ObservationBlob | None:
    """Pack an observation for a ``StepRecord``; ``codec`` "auto" compresses arrays of ``compress_above`` bytes or more.

    ``None`` stays None (a session may store no observations, e.g. large pixels).
    """
    if observation is None:
        return None
    array = np.ascontiguousarray(observation)
    if array.dtype.hasobject:
        raise RecordError(f"observation: expected a numeric array, got dtype {array.dtype}")
    if array.nbytes > MAX_OBSERVATION_BYTES:
        raise RecordError(f"observation: expected at most {MAX_OBSERVATION_BYTES} bytes, got {array.nbytes}")
    raw = array.tobytes()
    if codec == "auto":
        codec = "zlib" if len(raw) >= compress_above else "raw"
    _check_choice("observation", "codec", codec, (*OBSERVATION_CODECS, "auto"))
    data = zlib.compress(raw, 1) if codec == "zlib" else raw
    return ObservationBlob(data=data, dtype=array.dtype.str, shape=tuple(int(n) for n in array.shape), codec=codec)


def observation_nbytes(dtype: str, shape: tuple[int, ...]) -> int:
    """The bytes an array of ``dtype`` and ``shape`` holds, checked: a numeric dtype, sizes >= 0, at most the cap."""
    try:
        kind = np.dtype(dtype)
    except TypeError as error:
        raise RecordError(f"observation blob: expected a numpy dtype string such as '<f4', got {dtype!r}") from error
    if kind.hasobject or kind.itemsize == 0:
        raise RecordError(f"observation blob: expected a numeric dtype, got {dtype!r}")
    if not isinstance(shape, tuple) or any(isinstance(n, bool) or not isinstance(n, int) or n < 0 for n in shape):
        raise RecordError(f"observation blob: expected a shape of sizes >= 0, got {shape!r}")
    nbytes = math.prod(shape) * kind.itemsize
    if nbytes > MAX_OBSERVATION_BYTES:
        raise RecordError(
            f"observation blob: expected at most {MAX_OBSERVATION_BYTES} bytes, got a shape {shape} of {dtype!r} "
            f"that needs {nbytes}"
        )
    return nbytes


def _inflate(data: bytes, expected: int, dtype: str, shape: tuple[int, ...]) -> bytes:
    """zlib ``data`` decompressed to exactly ``expected`` bytes; at most ``expected`` + 1 are ever produced."""
    what = f"{expected} bytes for shape {shape} of {dtype!r}"
    inflater = zlib.decompressobj()
    try:
        raw = inflater.decompress(data, expected + 1)  # a max_length of 0 would mean no limit: never pass 0
    except zlib.error as error:
        raise RecordError(
            f"observation blob: expected zlib data of {what}, got data zlib cannot read ({error})"
        ) from error
    if len(raw) > expected:
        raise RecordError(
            f"observation blob: expected zlib data of {what}, got data that decompresses to more "
            "(refused without decompressing the rest)"
        )
    if not inflater.eof:
        raise RecordError(f"observation blob: expected zlib data of {what}, got a stream that ends early")
    if len(raw) != expected:
        raise RecordError(f"observation blob: expected zlib data of {what}, got {len(raw)} bytes")
    if inflater.unused_data:
        raise RecordError(f"observation blob: expected one zlib stream, got {len(inflater.unused_data)} bytes after it")
    return raw


def decode_observation(blob: ObservationBlob) -> np.ndarray:
    """The array a blob holds (a fresh, writable array).

    The blob's dtype and shape say how many bytes it may hold (at most ``MAX_OBSERVATION_BYTES``):
    compressed data is decompressed only that far, so a zip bomb is refused, not expanded.
    """
    expected = observation_nbytes(blob.dtype, tuple(blob.shape))
    if blob.codec == "zlib":
        raw = _inflate(blob.data, expected, blob.dtype, tuple(blob.shape))
    elif len(blob.data) != expected:
        raise RecordError(
            f"observation blob: expected {expected} raw bytes for shape {tuple(blob.shape)} of {blob.dtype!r}, "
            f"got {len(blob.data)}"
        )
    else:
        raw = blob.data
    return np.frombuffer(raw, dtype=np.dtype(blob.dtype)).reshape(blob.shape).copy()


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
            _check_int(name, key, getattr(self, key), None if key.endswith("action") else 0)
        for key in ("monotonic_time", "wall_time", "env_reward"):
            _check_float(name, key, getattr(self, key))
        for key in ("epistemic_uncertainty", "aleatoric_uncertainty"):
            _check_float(name, key, getattr(self, key), optional=True)
        for key in ("passive", "query", "updated"):
            _check_bool(name, key, getattr(self, key))
        if self.observation is not None and not isinstance(self.observation, ObservationBlob):
            raise _fail(
                name,
                "observation",
                "an ObservationBlob (see encode_observation) or None",
                type(self.observation).__name__,
            )
        _check_choice(name, "feedback_kind", self.feedback_kind, FEEDBACK_KINDS, optional=True)
        _check_feedback_label(self.feedback_kind, self.feedback_label)
        _check_choice(name, "query_cause", self.query_cause, QUERY_CAUSES, optional=True)
        if self.query != (self.query_cause is not None):
            raise _fail(name, "query_cause", "a cause exactly when query is True", (self.query, self.query_cause))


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
        _check_int(name, "session_id", self.session_id)
        _check_int(name, "step_index", self.step_index)
        if self.oracle_action is not None:
            _check_int(name, "oracle_action", self.oracle_action, None)
        for key in ("label_right", "in_region"):
            if getattr(self, key) is not None:
                _check_bool(name, key, getattr(self, key))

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
        _check_int("StepRecord", "feedback_label", label, None)
        return
    allowed = expected[kind]
    if label not in allowed or isinstance(label, bool):
        shown = " or ".join("None" if a is None else str(a) for a in allowed)
        raise _fail("StepRecord", "feedback_label", f"{shown} for feedback kind {kind!r}", label)


@dataclass(frozen=True, slots=True)
class EpisodeRecord:
    """One episode of a session with the paper's counts (Tables 1-5) and uncertain ratios (Fig. 6)."""

    session_id: int
    episode_index: int
    episode_return: float
    """Sum of the environment's rewards."""
    length: int
    """Number of decisions."""
    corrections: int = 0
    rewards: int = 0
    punishments: int = 0
    passive_rewards: int = 0
    queries_epistemic: int = 0
    """Queries caused by epistemic uncertainty (cause 'epistemic' or 'both')."""
    queries_aleatoric: int = 0
    """Queries caused by aleatoric uncertainty (cause 'aleatoric' or 'both')."""
    queries_total: int = 0
    """Steps with a query (a 'both' query counts once)."""
    uncertain_ratio_epistemic: float = 0.0
    """Share of the episode's steps with epistemic uncertainty above its threshold."""
    uncertain_ratio_aleatoric: float = 0.0
    uncertain_ratio_any: float = 0.0
    """Share of steps above either threshold."""
    evaluation: bool = False
    """Played without feedback to measure the final policy."""
    wall_time: float | None = None
    """Unix time at the end of the episode."""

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
        """The record of an episode with ``counts`` (``EpisodeCounts`` carries the same names)."""
        return cls(
            session_id=session_id,
            episode_index=episode_index,
            episode_return=float(episode_return),
            **counts.as_dict(),
            evaluation=evaluation,
            wall_time=wall_time,
        )

    @property
    def counts(self) -> EpisodeCounts:
        """The episode's counters as one ``EpisodeCounts``."""
        return EpisodeCounts(**{name: getattr(self, name) for name in EPISODE_COUNT_FIELDS})

    def __post_init__(self) -> None:
        name = "EpisodeRecord"
        for key in (
            "session_id",
            "episode_index",
            "length",
            "corrections",
            "rewards",
            "punishments",
            "passive_rewards",
            "queries_epistemic",
            "queries_aleatoric",
            "queries_total",
        ):
            _check_int(name, key, getattr(self, key))
        _check_float(name, "episode_return", self.episode_return)
        _check_float(name, "wall_time", self.wall_time, optional=True)
        _check_bool(name, "evaluation", self.evaluation)
        ratios = (self.uncertain_ratio_epistemic, self.uncertain_ratio_aleatoric, self.uncertain_ratio_any)
        for key, ratio in zip(
            ("uncertain_ratio_epistemic", "uncertain_ratio_aleatoric", "uncertain_ratio_any"), ratios, strict=True
        ):
            _check_float(name, key, ratio)
            if not 0.0 <= ratio <= 1.0:
                raise _fail(name, key, "a share between 0 and 1", ratio)
        low, high = max(self.queries_epistemic, self.queries_aleatoric), self.queries_epistemic + self.queries_aleatoric
        if not low <= self.queries_total <= high:
            raise _fail(
                name, "queries_total", f"between {low} and {high} (from the per-cause counts)", self.queries_total
            )
        if self.queries_total > self.length:
            raise _fail(name, "queries_total", f"at most the episode length {self.length}", self.queries_total)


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
        _check_text("ParticipantRecord", "participant_id", self.participant_id)
        _check_choice("ParticipantRecord", "kind", self.kind, PARTICIPANT_KINDS)
        _check_choice("ParticipantRecord", "status", self.status, PARTICIPANT_STATUSES)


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
        _check_text(name, "participant_id", self.participant_id)
        _check_choice(name, "kind", self.kind, SESSION_KINDS)
        _check_text(name, "task", self.task)
        _check_float(name, "started_wall", self.started_wall)
        _check_text(name, "condition", self.condition, optional=self.kind == SessionKind.PRACTICE)
        if self.seed is not None:
            _check_int(name, "seed", self.seed)
        _check_int(name, "attempt", self.attempt, 1)
        _check_choice(name, "status", self.status, SESSION_STATUSES)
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
        _check_choice("TextAnswerRecord", "kind", self.kind, TEXT_ANSWER_KINDS)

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
            raise _fail("EventRecord", "kind", "a lower-case snake_case name such as 'pause'", self.kind)
        _check_float("EventRecord", "wall_time", self.wall_time)
        _check_float("EventRecord", "monotonic_time", self.monotonic_time, optional=True)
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
