"""A participant's progress through the phase plan: a pure state machine over frozen states.

The app only renders ``state.current``; when the phase is done it records that
and moves on with ``advance(state, phase_id)``. Phases complete strictly in plan
order. After an interruption, ``resume_point`` rebuilds the state from what was
recorded: it continues at the start of the first phase not completed, flags it
as redone if it had been started, and never goes back to a completed phase.
"""

from __future__ import annotations

from collections.abc import Collection, Sequence
from dataclasses import dataclass, replace

from study_protocol.errors import PhaseError
from study_protocol.phases import Phase


@dataclass(frozen=True, slots=True)
class Progress:
    """Where a participant is in the plan."""

    plan: tuple[Phase, ...]
    completed: int = 0
    """How many phases (a prefix of the plan) are completed."""
    redoing: bool = False
    """The current phase had been started before an interruption and is being redone."""
    withdrawn: bool = False
    """The participant left the study (declined consent or withdrew); nothing more is shown."""

    def __post_init__(self) -> None:
        if not 0 <= self.completed <= len(self.plan):
            raise PhaseError(f"expected 0..{len(self.plan)} completed phases, got {self.completed}")

    @property
    def current(self) -> Phase | None:
        """The phase to show now; None when the plan is finished or the participant withdrew."""
        if self.withdrawn or self.completed == len(self.plan):
            return None
        return self.plan[self.completed]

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
    return replace(state, completed=state.completed + 1, redoing=False)


def withdraw(state: Progress) -> Progress:
    """The state of a participant who declined consent or left; the plan stops here."""
    return replace(state, withdrawn=True, redoing=False)


def resume_point(
    plan: tuple[Phase, ...],
    completed: Sequence[str],
    started: Collection[str] = (),
    *,
    withdrawn: bool = False,
) -> Progress:
    """The state of a returning participant from the recorded history.

    ``completed`` lists the completed phase ids in the order they were completed
    (it must be a prefix of the plan); ``started`` holds the ids of phases that
    were started. The current phase is the first not completed, and ``redoing``
    is set when it had been started: it restarts from its beginning.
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
    return replace(state, redoing=current is not None and current.id in started)
