"""Feedback values that teachers (a person through the app, or a simulated teacher) give the agent.

Sect. 3.1 of the paper: a teacher may correct the executed action (corrective
demonstration, Sect. 3.1.1) or evaluate the previous action with a reward or a
punishment (evaluative feedback, Sect. 3.1.2). Sect. 3.3 adds two signals that
suspend passive rewarding: "hold" (the teacher is busy elsewhere) and "unsure"
(the teacher does not know whether the current behaviour is right).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from learner.errors import FeedbackError


@dataclass(frozen=True, slots=True)
class Correction:
    """A corrective demonstration: execute ``action`` now and learn (s_t, a_h, +1)."""

    action: int

    def __post_init__(self) -> None:
        if isinstance(self.action, bool) or not isinstance(self.action, int):
            raise FeedbackError(f"Correction.action must be an int, got {self.action!r}")


@dataclass(frozen=True, slots=True)
class Evaluation:
    """An evaluation of the previous action: h = +1 (reward) or h = -1 (punishment)."""

    h: int

    def __post_init__(self) -> None:
        if self.h not in (1, -1) or isinstance(self.h, bool):
            raise FeedbackError(f"Evaluation.h must be +1 (reward) or -1 (punishment), got {self.h!r}")


@dataclass(frozen=True, slots=True)
class Hold:
    """The teacher puts the interaction on hold (``active=True``) or resumes it (Sect. 3.3)."""

    active: bool


@dataclass(frozen=True, slots=True)
class Unsure:
    """The teacher does not know whether the current behaviour is right (Sect. 3.3).

    It is a momentary signal: it suspends passive rewarding at the step it is
    given and restarts the grace-period timer. A key held down sends it every step.
    """


REWARD = Evaluation(1)
PUNISHMENT = Evaluation(-1)
HOLD_ON = Hold(True)
HOLD_OFF = Hold(False)
UNSURE = Unsure()

Feedback = Correction | Evaluation | Hold | Unsure


def as_feedback_tuple(feedback: Feedback | Iterable[Feedback] | None) -> tuple[Feedback, ...]:
    """Normalise what a caller passes to ``Agent.step`` into a tuple of feedback values."""
    if feedback is None:
        return ()
    if isinstance(feedback, Correction | Evaluation | Hold | Unsure):
        return (feedback,)
    items = tuple(feedback)
    for item in items:
        if not isinstance(item, Correction | Evaluation | Hold | Unsure):
            raise FeedbackError(
                "feedback must be Correction, Evaluation, Hold or Unsure values (or a sequence of them), "
                f"got {type(item).__name__}: {item!r}"
            )
    return items
