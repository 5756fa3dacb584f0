"""A participant's progress through the phase plan: a pure state machine over frozen states.

The one place of the phase rules. Phases complete strictly in plan order
(``advance``); a phase is begun before anything happens in it (``begin``), and
beginning a phase that had been begun before is a redo: it restarts from its
beginning. Sessions run only in begun practice and teaching-session phases
(``require_session_phase``), a questionnaire phase takes the answers to its own
instrument about its own condition (``require_questionnaire_phase``), and a
participant who withdrew is shown nothing more (``withdraw``). After an
interruption, ``resume_point`` rebuilds the state from what was recorded: it
continues at the start of the first phase not completed, counts the attempts at
it, and never goes back to a completed phase.

``data.ledger`` records what happens and rebuilds the state from the store; the
app only renders ``state.current``.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, replace

from study_protocol.errors import PhaseError
from study_protocol.phases import Phase, PhaseKind, find_phase

SESSION_PHASE_KINDS = (PhaseKind.PRACTICE, PhaseKind.SESSION)
"""The phases in which a session (the participant's practice or a teaching session) runs."""
FORM_PHASE_KINDS = (PhaseKind.QUESTIONNAIRE, PhaseKind.FORM)
"""The phases that store one form: the scored questionnaires and the other forms."""


@dataclass(frozen=True, slots=True)
class Progress:
    """Where a participant is in the plan."""

    plan: tuple[Phase, ...]
    completed: int = 0
    """How many phases (a prefix of the plan) are completed."""
    attempts: int = 0
    """How many times the current phase has been begun (0: not begun yet)."""
    withdrawn: bool = False
    """The participant left the study (declined consent or withdrew); nothing more is shown."""

    def __post_init__(self) -> None:
        if not 0 <= self.completed <= len(self.plan):
            raise PhaseError(f"expected 0..{len(self.plan)} completed phases, got {self.completed}")
        if self.attempts < 0 or (self.attempts and self.current is None):
            raise PhaseError(f"expected attempts >= 0, and 0 when no phase is current, got {self.attempts}")

    @property
    def current(self) -> Phase | None:
        """The phase to show now; None when the plan is finished or the participant withdrew."""
        if self.withdrawn or self.completed == len(self.plan):
            return None
        return self.plan[self.completed]

    @property
    def redoing(self) -> bool:
        """The current phase had been begun (and was interrupted): it restarts from its beginning."""
        return self.attempts > 0

    @property
    def finished(self) -> bool:
        """No phase is left to show."""
        return self.current is None

    @property
    def completed_phases(self) -> tuple[Phase, ...]:
        """The phases done, in order."""
        return self.plan[: self.completed]


def start_progress(plan: tuple[Phase, ...]) -> Progress:
    """A participant who has not begun: the current phase is the first one (consent)."""
    if not plan:
        raise PhaseError("expected a plan with at least one phase, got an empty one")
    ids = [phase.id for phase in plan]
    if len(set(ids)) != len(ids):
        raise PhaseError(f"expected unique phase ids, got {ids}")
    return Progress(plan)


def advance(state: Progress, completed_phase: str) -> Progress:
    """The state after the current phase, ``completed_phase``, is done."""
    current = state.current
    if current is None:
        why = "withdrew" if state.withdrawn else "finished the plan"
        raise PhaseError(f"cannot complete {completed_phase!r}: the participant {why}")
    if completed_phase != current.id:
        done = [phase.id for phase in state.completed_phases]
        if completed_phase in done:
            raise PhaseError(f"phase {completed_phase!r} is completed already; it is never redone")
        raise PhaseError(f"expected the current phase {current.id!r} to be completed, got {completed_phase!r}")
    return replace(state, completed=state.completed + 1, attempts=0)


def withdraw(state: Progress) -> Progress:
    """The state of a participant who declined consent or left; the plan stops here."""
    return replace(state, withdrawn=True, attempts=0)


def require_current(state: Progress, phase_id: str, action: str, *, who: str = "the participant") -> Phase:
    """The current phase, which must be ``phase_id`` for ``action`` ("begin", "complete"...) to happen in it.

    ``PhaseError`` otherwise, saying why: ``who`` withdrew, the phase is not in the
    plan, it is completed already (a completed phase is never redone), or another
    phase is current.
    """
    if state.withdrawn:
        raise PhaseError(f"cannot {action} {phase_id!r}: {who} withdrew")
    phase = find_phase(state.plan, phase_id)
    current = state.current
    if current is None or current.id != phase_id:
        if phase in state.completed_phases:
            raise PhaseError(f"cannot {action} {phase_id!r}: it is completed already and is never redone")
        raise PhaseError(f"cannot {action} {phase_id!r}: the current phase is {current.id if current else None!r}")
    return phase


def require_begun(state: Progress, phase_id: str, action: str, *, who: str = "the participant") -> Phase:
    """The current phase ``phase_id``, which must have been begun for ``action`` to happen in it."""
    phase = require_current(state, phase_id, action, who=who)
    if state.attempts == 0:
        raise PhaseError(f"cannot {action} {phase_id!r}: it was not begun (call begin_phase first)")
    return phase


def begin(state: Progress, phase_id: str, *, who: str = "the participant") -> Progress:
    """The state once the current phase ``phase_id`` is begun: one attempt more (a redo when ``state.redoing``)."""
    require_current(state, phase_id, "begin", who=who)
    return replace(state, attempts=state.attempts + 1)


def require_session_phase(state: Progress, phase_id: str, *, who: str = "the participant") -> Phase:
    """The current, begun practice or teaching-session phase ``phase_id``, in which a session may start."""
    action = "start a session in"
    phase = require_current(state, phase_id, action, who=who)
    if phase.kind not in SESSION_PHASE_KINDS:
        raise PhaseError(f"phase {phase_id!r} ({phase.kind}) is not a practice or teaching session")
    return require_begun(state, phase_id, action, who=who)


def require_questionnaire_phase(
    state: Progress,
    phase_id: str,
    instrument: str,
    *,
    condition: str | None = None,
    who: str = "the participant",
) -> Phase:
    """The current, begun questionnaire or form phase ``phase_id``, which must administer ``instrument``.

    ``condition``, when given, must be the one the phase is about.
    """
    action = "answer a questionnaire in"
    phase = require_current(state, phase_id, action, who=who)
    if phase.kind not in FORM_PHASE_KINDS or phase.instrument != instrument:
        raise PhaseError(f"phase {phase_id!r} does not administer {instrument!r}")
    require_begun(state, phase_id, action, who=who)
    if condition is not None and condition != phase.condition:
        raise PhaseError(f"phase {phase_id!r} is about {phase.condition!r}, not {condition!r}")
    return phase


def resume_point(
    plan: tuple[Phase, ...],
    completed: Sequence[str],
    started: Iterable[str] = (),
    *,
    withdrawn: bool = False,
) -> Progress:
    """The state of a returning participant from the recorded history.

    ``completed`` lists the completed phase ids in the order they were completed
    (it must be a prefix of the plan); ``started`` holds the id of the phase of
    every attempt begun (an id once per attempt, so a set gives at most one
    attempt). The current phase is the first not completed; its ``attempts`` are
    those recorded, and when there are any (``redoing``) it restarts from its
    beginning.
    """
    state = start_progress(plan)
    for index, phase_id in enumerate(completed):
        if index >= len(plan):
            raise PhaseError(f"recorded completion of {phase_id!r} after the end of the plan")
        expected = plan[index].id
        if phase_id != expected:
            if phase_id not in {phase.id for phase in plan}:
                raise PhaseError(f"recorded phase {phase_id!r} is not part of this participant's plan")
            raise PhaseError(f"recorded phase {phase_id!r} completed out of order (expected {expected!r})")
    state = replace(state, completed=len(completed), withdrawn=withdrawn)
    current = state.current
    return replace(state, attempts=0 if current is None else list(started).count(current.id))
