"""``icreate study``: the user-study flow, from the experimenter's setup to the participant's end screen.

The flow follows the participant's phase plan (``study_protocol``) as the ledger
rebuilds it from the store (``StudyLedger.progress``): consent, instructions, practice, then
for each condition in the allocated order a teaching session, its
questionnaires and an optional break, and the end. Each phase is begun in the
ledger when its scene opens and completed when the scene is done; a teaching
session's steps, episodes and events are written as they happen. A returning
participant continues at the first phase not completed (restarted from its
beginning if it had been started). A phase's result is stored with its
completion in one transaction: a form on submit, a practice or teaching session
when it completes (before Continue is pressed), so a kill after either never
makes the participant answer or teach it again.

A session's final evaluation does not keep the participant waiting: the session
closes as completed when its time is up and the evaluation runs on in the
background during the questionnaires (``app.flow``); if it is still running
when the next teaching session or the end comes, ``EvaluationWaitScene`` shows
its progress until it is stored.

Who the command line asks for is checked by ``check_request`` before the store is
opened for writing (``app.locations.open_study``), so a refused id writes nothing;
the flow checks again when it starts, in case another program registered
someone in between.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from app.errors import SetupError
from app.flow import SessionFlow
from app.scenes.base import Outcome, Scene
from app.scenes.breaks import BreakScene
from app.scenes.consent import ConsentScene
from app.scenes.instructions import InstructionsScene
from app.scenes.pages import MessageScene
from app.scenes.practice import PracticeScene
from app.scenes.questionnaire import QuestionnaireScene
from app.scenes.setup import ParticipantLine, SetupScene
from app.scenes.summary import ParticipantPreview, SummaryScene
from app.scenes.waiting import EvaluationWaitScene
from app.widgets.keycaps import key_label
from data import ParticipantRecord, StudyLedger
from data.ledger import STUDY_KINDS
from questionnaires import Instrument, RankOption, builtin_instrument, with_ranking_options
from session.background import BackgroundEvaluation
from session.live.practice import PracticePlan, PracticeSession
from study_protocol import (
    DuplicateParticipantError,
    Phase,
    PhaseKind,
    ProtocolError,
    StudyConfig,
    check_new_participant_id,
    phase_plan,
    texts,
)


@dataclass(frozen=True)
class ParticipantRequest:
    """Who the command line asked for (all empty: the setup screen decides)."""

    new_id: str | None = None
    """Create this participant."""
    generate: bool = False
    """Create a participant with the next free id."""
    resume_id: str | None = None
    """Continue this participant."""
    kind: str = "human"
    """Who runs: 'human' (a person), 'pilot' (``--pilot``) or 'scripted' (``--script``); a new participant gets
    this kind, a resumed one must have it (a pilot may also be resumed without ``--pilot``)."""

    def __post_init__(self) -> None:
        chosen = sum((self.new_id is not None, self.generate, self.resume_id is not None))
        if chosen > 1:
            raise SetupError(
                f"expected at most one of --participant, --new-participant and --resume, got {chosen} of them"
            )
        if self.kind not in STUDY_KINDS:
            raise SetupError(f"expected a participant kind of {', '.join(STUDY_KINDS)}, got {self.kind!r}")

    @property
    def empty(self) -> bool:
        """Nothing was asked: show the setup screen."""
        return self.new_id is None and not self.generate and self.resume_id is None


def check_request(request: ParticipantRequest, participants: Sequence[ParticipantRecord], store_path: Path) -> None:
    """Refuse (``SetupError``) a request that cannot start among ``participants`` of the store at ``store_path``.

    A new id must follow the id rule and be free (ids ignore case); a resumed one must exist.
    """
    ids = [p.participant_id for p in participants]
    if request.resume_id is not None:
        found = [p for p in participants if p.participant_id.casefold() == request.resume_id.casefold()]
        if not found or found[0].kind not in STUDY_KINDS:
            known = ", ".join(p.participant_id for p in participants if p.kind in STUDY_KINDS) or "none"
            raise SetupError(
                f"cannot resume {request.resume_id!r}: no such participant in {store_path} (participants: {known})"
            )
        check_resumable(found[0], request.kind)
    elif request.new_id is not None:
        try:
            check_new_participant_id(request.new_id, ids)
        except DuplicateParticipantError as error:
            raise SetupError(f"{error} (resume with --resume {request.new_id})") from None
        except ProtocolError as error:  # an id against the rule: nothing to resume
            raise SetupError(str(error)) from None


DECLINED_REASON = "consent_declined"
"""The withdrawal reason recorded when the participant selects "I do not agree" on the consent form."""
KIND_FLAGS = {"human": "neither --script nor --pilot", "pilot": "--pilot", "scripted": "--script"}
ID_PREFIXES = {"human": "P", "pilot": "PILOT", "scripted": "SCRIPT"}
"""How suggested ids start, per kind: P001, PILOT001, SCRIPT001."""


def check_resumable(participant: ParticipantRecord, kind: str) -> None:
    """Refuse (``SetupError``) to continue ``participant`` as a run of ``kind``, or one with nothing left to record.

    A scripted run never continues a person's or a pilot's record, nor a person a
    scripted one; a pilot is continued as a pilot (with or without ``--pilot``).
    """
    pid = participant.participant_id
    if participant.status in ("withdrawn", "erased"):
        raise SetupError(f"cannot resume {pid!r}: the participant is {participant.status}; nothing more is recorded")
    mismatch = participant.kind != kind and not (participant.kind == "pilot" and kind == "human")
    if mismatch:
        raise SetupError(
            f"cannot resume {pid!r} with {KIND_FLAGS[kind]}: {pid} is a {participant.kind} participant; "
            f"resume with {KIND_FLAGS[participant.kind]}"
        )


def phase_label(phase: Phase, config: StudyConfig) -> str:
    """A phase in words, for the experimenter."""
    n = config.n_conditions
    if phase.kind is PhaseKind.PRACTICE:
        return f"practice ({phase.minutes:g} min)"
    if phase.kind is PhaseKind.SESSION:
        return f"teaching session {phase.position} of {n} ({phase.condition}, {phase.minutes:g} min)"
    if phase.kind is PhaseKind.QUESTIONNAIRE:
        return f"{phase.instrument} questionnaire after session {phase.position} ({phase.condition})"
    if phase.kind is PhaseKind.FORM:
        where = f"after session {phase.position} ({phase.condition})" if phase.condition else form_position(phase)
        return f"{phase.instrument} form, {where.replace('_', ' ')}"
    if phase.kind is PhaseKind.BREAK:
        return f"break after session {phase.position}"
    return str(phase.kind)


def form_position(phase: Phase) -> str:
    """Where a form phase runs (``StudyConfig.forms``): its id is ``form-<position>-<instrument>`` or, after a
    session, ``form-<session>-<condition>-<instrument>``."""
    return "after_session" if phase.condition else phase.id.split("-")[1]


def ranking_options(plan: Sequence[Phase]) -> tuple[RankOption, ...]:
    """The conditions of a participant's teaching sessions, named as the participant saw them ("Teaching session 2")."""
    return tuple(
        RankOption(phase.condition, texts.session_label(phase.position))
        for phase in plan
        if phase.kind is PhaseKind.SESSION and phase.condition is not None and phase.position is not None
    )


class StoreDirectory:
    """The study's participants as the setup screen needs them (``scenes.setup.ParticipantDirectory``)."""

    def __init__(self, ledger: StudyLedger, config: StudyConfig, kind: str = "human") -> None:
        self.ledger = ledger
        self.config = config
        self.kind = kind
        """The kind of this run's participants: only they are listed, and a new one gets this kind."""
        store = ledger.store
        self.listed = [p for p in store.participants() if p.kind == kind]
        self._ids = [p.participant_id for p in store.participants()]
        who = {"human": "participant(s)", "pilot": "pilot(s)", "scripted": "scripted participant(s)"}[kind]
        self.study_lines = (
            f"Study '{config.name}' (seed {config.seed}) - store {store.path}",
            f"Task {config.task}; conditions {', '.join(config.conditions)}; practice {config.practice_minutes:g} min; "
            f"sessions {config.session_minutes:g} min; questionnaires {', '.join(config.questionnaires)}",
            f"{len(self.listed)} {who} so far",
        )
        self._checked: dict[str, tuple[bool, str]] = {}

    def suggest_id(self) -> str:
        taken = {i.casefold() for i in self._ids}
        prefix = ID_PREFIXES[self.kind]
        number = len(self.listed) + 1
        while f"{prefix}{number:03d}".casefold() in taken:
            number += 1
        return f"{prefix}{number:03d}"

    def check_new(self, participant_id: str) -> tuple[bool, str]:
        if participant_id not in self._checked:
            try:
                check_new_participant_id(participant_id, self._ids)
            except ProtocolError as error:
                self._checked[participant_id] = (False, str(error))
            else:
                schedule = self.ledger.next_schedule(self.kind)
                order = " -> ".join(schedule.conditions)
                self._checked[participant_id] = (True, f"gets order #{schedule.order_id}:\n{order}")
        return self._checked[participant_id]

    def participants(self) -> tuple[ParticipantLine, ...]:
        lines = []
        for participant in self.listed:
            current = self.ledger.progress(participant.participant_id).current
            lines.append(
                ParticipantLine(
                    participant.participant_id,
                    participant.status,
                    "-" if current is None else phase_label(current, self.config),
                )
            )
        return tuple(lines)


def preview_participant(
    ledger: StudyLedger, config: StudyConfig, participant_id: str, *, new: bool, kind: str = "human"
) -> ParticipantPreview:
    """What a new (of ``kind``) or returning participant will go through."""
    if new:
        schedule = ledger.next_schedule(kind)
        plan = phase_plan(config, schedule)
        return ParticipantPreview(
            participant_id,
            True,
            schedule.participant_index,
            schedule.order_id,
            schedule.conditions,
            0,
            len(plan),
            plan[0].id,
            phase_label(plan[0], config),
            False,
            "active",
            kind,
        )
    record = ledger.store.participant(participant_id)
    schedule = ledger.schedule(record.participant_id)
    progress = ledger.progress(record.participant_id)
    current = progress.current
    return ParticipantPreview(
        record.participant_id,
        False,
        schedule.participant_index,
        schedule.order_id,
        schedule.conditions,
        progress.completed,
        len(progress.plan),
        None if current is None else current.id,
        "-" if current is None else phase_label(current, config),
        progress.redoing,
        record.status,
        record.kind,
    )


class StudyFlow(SessionFlow):
    """Scenes of the user study, driven by the store's record of the participant's progress."""

    request: ParticipantRequest
    background_evaluation = True

    def __init__(self, *args: Any, config: StudyConfig, **kwargs: Any) -> None:
        """As ``SessionFlow``, with the study's configuration."""
        self.phase: Phase | None = None
        self._waiting: list[BackgroundEvaluation] = []
        """The evaluations the waiting screen holds."""
        super().__init__(*args, **kwargs)
        self.ledger = StudyLedger(self.store)
        self.config = config
        self._pending_new: str | None = None
        self._shown_setup = False
        self._completed_with_session: str | None = None
        """The phase completed together with its session (``session_completed``), not to be completed again."""
        self.declined = False
        """The participant declined consent in this run (and was withdrawn)."""
        self.texts = self.settings.texts
        self.text_values = texts.study_values(
            conditions=config.n_conditions,
            session_minutes=config.session_minutes,
            practice_minutes=config.practice_minutes,
            questionnaire_titles=[builtin_instrument(q).title for q in config.questionnaires],
            other_forms=list(config.forms.all),
            task=self.task.name,
            keys={role: key_label(name) for role, name in self.settings.keys.feedback_keys().items()},
        )
        """The value of every placeholder of the study's texts (``study_protocol.texts.PLACEHOLDERS``)."""

    # ------------------------------------------------------------------ the loop's interface
    def first_scene(self) -> Scene:
        request = self.request
        if request.empty:
            return self._setup_scene()
        if request.generate:
            suggested = StoreDirectory(self.ledger, self.config, request.kind).suggest_id()
            request = replace(request, new_id=suggested, generate=False)
        check_request(request, self.store.participants(), self.store.path)
        if request.resume_id is not None:
            return self._summary(request.resume_id, new=False)
        return self._summary(request.new_id, new=True)

    def next_scene(self, finished: Scene) -> Scene | None:
        finished.exit("done")
        result = finished.result
        assert result is not None
        if isinstance(finished, SetupScene):
            if result.outcome is Outcome.QUIT:
                return None
            return self._summary(result.data["participant_id"], new=result.data["mode"] == "new")
        if isinstance(finished, SummaryScene):
            if result.outcome is Outcome.BACK:
                return self._setup_scene()
            if result.outcome is Outcome.QUIT:
                return None
            self._begin_participant(finished.preview)
            return self._phase_scene()
        if isinstance(finished, MessageScene):
            return None
        if isinstance(finished, EvaluationWaitScene):
            self.log("evaluation_wait", dict(finished.result.data))
            return self._phase_scene()
        self._record_result(finished)
        if self.participant_id is None or self.store.participant(self.participant_id).status == "withdrawn":
            return self._withdrawn_scene()
        return self._phase_scene()

    def _event_extra(self) -> dict[str, Any]:
        return {"phase_id": self.phase.id} if self.phase is not None else {}

    def close_detail(self, scene: Scene) -> str:
        if self.participant_id is None:
            return texts.CLOSE_NO_PARTICIPANT
        phase = self.phase or self.ledger.progress(self.participant_id).current
        if phase is None:
            return texts.close_all_done(self.participant_id)
        if self._completed_with_session == phase.id:  # a finished session: the next phase comes on resuming
            phase = self.ledger.progress(self.participant_id).current
            if phase is None:
                return texts.close_all_done(self.participant_id)
        return texts.close_resumes_at(self.participant_id, phase_label(phase, self.config))

    def shutdown(self, scene: Scene | None, reason: str) -> None:
        try:
            if scene is not None:
                scene.exit(reason)
                stored = not self.store.closed and self.store.fault is None
                not_phases = SetupScene | SummaryScene | MessageScene | EvaluationWaitScene
                if stored and scene.phase_done and not isinstance(scene, not_phases):
                    self._record_result(scene)  # e.g. a session finished and stored, Continue not yet pressed
            if not self.store.closed and self.store.fault is None:  # after a fault nothing more can be stored
                self.settle_evaluations(reason)
                self.log("app_exit", {"reason": reason})
        finally:
            if not self.store.closed:
                self.store.close()

    # ------------------------------------------------------------------ participants
    def _setup_scene(self) -> Scene:
        self._shown_setup = True
        return SetupScene(self.ctx, StoreDirectory(self.ledger, self.config, self.request.kind))

    def _summary(self, participant_id: str, *, new: bool) -> Scene:
        preview = preview_participant(self.ledger, self.config, participant_id, new=new, kind=self.request.kind)
        return SummaryScene(self.ctx, preview, can_go_back=self._shown_setup)

    def _begin_participant(self, preview: ParticipantPreview) -> None:
        if preview.new:
            record = self.ledger.add_participant(
                preview.participant_id, kind=self.request.kind, wall_time=self.wall_time()
            )
            if record.order_id != preview.order_id:
                raise SetupError(
                    f"participant {record.participant_id} got order #{record.order_id}, but #"
                    f"{preview.order_id} was shown; another program registered a participant meanwhile"
                )
            self.participant_id = record.participant_id
        else:
            self.participant_id = self.store.participant(preview.participant_id).participant_id
        self.log(
            "participant_start",
            {
                "new": preview.new,
                "order_id": preview.order_id,
                "completed_phases": preview.completed,
                "next_phase": preview.next_phase,
            },
        )
        self.log("study_texts", self.texts.record(self.text_values))

    # ------------------------------------------------------------------ phases
    def _phase_scene(self) -> Scene:
        pid = self.participant_id
        assert pid is not None
        progress = self.ledger.progress(pid)
        phase = progress.current
        if self.evaluations and (phase is None or phase.kind in (PhaseKind.SESSION, PhaseKind.END)):
            self.phase, self.session_id = None, None
            return EvaluationWaitScene(
                self.ctx, self._take_evaluations(), blocking=self.blocking_waits, stop_requested=self.stop_requested
            )
        self.phase, self.session_id = phase, None
        if phase is None:
            if progress.withdrawn:
                return self._withdrawn_scene()
            return MessageScene(
                self.ctx,
                texts.FINISHED_TITLE,
                texts.finished_text(pid),
                name="finished",
            )
        self.ledger.begin_phase(pid, phase.id, wall_time=self.wall_time())
        kind = phase.kind
        if kind is PhaseKind.CONSENT:
            return ConsentScene(self.ctx, self.texts.text("consent", self.text_values))
        if kind is PhaseKind.INSTRUCTIONS:
            return InstructionsScene(self.ctx, self.task, self.texts.text("teaching_instructions", self.text_values))
        if kind is PhaseKind.PRACTICE:
            return self._practice_scene(phase)
        if kind is PhaseKind.SESSION:
            return self._teaching_scene(phase)
        if kind is PhaseKind.QUESTIONNAIRE:
            instrument = builtin_instrument(phase.instrument)
            number = self.config.questionnaires.index(phase.instrument) + 1
            return QuestionnaireScene(self.ctx, instrument, number=number, total=len(self.config.questionnaires))
        if kind is PhaseKind.FORM:
            return self._form_scene(phase)
        if kind is PhaseKind.BREAK:
            return BreakScene(self.ctx, phase.minutes or 0.0, phase.position or 0, self.config.n_conditions)
        self.ledger.complete_phase(pid, phase.id, wall_time=self.wall_time())
        return MessageScene(self.ctx, texts.END_TITLE, self.texts.text("end", self.text_values), name="end")

    def _form_instrument(self, phase: Phase) -> Instrument:
        """The form of a form phase; a ranking of the conditions gets the participant's sessions as its options."""
        instrument = builtin_instrument(phase.instrument)
        ranks_conditions = any(getattr(i.response, "options_from", "") == "conditions" for i in instrument.items)
        if ranks_conditions:
            instrument = with_ranking_options(instrument, ranking_options(self.ledger.plan(self.participant_id)))
        return instrument

    def _form_scene(self, phase: Phase) -> Scene:
        position = form_position(phase)
        forms = self.config.forms.at(position)
        heading = texts.form_heading(position, session=phase.position, sessions=self.config.n_conditions)
        return QuestionnaireScene(
            self.ctx,
            self._form_instrument(phase),
            number=forms.index(phase.instrument) + 1,
            total=len(forms),
            heading=heading,
        )

    def _take_evaluations(self) -> list[BackgroundEvaluation]:
        """The evaluations still running, handed to the waiting screen (which stores them)."""
        taken, self.evaluations = self.evaluations, []
        self._waiting = taken
        return taken

    def settle_evaluations(self, reason: str) -> None:
        """Those the waiting screen holds too, when the app ends during the wait."""
        self.evaluations = [e for e in self._waiting if not e.settled] + self.evaluations
        self._waiting = []
        super().settle_evaluations(reason)

    def _decision_rate(self) -> float:
        """The app's ``decision_rate_hz`` if set, else the study's (15 Hz by default), else the task's."""
        live = self.settings.live.decision_rate_hz
        return live or self.config.decision_rate_hz or self.task.decision_rate_hz

    def _catch_up(self) -> int:
        return self.catch_up(self._decision_rate())

    def _practice_scene(self, phase: Phase) -> Scene:
        plan = PracticePlan(
            self.task,
            phase.seed or 0,
            self._decision_rate(),
            phase.minutes or 0.0,
            self.settings.live.episode_pause_s,
            self._catch_up(),
        )
        session_id = self.ledger.start_phase_session(
            self.participant_id, phase.id, wall_time=self.wall_time(), settings=plan.record()
        )
        instructions = self.texts.text("practice_instructions", self.text_values)
        return PracticeScene(self.ctx, PracticeSession(plan, self.recorder(session_id)), instructions)

    def _teaching_scene(self, phase: Phase) -> Scene:
        plan = self.teaching_plan(
            phase.condition,
            phase.seed or 0,
            phase.minutes,
            self._decision_rate(),
            update_interval_s=self.config.update_interval_s,
            learner_profile=self.config.learner_profile,
        )
        session_id = self.ledger.start_phase_session(
            self.participant_id, phase.id, wall_time=self.wall_time(), settings=plan.record()
        )
        return self.teaching_scene(plan, session_id, texts.teaching_title(phase.position, self.config.n_conditions))

    def session_completed(self) -> None:
        """Complete the current practice or teaching phase in the transaction that closes its session as completed.

        A kill on the "complete" screen (before Continue) then resumes at the next
        phase instead of teaching the whole session again.
        """
        pid, phase = self.participant_id, self.phase
        if pid is None or phase is None or phase.kind not in (PhaseKind.PRACTICE, PhaseKind.SESSION):
            return
        self.ledger.complete_phase(pid, phase.id, wall_time=self.wall_time())
        self._completed_with_session = phase.id

    def _record_result(self, scene: Scene) -> None:
        """Store what a phase's scene produced and complete the phase (or withdraw the participant).

        All in one transaction: a form is never stored without its phase completed,
        so a kill right after a submit never asks the same form again. A session's
        phase was completed with the session (``session_completed``).
        """
        pid, phase, result = self.participant_id, self.phase, scene.result
        if pid is None or phase is None or result is None:
            return
        if isinstance(scene, ConsentScene) and result.outcome is Outcome.DECLINED:
            self._decline(pid, result.data)
            return
        if not scene.phase_done:
            return
        if self._completed_with_session == phase.id:
            self.phase, self.session_id = None, None
            return
        now = self.wall_time()
        with self.store.atomic(f"recording phase {phase.id!r} of participant {pid!r}"):
            if isinstance(scene, ConsentScene):
                self.log("consent", dict(result.data))
            elif isinstance(scene, QuestionnaireScene):
                self.ledger.record_questionnaire(
                    pid,
                    scene.instrument,
                    result.data["answers"],
                    phase_id=phase.id,
                    item_times=result.data["item_times"],
                    wall_time=now,
                )
                self.log(
                    "questionnaire_submitted", {"instrument": scene.instrument.id, "changes": result.data["changes"]}
                )
            elif isinstance(scene, BreakScene):
                self.log("break_end", dict(result.data))
            self.ledger.complete_phase(pid, phase.id, wall_time=now)
        self.phase, self.session_id = None, None

    def _decline(self, participant_id: str, data: Mapping[str, Any]) -> None:
        """The consent form was declined: the participant is withdrawn (reason ``consent_declined``), in one transaction.

        The consent phase stays begun, not completed: nothing of the plan is done.
        """
        with self.store.atomic(f"recording that participant {participant_id!r} declined consent"):
            self.log("consent_declined", dict(data))
            self.ledger.withdraw(participant_id, reason=DECLINED_REASON, wall_time=self.wall_time())
        self.phase, self.declined = None, True

    def _withdrawn_scene(self) -> Scene:
        return MessageScene(
            self.ctx, texts.WITHDRAWN_TITLE, self.texts.text("withdrawn", self.text_values), name="withdrawn"
        )


def describe_exit(store_path: Path, participant_id: str | None, reason: str, *, declined: bool = False) -> str:
    """The line printed when ``icreate study`` ends (``declined``: the participant declined consent in this run)."""
    if participant_id is None:
        return f"icreate study: {reason}; store {store_path}"
    if declined:
        return (
            f"icreate study: participant {participant_id} declined consent and is withdrawn "
            f"(reason {DECLINED_REASON}); store {store_path}"
        )
    if reason == "finished":
        return f"icreate study: participant {participant_id} done; data in {store_path}"
    return (
        f"icreate study: {reason}; participant {participant_id} continues with "
        f"'icreate study --store {store_path} --resume {participant_id}'"
    )


def resume_hint(store_path: Path, participant_id: str | None) -> str:
    """The command that continues a participant after the store stopped taking records ("" before anyone started)."""
    if participant_id is None:
        return ""
    return f"; then: icreate study --store {store_path} (or the copy) --resume {participant_id}"
