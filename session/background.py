"""A session's final evaluation that outlives its session: started at the end of teaching, stored when done.

After a teaching session the final policy plays greedy episodes off screen
(``PolicyEvaluator``, Sect. 4.1.2). So that a participant does not wait for them,
the session closes as completed when its teaching time is over, with an
``evaluation_started`` event, and the evaluation goes on in its worker thread
while the participant answers the questionnaires. ``BackgroundEvaluation`` is
what the app keeps of it: ``poll`` stores the episodes and an ``evaluation_end``
event in one transaction once they are played; ``settle`` waits for them (or,
to leave at once, cancels and records ``evaluation_abandoned``).

A program that ends before the episodes are stored (a crash, a kill) leaves an
``evaluation_started`` event without an end: ``record_abandoned_evaluations``,
run when the store is next opened for writing, records ``evaluation_abandoned``
for it, so the store always says what became of every evaluation. (The agent is
not saved, so an abandoned evaluation cannot be played again; the analysis then
takes the session's last teaching episodes, and says so.)
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from data import EventRecord, StudyStore
from session.evaluation import EvaluationEpisode, EvaluationProgress, PolicyEvaluator
from session.recorders import StoreRecorder

STARTED = "evaluation_started"
ENDED = "evaluation_end"
ABANDONED = "evaluation_abandoned"


class BackgroundEvaluation:
    """A started ``PolicyEvaluator`` of a session and the recorder its episodes go to."""

    def __init__(self, evaluator: PolicyEvaluator, recorder: StoreRecorder, *, label: str = "") -> None:
        self.evaluator = evaluator
        self.recorder = recorder
        self.label = label
        """Which session it evaluates, in words (for the waiting screen)."""
        self.episodes: tuple[EvaluationEpisode, ...] = ()
        self.settled = False
        """Its episodes are stored, or it was abandoned and that is recorded."""

    @property
    def session_id(self) -> int:
        """The evaluated session."""
        return self.recorder.session_id

    @property
    def progress(self) -> EvaluationProgress:
        """How far it is."""
        return self.evaluator.progress

    def _store(self) -> None:
        self.episodes = self.evaluator.result()
        progress = self.evaluator.progress
        self.recorder.evaluation_after_end(
            self.episodes,
            {
                "evaluation_returns": [round(e.episode_return, 3) for e in self.episodes],
                "evaluation_episodes": [e.outcome() for e in self.episodes],
                "decisions": progress.decisions,
                "seconds": round(progress.seconds, 3),
            },
        )
        self.settled = True

    def poll(self) -> bool:
        """Store the episodes if they are played (once); True when settled."""
        if not self.settled and self.evaluator.done:
            self._store()
        return self.settled

    def settle(self, *, leave_now: bool, reason: str, stop_requested: Callable[[], bool] = lambda: False) -> None:
        """Wait for the episodes and store them; with ``leave_now`` (or a stop while waiting) cancel and record why.

        The wait polls ``stop_requested`` every 20 ms, so a signal during it still leaves at once.
        """
        if self.settled:
            return
        if not leave_now:
            while not self.evaluator.wait(0.02):
                if stop_requested():
                    leave_now = True
                    break
        if not leave_now:
            self._store()
            return
        progress = self.evaluator.progress
        self.evaluator.cancel()
        self.recorder.event(
            ABANDONED,
            {"reason": reason, "episodes_played": progress.episodes_done, "episodes": progress.episodes},
        )
        self.settled = True


def started_payload(evaluator: PolicyEvaluator, seed: int) -> dict[str, Any]:
    """What the ``evaluation_started`` event holds."""
    return {
        "episodes": evaluator.episodes,
        "max_steps": evaluator.max_steps,
        "noop_max": evaluator.noop_max,
        "evaluation_seed": seed,
    }


def unfinished_evaluations(store: StudyStore) -> tuple[EventRecord, ...]:
    """The ``evaluation_started`` events of sessions with neither an end nor an abandonment recorded."""
    settled = {e.session_id for kind in (ENDED, ABANDONED) for e in store.events(kind=kind)}
    return tuple(e for e in store.events(kind=STARTED) if e.session_id not in settled)


def record_abandoned_evaluations(store: StudyStore, wall_time: float) -> tuple[int, ...]:
    """Record ``evaluation_abandoned`` for every unfinished evaluation (the program ended first); their sessions."""
    found = unfinished_evaluations(store)
    for started in found:
        store.log_event(
            EventRecord(
                ABANDONED,
                wall_time,
                participant_id=started.participant_id,
                session_id=started.session_id,
                payload={"reason": "the program ended before the evaluation was stored (found on opening the store)"},
            )
        )
    return tuple(int(e.session_id) for e in found if e.session_id is not None)
