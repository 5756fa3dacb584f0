"""The study ledger: participants, their allocation and their phases, kept in a study store.

Who does what. ``study_protocol`` holds the rules as pure functions: the
allocation (``participant_schedule``: order, positions, seeds by participant
index), the phase plan (``phase_plan``) and, in ``study_protocol.progress``, every
phase rule (begin, redo, complete in plan order, withdraw, what a phase allows).
``data.store.StudyStore`` only stores: records, durability, the lock, recovery.
The ledger sits between them: it reads what the store recorded, rebuilds a
participant's ``Progress`` from it (``resume_point``), asks ``progress`` whether a
step is allowed and what state follows, and writes the outcome as records.
Questionnaire answers are checked once, by ``questionnaires.check_answers`` (or
arrive checked from the app's forms).

Protocol. ``add_participant`` fixes a person's order and seeds at registration;
``progress`` rebuilds their place in the plan from the recorded phase attempts;
``begin_phase`` / ``complete_phase`` keep the plan order (a completed phase is
never begun again; beginning one begun before records a ``phase_redone`` event
and interrupts its running sessions); ``start_phase_session`` and
``record_questionnaire`` file sessions and forms (the questionnaires and the
other forms alike) under the current phase;
``withdraw`` ends the participation.
"""

from __future__ import annotations

import contextlib
from collections.abc import Mapping, Sequence
from dataclasses import replace
from typing import Any

from data.errors import RecordError, StoreStateError, UnknownRecordError
from data.records import AnswerRecord, EventRecord, ParticipantRecord, PhaseAttempt, SessionRecord
from data.store import StudyStore
from questionnaires import CheckedAnswers, Instrument, builtin_instrument, check_answers
from questionnaires.validation import Answers
from study_protocol import (
    ParticipantSchedule,
    Phase,
    PhaseKind,
    Progress,
    StudyConfig,
    advance,
    begin,
    check_new_participant_id,
    find_phase,
    participant_schedule,
    phase_plan,
    require_begun,
    require_questionnaire_phase,
    require_session_phase,
    resume_point,
    validate_participant_id,
    withdraw,
)


def _who(participant_id: str) -> str:
    return f"participant {participant_id!r}"


def _session_kind(phase: Phase) -> str:
    """The store's session kind of a session phase: a teaching session or the practice."""
    return "teaching" if phase.kind is PhaseKind.SESSION else "practice"


STUDY_KINDS = ("human", "pilot", "scripted")
"""Participants who follow the protocol (each kind numbered from 0); 'simulated' ones only file runs."""


def _next_index(participants: Sequence[ParticipantRecord], kind: str = "human") -> int:
    """The index of the next participant of ``kind`` registered: one after the highest so far (0 for the first).

    Each kind is numbered apart, so pilots and scripted runs take no person's order slot.
    """
    indices = (p.participant_index for p in participants if p.kind == kind and p.participant_index is not None)
    return 1 + max(indices, default=-1)


def _check_study_kind(kind: str) -> str:
    if kind not in STUDY_KINDS:
        raise RecordError(f"expected a participant kind of {', '.join(STUDY_KINDS)}, got {kind!r}")
    return kind


def _require_reason(reason: object, action: str) -> None:
    if not isinstance(reason, str) or not reason.strip():
        raise RecordError(f"{action}: expected a reason (some text), got {reason!r}")


def _checked(instrument: Instrument, answers: Answers | CheckedAnswers) -> CheckedAnswers:
    if not isinstance(answers, CheckedAnswers):
        return check_answers(instrument, answers)
    if answers.instrument != instrument:
        raise RecordError(f"expected answers to {instrument.key}, got answers checked against {answers.instrument.key}")
    return answers


class StudyLedger:
    """The participants and phases of the study kept in ``store`` (which may be read-only, for reading)."""

    def __init__(self, store: StudyStore) -> None:
        self.store = store

    @property
    def config(self) -> StudyConfig:
        """The study configuration fixed at the store's creation (``StoreStateError`` for a simulated-teacher store)."""
        config = self.store.config
        if config is None:
            raise StoreStateError(
                f"{self.store.path} has no study configuration (a simulated-teacher store); "
                "human participants need one: create the store with a StudyConfig"
            )
        return config

    # ------------------------------------------------------------------ participants

    def next_schedule(self, kind: str = "human") -> ParticipantSchedule:
        """The order, positions and seeds the next participant of ``kind`` registered gets."""
        return participant_schedule(self.config, _next_index(self.store.participants(), _check_study_kind(kind)))

    def add_participant(
        self, participant_id: str, *, kind: str = "human", wall_time: float | None = None
    ) -> ParticipantRecord:
        """Register a new participant of ``kind`` (a person, a pilot or a scripted participant).

        The next index of that kind, its order id, positions and seeds are fixed now.
        Raises ``ParticipantIdError`` for an id off the rule and ``DuplicateParticipantError``
        for an id that exists (ignoring case): resume that participant instead.
        """
        self.store.check_writable()
        _check_study_kind(kind)
        config = self.config
        participants = self.store.participants()
        new_id = check_new_participant_id(participant_id, [p.participant_id for p in participants])
        index = _next_index(participants, kind)
        schedule = participant_schedule(config, index)
        recorded = self.store.allocation
        if recorded is not None and schedule.conditions != recorded.order(index):
            raise StoreStateError(
                f"the condition order this package derives for participant index {index} "
                f"{list(schedule.conditions)} differs from the one recorded in {self.store.path} "
                f"{list(recorded.order(index))}; run the study with the version that created it"
            )
        record = ParticipantRecord(
            participant_id=new_id,
            kind=kind,
            created_wall=self.store.now(wall_time),
            participant_index=index,
            order_id=schedule.order_id,
            practice_seed=schedule.practice_seed,
        )
        return self.store.append_participant(record, schedule)

    def add_simulated_participant(
        self, participant_id: str = "sim", *, exist_ok: bool = False, wall_time: float | None = None
    ) -> ParticipantRecord:
        """Register the participant that simulated-teacher runs are filed under (e.g. "sim")."""
        self.store.check_writable()
        validate_participant_id(participant_id)
        if exist_ok:
            with contextlib.suppress(UnknownRecordError):
                existing = self.store.participant(participant_id)
                if existing.kind == "simulated":
                    return existing
        new_id = check_new_participant_id(participant_id, [p.participant_id for p in self.store.participants()])
        record = ParticipantRecord(participant_id=new_id, kind="simulated", created_wall=self.store.now(wall_time))
        return self.store.append_participant(record)

    def schedule(self, participant_id: str) -> ParticipantSchedule:
        """The order, positions and seeds recorded for a human participant at registration."""
        return self.store.schedule(participant_id)

    def plan(self, participant_id: str) -> tuple[Phase, ...]:
        """The participant's phase plan, from the stored configuration and their recorded schedule."""
        return phase_plan(self.config, self.store.schedule(participant_id))

    # ------------------------------------------------------------------ phases and progress

    def progress(self, participant_id: str) -> Progress:
        """Where the participant is: ``progress.current`` is the phase to show (None when done).

        After an interruption this is the start of the first phase not completed,
        with ``redoing`` set if that phase had been begun.
        """
        return self._progress(self.store.participant(participant_id))

    def _progress(self, participant: ParticipantRecord) -> Progress:
        history = self.store.phase_history(participant.participant_id)
        return resume_point(
            self.plan(participant.participant_id),
            [a.phase_id for a in history if a.status == "completed"],
            [a.phase_id for a in history],
            withdrawn=participant.status in ("withdrawn", "erased"),
        )

    def _to_write(self, participant_id: str) -> tuple[ParticipantRecord, Progress]:
        """The participant (with the id as stored) and their progress, for a write (the store must be writable)."""
        self.store.check_writable()
        participant = self.store.participant(participant_id)
        return participant, self._progress(participant)

    def begin_phase(self, participant_id: str, phase_id: str, *, wall_time: float | None = None) -> int:
        """Record that the current phase starts; returns its attempt number (1, or more when redone).

        Beginning a phase that had been begun before (an interruption) records a
        ``phase_redone`` event and interrupts the sessions still running in it; a
        completed phase cannot be begun again.
        """
        participant, state = self._to_write(participant_id)
        pid = participant.participant_id
        begun = begin(state, phase_id, who=_who(pid))
        now = self.store.now(wall_time)
        interrupted: list[int] = []
        event = None
        if state.redoing:
            interrupted = [
                s.session_id for s in self.store.sessions(pid) if s.phase_id == phase_id and s.status == "running"
            ]
            event = EventRecord(
                "phase_redone",
                now,
                participant_id=pid,
                payload={
                    "phase_id": phase_id,
                    "attempt": begun.attempts,
                    "interrupted_attempt": state.attempts,
                    "interrupted_sessions": interrupted,
                },
            )
        kind = str(find_phase(state.plan, phase_id).kind)
        self.store.start_phase_attempt(
            PhaseAttempt(pid, phase_id, begun.attempts, kind, now, "started"),
            interrupted_sessions=interrupted,
            event=event,
        )
        return begun.attempts

    def complete_phase(self, participant_id: str, phase_id: str, *, wall_time: float | None = None) -> Progress:
        """Record that the current phase is done; returns the new progress (the end phase finishes the plan)."""
        participant, state = self._to_write(participant_id)
        pid = participant.participant_id
        require_begun(state, phase_id, "complete", who=_who(pid))
        after = advance(state, phase_id)
        self.store.complete_phase_attempt(
            pid,
            phase_id,
            state.attempts,
            wall_time=self.store.now(wall_time),
            participant_status="finished" if after.finished else None,
        )
        return after

    def withdraw(self, participant_id: str, *, reason: str, wall_time: float | None = None) -> Progress:
        """Record that the participant declined consent or left; no further phase is shown. The new progress.

        ``reason`` is ``consent_declined`` when the consent form was declined, else the experimenter's words.
        """
        participant, state = self._to_write(participant_id)
        pid = participant.participant_id
        _require_reason(reason, "withdraw")
        self.check_change(pid, "withdraw")
        after = withdraw(state)
        event = EventRecord("withdrawn", self.store.now(wall_time), participant_id=pid, payload={"reason": reason})
        self.store.set_participant_status(pid, "withdrawn", event=event)
        return after

    # ------------------------------------------------------------------ the experimenter's records

    def check_change(self, participant_id: str, change: str) -> None:
        """Refuse (``StoreStateError``) a change the participant's record does not allow; works read-only too.

        ``change`` is 'withdraw' (not once withdrawn or erased), 'exclude' (once),
        'note' (not once erased) or 'erase' (once).
        """
        participant = self.store.participant(participant_id)
        pid, status = participant.participant_id, participant.status
        if change == "withdraw" and status in ("withdrawn", "erased"):
            raise StoreStateError(f"{_who(pid)} is {status} already; nothing was changed")
        if change == "exclude" and pid in self.exclusions():
            raise StoreStateError(f"{_who(pid)} is excluded already ({self.exclusions()[pid]!r}); nothing was changed")
        if change in ("note", "erase") and status == "erased":
            raise StoreStateError(f"{_who(pid)} was erased already; nothing was changed")
        if change not in ("withdraw", "exclude", "note", "erase"):
            raise RecordError(f"expected a change of withdraw, exclude, note or erase, got {change!r}")

    def exclude(self, participant_id: str, *, reason: str, wall_time: float | None = None) -> EventRecord:
        """Mark a participant as excluded from the analysis (an ``excluded`` event); their data stay as they are."""
        participant = self._to_write(participant_id)[0]
        pid = participant.participant_id
        _require_reason(reason, "exclude")
        self.check_change(pid, "exclude")
        event = EventRecord("excluded", self.store.now(wall_time), participant_id=pid, payload={"reason": reason})
        return replace(event, event_id=self.store.log_event(event))

    def exclusions(self) -> dict[str, str]:
        """Participant id -> the reason of their exclusion from the analysis (``exclude``)."""
        return {e.participant_id: str(e.payload["reason"]) for e in self.store.events(kind="excluded")}

    def note(self, participant_id: str, text: str, *, wall_time: float | None = None) -> EventRecord:
        """Keep an experimenter's note about a participant (an ``experimenter_note`` event)."""
        pid = self._to_write(participant_id)[0].participant_id
        self.check_change(pid, "note")
        if not isinstance(text, str) or not text.strip():
            raise RecordError(f"a note about {_who(pid)}: expected some text, got {text!r}")
        event = EventRecord("experimenter_note", self.store.now(wall_time), participant_id=pid, payload={"text": text})
        return replace(event, event_id=self.store.log_event(event))

    def notes(self, participant_id: str) -> tuple[EventRecord, ...]:
        """The experimenter's notes about a participant, oldest first."""
        return self.store.events(participant_id=participant_id, kind="experimenter_note")

    def erase(self, participant_id: str, *, reason: str, wall_time: float | None = None) -> dict[str, int]:
        """Erase a participant's data on request (``StudyStore.erase_participant``); what was deleted, per table.

        Kept: the participant row (its order slot, so the allocation stays balanced)
        and an ``erased`` audit event with the time, the reason and the counts.
        """
        participant = self._to_write(participant_id)[0]
        pid = participant.participant_id
        _require_reason(reason, "erase")
        self.check_change(pid, "erase")
        counts = self.erase_counts(pid)
        event = EventRecord(
            "erased",
            self.store.now(wall_time),
            participant_id=pid,
            payload={"reason": reason, "previous_status": participant.status, "records": counts},
        )
        return self.store.erase_participant(pid, event=event)

    def erase_counts(self, participant_id: str) -> dict[str, int]:
        """How many records erasing the participant would delete, per kind (for the confirmation)."""
        pid = self.store.participant(participant_id).participant_id
        sessions = self.store.sessions(pid)
        connection = self.store.connection
        steps = connection.execute(
            "SELECT COUNT(*) FROM steps WHERE session_id IN (SELECT session_id FROM sessions WHERE participant_id = ?)",
            (pid,),
        ).fetchone()[0]
        forms = connection.execute("SELECT COUNT(*) FROM forms WHERE participant_id = ?", (pid,)).fetchone()[0]
        return {
            "sessions": len(sessions),
            "steps": int(steps),
            "forms": int(forms),
            "events": len(self.store.events(participant_id=pid)),
        }

    # ------------------------------------------------------------------ what happens in a phase

    def start_phase_session(
        self,
        participant_id: str,
        phase_id: str,
        *,
        wall_time: float | None = None,
        settings: Mapping[str, Any] | None = None,
    ) -> int:
        """Start the session of the participant's current practice or teaching phase (begun already); its id.

        Condition, position, order id, seed, task and attempt come from the
        recorded schedule and the stored configuration; ``settings`` are stored as
        given (the session's plan, ``record()``, with its decision rate).
        """
        participant, state = self._to_write(participant_id)
        pid = participant.participant_id
        phase = require_session_phase(state, phase_id, who=_who(pid))
        config = self.config
        return self.store.start_session(
            SessionRecord(
                participant_id=pid,
                kind=_session_kind(phase),
                task=config.task,
                started_wall=self.store.now(wall_time),
                condition=phase.condition,
                seed=phase.seed,
                position=phase.position,
                order_id=participant.order_id,
                phase_id=phase_id,
                attempt=state.attempts,
                settings=dict(settings or {}),
            )
        )

    def record_questionnaire(
        self,
        participant_id: str,
        instrument: Instrument | str,
        answers: Answers | CheckedAnswers,
        *,
        phase_id: str | None = None,
        condition: str | None = None,
        session_id: int | None = None,
        wall_time: float | None = None,
        item_times: Mapping[str, float] | None = None,
    ) -> tuple[AnswerRecord, ...]:
        """Store a completed form: every raw answer, in one transaction.

        ``instrument`` is an ``Instrument`` or the id of a built-in one (a ranking of
        the conditions needs the ``Instrument`` with its options filled in,
        ``questionnaires.with_ranking_options``);
        ``answers`` are checked by ``questionnaires.check_answers`` unless they come
        checked (``CheckedAnswers``). With ``phase_id`` (a questionnaire phase that
        is current and begun) the condition and attempt come from the plan, and the
        session defaults to the latest teaching session with that condition.
        ``item_times`` may give the time each item was answered (default: the
        submission time). Raises ``questionnaires.AnswerError`` (nothing is
        stored) if any item is missing or out of range, ``RecordError`` for a time
        that is not a finite number >= 0, and ``StoreStateError`` if the phase
        attempt has its form already. To store the form with the completion of its
        phase (so that a kill between them cannot happen), call this and
        ``complete_phase`` inside ``store.atomic``.
        """
        self.store.check_writable()
        if isinstance(instrument, str):
            instrument = builtin_instrument(instrument)
        checked = _checked(instrument, answers)
        participant = self.store.participant(participant_id)
        pid = participant.participant_id
        attempt = 1
        if phase_id is not None:
            state = self._progress(participant)
            phase = require_questionnaire_phase(state, phase_id, instrument.id, condition=condition, who=_who(pid))
            condition, attempt = phase.condition, state.attempts
            if session_id is None:
                session_id = self._latest_teaching_session(pid, phase.condition)
        return self.store.append_form(
            checked,
            participant_id=pid,
            wall_time=wall_time,  # checked by the store, with the item times
            item_times=item_times,
            condition=condition,
            phase_id=phase_id,
            attempt=attempt,
            session_id=session_id,
        )

    def _latest_teaching_session(self, participant_id: str, condition: str | None) -> int | None:
        sessions = self.store.sessions(participant_id)
        return max((s.session_id for s in sessions if s.kind == "teaching" and s.condition == condition), default=None)
