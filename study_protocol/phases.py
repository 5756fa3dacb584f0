"""The phase plan of a participant, as data: what the app shows, in which order.

Sect. 4.1.2: participants hear the guidelines and instructions, play the
environment for five minutes, then for each system (in their counterbalanced
order) teach for ten minutes and immediately answer the questionnaires. Here:
consent, instructions, practice, then per condition a teaching session and one
phase per questionnaire, an optional break between conditions, and the end.
The study's other forms (``StudyConfig.forms``) are phases of kind ``FORM`` at
their positions: after the consent (``form-after_consent-<id>``), before the
practice (``form-before_practice-<id>``), after each session's questionnaires
(``form-<position>-<condition>-<id>``, about that condition) and before the end
(``form-end-<id>``).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

from study_protocol.config import StudyConfig
from study_protocol.errors import PhaseError
from study_protocol.participants import ParticipantSchedule


class PhaseKind(StrEnum):
    """What a phase is; the app picks its scene by kind."""

    CONSENT = "consent"
    INSTRUCTIONS = "instructions"
    PRACTICE = "practice"
    SESSION = "session"
    QUESTIONNAIRE = "questionnaire"
    FORM = "form"
    """A form that is not one of the scored questionnaires: demographics, a comment, the ranking."""
    BREAK = "break"
    END = "end"


@dataclass(frozen=True, slots=True)
class Phase:
    """One step of the plan."""

    id: str
    """Unique within the plan and stable across runs (e.g. ``session-2-EQ``, ``questionnaire-2-EQ-sus``)."""
    kind: PhaseKind
    condition: str | None = None
    """The condition taught (session) or judged (questionnaire)."""
    position: int | None = None
    """1-based position of that condition in the participant's order."""
    instrument: str | None = None
    """Instrument id of a questionnaire or form phase."""
    minutes: float | None = None
    """Planned length of a practice, session or break phase."""
    seed: int | None = None
    """Seed of a practice or session phase."""


def _forms(config: StudyConfig, position: str) -> list[Phase]:
    return [Phase(f"form-{position}-{name}", PhaseKind.FORM, instrument=name) for name in config.forms.at(position)]


def phase_plan(config: StudyConfig, schedule: ParticipantSchedule) -> tuple[Phase, ...]:
    """Every phase of one participant, in order."""
    plan = [
        Phase("consent", PhaseKind.CONSENT),
        *_forms(config, "after_consent"),
        Phase("instructions", PhaseKind.INSTRUCTIONS),
    ]
    plan.extend(_forms(config, "before_practice"))
    if config.practice_minutes > 0:
        plan.append(Phase("practice", PhaseKind.PRACTICE, minutes=config.practice_minutes, seed=schedule.practice_seed))
    for position, (condition, seed) in enumerate(zip(schedule.conditions, schedule.seeds, strict=True), start=1):
        plan.append(
            Phase(
                f"session-{position}-{condition}",
                PhaseKind.SESSION,
                condition=condition,
                position=position,
                minutes=config.session_minutes,
                seed=seed,
            )
        )
        plan.extend(
            Phase(
                f"questionnaire-{position}-{condition}-{instrument}",
                PhaseKind.QUESTIONNAIRE,
                condition=condition,
                position=position,
                instrument=instrument,
            )
            for instrument in config.questionnaires
        )
        plan.extend(
            Phase(
                f"form-{position}-{condition}-{instrument}",
                PhaseKind.FORM,
                condition=condition,
                position=position,
                instrument=instrument,
            )
            for instrument in config.forms.after_session
        )
        if config.break_minutes > 0 and position < len(schedule.conditions):
            plan.append(Phase(f"break-{position}", PhaseKind.BREAK, position=position, minutes=config.break_minutes))
    plan.extend(_forms(config, "end"))
    plan.append(Phase("end", PhaseKind.END))
    return tuple(plan)


def find_phase(plan: tuple[Phase, ...], phase_id: str) -> Phase:
    """The phase of ``plan`` with id ``phase_id``."""
    for phase in plan:
        if phase.id == phase_id:
            return phase
    raise PhaseError(f"phase {phase_id!r} is not part of this participant's plan")
