"""The feedback gate: a person's key presses become at most one feedback value per decision.

The gate is the person's ``Teacher`` (``session.teacher``): the app calls its press
methods as keys go down and up, and each decision takes what is pending
(``feedback(view, now)``; ``last_given`` keeps the press time and whether it was a
repeat, for the session's counts and reaction delays).

Every press is kept in order until a decision takes it (``next_feedback``), so
a quick tap between two decisions still counts once. A correction key held down
repeats its correction at every later decision, as in the authors' interface;
"I don't know" held down is sent at every decision (it is momentary in the
learner); hold is a toggle. The store keeps one feedback kind per decision, so
the gate hands out one value per decision: pending presses first, in order,
then a held correction, then a held "I don't know".

Presses at moments without decisions (between episodes, after the session) are
discarded with ``discard_pending`` and reported, never silently lost.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

from common.vocabulary import FeedbackKind
from learner import HOLD_OFF, HOLD_ON, PUNISHMENT, REWARD, UNSURE, Correction, Evaluation, Feedback, Hold, Unsure
from session.teacher import TeachingView


@dataclass(frozen=True, slots=True)
class _ToggleHold:
    """A hold press, resolved to on or off when a decision takes it."""


@dataclass(frozen=True, slots=True)
class Given:
    """A feedback value handed to a decision, with the session time of the press it came from."""

    feedback: Feedback
    pressed_at: float
    """Session time of the press (for a repeat: the decision's own time)."""
    repeat: bool = False
    """Sent because a key is held down, not because of a new press."""


def feedback_kind(feedback: Feedback) -> tuple[FeedbackKind, int | None]:
    """The store's (feedback kind, label) of a feedback value."""
    if isinstance(feedback, Correction):
        return FeedbackKind.CORRECTION, feedback.action
    if isinstance(feedback, Evaluation):
        return (FeedbackKind.REWARD, 1) if feedback.h > 0 else (FeedbackKind.PUNISHMENT, -1)
    if isinstance(feedback, Hold):
        return FeedbackKind.HOLD, int(feedback.active)
    if isinstance(feedback, Unsure):
        return FeedbackKind.UNSURE, None
    raise TypeError(f"expected a learner feedback value, got {feedback!r}")


class FeedbackGate:
    """Collects the teacher's presses between decisions."""

    def __init__(self) -> None:
        self._pending: deque[tuple[Feedback | _ToggleHold, float]] = deque()
        self._held: list[int] = []
        self._unsure_held = False
        self.on_hold = False
        """Whether the last hold value handed out put the interaction on hold."""
        self.last_given: Given | None = None
        """What the latest decision took (None: nothing)."""

    # ------------------------------------------------------------------ presses
    def press_action(self, action: int, now: float) -> None:
        """A correction key went down: one correction now, repeated while held."""
        self._pending.append((Correction(action), now))
        if action in self._held:
            self._held.remove(action)
        self._held.append(action)

    def release_action(self, action: int) -> None:
        """A correction key went up (a release of a key pressed elsewhere is ignored)."""
        if action in self._held:
            self._held.remove(action)

    def reward(self, now: float) -> None:
        """The reward key."""
        self._pending.append((REWARD, now))

    def punish(self, now: float) -> None:
        """The punishment key."""
        self._pending.append((PUNISHMENT, now))

    def toggle_hold(self, now: float) -> None:
        """The hold key."""
        self._pending.append((_ToggleHold(), now))

    def press_unsure(self, now: float) -> None:
        """ "I don't know" went down."""
        self._pending.append((UNSURE, now))
        self._unsure_held = True

    def release_unsure(self) -> None:
        """ "I don't know" went up."""
        self._unsure_held = False

    def release_all(self) -> None:
        """Forget held keys (the scene lost the keyboard, e.g. a pause)."""
        self._held.clear()
        self._unsure_held = False

    # ------------------------------------------------------------------ decisions
    def feedback(self, view: TeachingView, now: float) -> tuple[Feedback, ...]:
        """The ``Teacher`` call: the feedback of the decision at ``now`` (``last_given`` says where it came from)."""
        self.last_given = given = self.next_feedback(now)
        return () if given is None else (given.feedback,)

    def end_episode(self) -> None:
        """Nothing per episode: presses between episodes are discarded by the session (``discard_pending``)."""

    @property
    def pending(self) -> int:
        """Presses waiting for a decision."""
        return len(self._pending)

    @property
    def held_action(self) -> int | None:
        """The correction repeated at every decision, if a key is held."""
        return self._held[-1] if self._held else None

    def next_feedback(self, now: float) -> Given | None:
        """The feedback for the decision at session time ``now`` (and forget it), or None."""
        if self._pending:
            item, pressed_at = self._pending.popleft()
            if isinstance(item, _ToggleHold):
                self.on_hold = not self.on_hold
                item = HOLD_ON if self.on_hold else HOLD_OFF
            return Given(item, pressed_at)
        if self._held:
            return Given(Correction(self._held[-1]), now, repeat=True)
        if self._unsure_held:
            return Given(UNSURE, now, repeat=True)
        return None

    def discard_pending(self) -> tuple[str, ...]:
        """Drop the presses no decision will take; their kinds (hold toggles as 'hold')."""
        kinds = tuple(
            FeedbackKind.HOLD if isinstance(item, _ToggleHold) else feedback_kind(item)[0] for item, _ in self._pending
        )
        self._pending.clear()
        return kinds
