"""What the study flow and the free-play flow share: the store, the scene context, and how a teaching screen is built.

Both flows turn the app's settings into a ``session.TeachingPlan`` the same way
(``session.live.plan.live_teaching_plan`` of ``AppSettings.teaching_settings``: the
decision rate, the catch-up, the evaluation, the learner settings: a learner
profile's with the ``--learner`` overrides on top, the interval of updates within
an episode, stepped clocks waiting for background work) and a teaching screen around a
``LiveSession`` whose steps go to the store through a ``session.StoreRecorder``;
its waits and its interruption heed ``stop_requested`` (a signal, ``app.signals``).

A flow with ``background_evaluation`` (the study) keeps the final evaluations of
its finished sessions (``session.BackgroundEvaluation``): ``poll``, called every
frame, stores each when its episodes are played (with a stepped clock only where
the flow waits for them, so scripted runs stay deterministic), and ``shutdown``
settles those left (waits for them, or cancels them and records why when a stop
signal came). Opening a flow records the evaluations an earlier run left
unfinished as abandoned (``session.background.record_abandoned_evaluations``).
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Mapping
from typing import Any

from app.scenes.base import SceneContext
from app.scenes.teaching import TeachingScene
from app.settings import AppSettings
from data import EventRecord, StudyStore
from session import StoreRecorder, TeachingPlan, WallTime
from session.background import BackgroundEvaluation, record_abandoned_evaluations
from session.live.plan import live_teaching_plan
from session.live.teaching import LiveSession
from tasks import Task


class SessionFlow:
    """The part of a flow that stores sessions and builds teaching screens."""

    background_evaluation = False
    """Sessions close when their teaching is over; their final evaluation goes on in the background."""

    def __init__(
        self,
        store: StudyStore,
        task: Task,
        settings: AppSettings,
        ctx_parts: Mapping[str, Any],
        request: Any,
        *,
        wall_time: WallTime,
        stop_requested: Callable[[], bool] | None = None,
    ) -> None:
        self.store = store
        self.task = task
        self.settings = settings
        self.request = request
        """Who and what the flow runs (a participant request, a free-play request)."""
        self.wall_time = wall_time
        self.stop_requested = stop_requested or (lambda: False)
        """True once a stop signal came (``app.signals.StopRequest.requested``): leave at once."""
        self.ctx = SceneContext(journal=self.log, wall_time=wall_time, **ctx_parts)
        self.participant_id: str | None = None
        self.session_id: int | None = None
        self.evaluations: list[BackgroundEvaluation] = []
        """Final evaluations of finished sessions not yet stored."""
        record_abandoned_evaluations(store, wall_time())

    def _event_extra(self) -> dict[str, Any]:
        """Fields every event of this flow carries besides the payload."""
        return {}

    def log(self, kind: str, payload: Mapping[str, Any]) -> None:
        """An event of the current participant and session."""
        self.store.log_event(
            EventRecord(
                kind,
                self.wall_time(),
                participant_id=self.participant_id,
                session_id=self.session_id,
                payload={**self._event_extra(), **payload},
            )
        )

    def catch_up(self, decision_rate_hz: float) -> int:
        """Decisions a frame may run at ``decision_rate_hz`` (``LiveSettings.catch_up``)."""
        return self.settings.teaching_settings().catch_up(decision_rate_hz)

    def teaching_plan(
        self,
        condition: str,
        seed: int,
        minutes: float | None,
        decision_rate_hz: float,
        *,
        update_interval_s: float | None = None,
        learner_profile: str,
    ) -> TeachingPlan:
        """The plan of a teaching session under the app's settings (``session.live.plan.live_teaching_plan``)."""
        return live_teaching_plan(
            self.task,
            self.settings.teaching_settings(),
            condition,
            seed,
            minutes,
            decision_rate_hz,
            update_interval_s=update_interval_s,
            learner_profile=learner_profile,
            background_evaluation=self.background_evaluation,
        )

    def recorder(self, session_id: int) -> StoreRecorder:
        """The recorder of a stored session of the current participant (it becomes the current session)."""
        if self.participant_id is None:
            raise RuntimeError("a session's recorder needs a participant")
        self.session_id = session_id
        return StoreRecorder(
            self.store,
            session_id,
            self.participant_id,
            self.wall_time,
            store_observations=self.settings.live.store_observations,
            on_completed=self.session_completed,
        )

    @property
    def blocking_waits(self) -> bool:
        """A stepped clock: background work is waited for in place, at fixed points of the flow."""
        return self.settings.run.clock == "stepped"

    def poll(self) -> None:
        """Store the final evaluations whose episodes are played (every frame; not with a stepped clock)."""
        if self.blocking_waits or not self.evaluations:
            return
        self.evaluations = [e for e in self.evaluations if not e.poll()]

    def settle_evaluations(self, reason: str) -> None:
        """Wait for the evaluations left and store them, or (a stop signal) cancel them and record why.

        The window is gone by then: what is waited for is said on the terminal (Ctrl+C abandons it).
        """
        left, self.evaluations = self.evaluations, []
        for evaluation in left:
            leave_now = self.stop_requested()
            if not leave_now and not evaluation.poll():
                progress = evaluation.progress
                print(
                    f"icreate: storing the final evaluation of {evaluation.label or f'session {evaluation.session_id}'} "
                    f"before closing ({progress.text}, {progress.seconds:.0f} s so far); Ctrl+C abandons it",
                    file=sys.stderr,
                    flush=True,
                )
            evaluation.settle(leave_now=leave_now, reason=reason, stop_requested=self.stop_requested)

    def session_completed(self) -> None:
        """Store what goes with the current session's completion, in the same transaction (nothing here)."""

    def teaching_scene(
        self, plan: TeachingPlan, session_id: int, title: str, *, free_play: bool = False
    ) -> TeachingScene:
        """The teaching screen of a stored session run by ``plan``."""
        session = LiveSession(
            plan,
            self.recorder(session_id),
            stop_requested=self.stop_requested,
            on_background_evaluation=self.evaluations.append,
            label=title,
            fps=self.settings.display.fps,
        )
        return TeachingScene(
            self.ctx, session, title=title, free_play=free_play, feedback_flash_s=self.settings.live.feedback_flash_s
        )
