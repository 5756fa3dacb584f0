"""A teaching session in the window: ``session.TeachingSession`` paced by the frame loop (Algorithm 3, live).

At each decision tick (``DecisionTicker``) the live session lets the one loop
(``session.TeachingSession.decide``) take at most one piece of feedback from the
person's ``FeedbackGate``, run ``agent.step`` with the session time, execute the
action and store the step. At an episode's end the loop stores the episode; the
live session pauses briefly, waits (without blocking the frame loop) until the
previous background update has finished, starts the next update in the
background (``update(background=True)``) and the next episode, so training never
runs in the frame loop.

The ticker hands out the decisions of the rate before the session's end (600 for
a minute at 10 Hz, none at exactly t = 60 s). When the session time is up
(``TeachingPlan.minutes``) presses still waiting (made after the last decision) are
taken by one more decision each, the unfinished episode is stored, the last update is
started, and a ``PolicyEvaluator`` plays the final policy off screen; its
episodes are stored as evaluation episodes, then the session is closed as
completed. With ``TeachingPlan.background_evaluation`` (the study) the session
closes as completed as soon as the evaluator has started, and the evaluation
goes on as a ``session.BackgroundEvaluation`` handed to ``on_background_evaluation``
(the flow stores it when done, while the participant answers the questionnaires).
``interrupt`` closes it as interrupted at any moment; nothing that was stored is lost.

Between episodes the game pauses for ``episode_pause_s`` while the update of
the episode before runs in the background; if that update outlasts the pause
and the whole episode after it (the goalkeeper's episodes last 1-6 s, an update
1-3 s here and far longer on a loaded machine) the next episode waits for it,
as the agent never trains two updates at once. The session clock holds during
that wait (``update_waits``): the participant loses no teaching time to it, and
the screen says that the agent is learning.

With ``TeachingPlan.update_interval_s`` the agent also updates within an episode:
after a decision, when no update is training and at least that much session
time has passed since the last update started (at an episode's end or within
one; the session's start counts as the first), ``agent.update(background=True)``
starts the same bounded update as at an episode's end without ending the
episode (``in_episode_updates`` counts them). A Skiing episode lasts about a
minute, so without it a ten-minute session would learn only 6-9 times.

Stepped clocks wait for background work (``TeachingPlan.blocking_waits``): every
background update is waited for right after it starts (at an episode's end or
within one; the final one is waited for by the evaluator), so its weights are in
before the next decision and a stepped run is deterministic: the same plan and
the same presses store the same steps. Those waits poll ``stop_requested`` (a
signal to the app) and give up when it says so. An ``interrupt`` after a
stop request leaves at once: the background update and the final evaluation are
abandoned instead of waited for.

On the wall clock the agent's updates train in a trainer process (``TeachingPlan.trainer``,
``learner.trainer``); a trainer that dies or hangs costs one update and is stored as a
``trainer_fault`` event. The running screen reports every frame it shows (``count_frame``), and a
wall-clock session stores its ``frame_timing`` (``session.live.frame_timing``) when it ends or is
interrupted.

States: running -> between_episodes -> running ... -> finishing -> evaluating -> finished
(or interrupted).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from enum import StrEnum
from typing import Any

import numpy as np

from common.vocabulary import SessionStatus
from learner import Agent, EpisodeSummary, StepResult
from session import (
    EvaluationEpisode,
    EvaluationProgress,
    FeedbackGate,
    Given,
    PolicyEvaluator,
    SessionCounts,
    StoreRecorder,
    TeachingPlan,
    TeachingSession,
)
from session.background import STARTED, BackgroundEvaluation, started_payload
from session.clock import TIME_TOLERANCE_S
from session.live.frame_timing import FrameTiming
from session.live.paced import PacedSession

WAIT_POLL_S = 0.02
"""How often a blocking wait for background work looks at the stop request."""


def _never() -> bool:
    return False


class SessionState(StrEnum):
    """Where a session is."""

    RUNNING = "running"
    BETWEEN_EPISODES = "between_episodes"
    FINISHING = "finishing"
    EVALUATING = "evaluating"
    FINISHED = "finished"
    INTERRUPTED = "interrupted"


class LiveSession(PacedSession):
    """A ``TeachingSession`` with a person's gate, driven by ``advance(dt)`` from the frame loop."""

    plan: TeachingPlan

    def __init__(
        self,
        plan: TeachingPlan,
        recorder: StoreRecorder,
        *,
        perf_counter: Callable[[], float] = time.perf_counter,
        stop_requested: Callable[[], bool] = _never,
        on_background_evaluation: Callable[[BackgroundEvaluation], None] | None = None,
        label: str = "",
        fps: float = 60.0,
    ) -> None:
        task = plan.task
        self.agent = Agent(
            task.observation_shape, task.n_actions, plan.condition, seed=plan.seed, **plan.learner_settings
        )
        if plan.trainer == "process":
            self.agent.use_trainer_process()
        super().__init__(plan, recorder, plan.duration_s)
        self._stop_requested = stop_requested
        self.gate = FeedbackGate()
        self.loop = TeachingSession(self.agent, self.gate, recorder, self.game)
        """The one teaching loop; this class only paces it."""
        self.state = SessionState.RUNNING
        self.last_given: tuple[float, Given] | None = None
        """Session time and value of the latest feedback a decision took (for the confirmation)."""
        self.evaluation: tuple[EvaluationEpisode, ...] = ()
        self.feedback_delays: list[float] = []
        """Seconds from a press to the decision that took it."""
        self.decision_seconds: list[float] = []
        """Compute time of each decision (agent step, environment step, store append)."""
        self.update_waits: list[float] = []
        """App seconds each episode waited for the update before it, beyond the pause (the clock held)."""
        self._waiting_for_update = False
        self.frame_timing = FrameTiming(fps, perf_counter)
        """The intervals between the frames of the running screen (``count_frame``), stored at the end."""
        self.trainer_faults = 0
        """Faults of the trainer process in this session (``trainer_fault`` events)."""
        self.in_episode_updates = 0
        """Updates started within an episode (``TeachingPlan.update_interval_s``)."""
        self._last_update_start = 0.0
        """Session time at which the latest update started (the session's start before any)."""
        self._perf = perf_counter
        self._evaluator: PolicyEvaluator | None = None
        self._on_background_evaluation = on_background_evaluation
        self.label = label
        """The session in words ("Teaching session 2 of 5")."""
        self.background: BackgroundEvaluation | None = None
        """The evaluation that goes on after the session closed (``background_evaluation``)."""

    # ------------------------------------------------------------------ life cycle
    @property
    def counts(self) -> SessionCounts:
        """The session's feedback and query counts."""
        return self.loop.counts

    @property
    def last_result(self) -> StepResult | None:
        """The latest decision's result in this episode."""
        return self.loop.last_result

    @property
    def returns(self) -> list[float]:
        """Returns of the finished teaching episodes."""
        return self.loop.returns

    @property
    def summaries(self) -> list[EpisodeSummary]:
        """The agent's own summaries of the episodes (cross-checked with the stored episodes in tests)."""
        return self.loop.summaries

    def _begin_episode(self) -> None:
        self.loop.begin_episode()

    @property
    def accepting_feedback(self) -> bool:
        """Presses now reach a decision (running, not between episodes or after the end)."""
        return self.state is SessionState.RUNNING

    @property
    def evaluation_progress(self) -> EvaluationProgress | None:
        """How far the final evaluation is while the session waits for it (None otherwise)."""
        if self.state is SessionState.EVALUATING and self._evaluator is not None:
            return self._evaluator.progress
        return None

    @property
    def training_active(self) -> bool:
        """A background update (at an episode's end or within one) or the final evaluation is running."""
        if self.state is SessionState.EVALUATING:
            return True
        if self.state in (SessionState.FINISHED, SessionState.INTERRUPTED):
            return False
        return self.agent.update_pending

    @property
    def query_visible(self) -> bool:
        """Show the smiley: the latest decision asked for feedback and the session is running."""
        return self.state is SessionState.RUNNING and self.last_result is not None and self.last_result.query

    @property
    def over(self) -> bool:
        """Finished or interrupted."""
        return self.state in (SessionState.FINISHED, SessionState.INTERRUPTED)

    def stop(self) -> None:
        """End an open-ended session now (as if its time were up)."""
        if self.state in (SessionState.RUNNING, SessionState.BETWEEN_EPISODES):
            self._time_up()

    def advance(self, dt: float) -> int:
        """Let ``dt`` seconds of session time pass; the number of decisions run."""
        if not self.started:
            raise RuntimeError("TeachingSession.advance before start")
        ran = 0
        if self.state is SessionState.RUNNING:
            for due in self.ticker.advance(dt):
                self._decide(due)
                ran += 1
                if self.state is not SessionState.RUNNING:
                    break
            if self._is_time_up():
                while self.state is SessionState.RUNNING and self.gate.pending:
                    self._decide(self.time)  # the last presses are taken, not lost
                    ran += 1
                self._time_up()
        elif self.state is SessionState.BETWEEN_EPISODES:
            self._between_episodes(dt)
        else:
            self.ticker.idle(dt)
        if self.state in (SessionState.RUNNING, SessionState.BETWEEN_EPISODES, SessionState.FINISHING):
            self._record_trainer_fault()  # not while the evaluation owns the agent
        if self.state is SessionState.FINISHING and self._update_done():
            self._start_evaluation()
        if self.state is SessionState.EVALUATING and self._evaluation_done():
            self._finish()
        return ran

    def _record_trainer_fault(self) -> None:
        """A trainer process that died or hung cost one update (the weights stay): stored as an event at once."""
        fault = self.agent.take_trainer_fault()
        if fault is not None:
            self.trainer_faults += 1
            self.recorder.event("trainer_fault", {"what": fault, "updates_started": self.agent.updates}, now=self.time)

    @property
    def waiting_for_update(self) -> bool:
        """The pause is over but the next episode waits for the agent's update (the session clock holds)."""
        return self._waiting_for_update

    def _between_episodes(self, dt: float) -> None:
        paused = self.time - self._between_since >= self.plan.episode_pause_s
        if not self.plan.blocking_waits and paused and not self._update_done():
            if not self._waiting_for_update:
                self._waiting_for_update = True
                self.update_waits.append(0.0)
            self.update_waits[-1] += dt  # the clock holds: no teaching time is lost to the update
            return
        self._waiting_for_update = False
        if not paused or self.plan.blocking_waits:
            self.ticker.idle(dt)
        if self._is_time_up():
            self._time_up()
        elif self.time - self._between_since >= self.plan.episode_pause_s and self._update_done():
            self._next_episode()

    def interrupt(self, reason: str) -> None:
        """Close the session now as interrupted (a quit, a frame limit, a signal).

        An evaluation under way is completed, unless a stop was requested (a
        signal): then it, like a background update, is abandoned, so that the app
        can leave at once; the session is interrupted.
        """
        if self.over:
            return
        leave_now = self._stop_requested()
        evaluating = self.state is SessionState.EVALUATING
        if evaluating and not leave_now:
            self._finish()
            return
        try:
            if not evaluating:
                self._discard_pending("interrupted")
                if self.state in (SessionState.RUNNING, SessionState.FINISHING):
                    self.loop.close_episode(keep_return=False)
            self._store_frame_timing()
            self.recorder.event(
                "session_interrupted", {"reason": reason, "state": str(self.state), **self.summary()}, now=self.time
            )
            self.recorder.finish(SessionStatus.INTERRUPTED)
        finally:  # the agent's training and the game stop even when the store can take no more records
            self.state = SessionState.INTERRUPTED
            try:
                if evaluating:
                    assert self._evaluator is not None
                    self._evaluator.cancel()  # the evaluator owns the agent and closes it
                else:
                    if leave_now:
                        self.agent.cancel_update()
                    self.agent.close()
            finally:
                self.game.close()

    # ------------------------------------------------------------------ presses (from the scene)
    def press_action(self, action: int) -> None:
        """A correction key went down."""
        self.gate.press_action(action, self.time)

    def release_action(self, action: int) -> None:
        """A correction key went up."""
        self.gate.release_action(action)

    def reward(self) -> None:
        """The reward key."""
        self.gate.reward(self.time)

    def punish(self) -> None:
        """The punishment key."""
        self.gate.punish(self.time)

    def toggle_hold(self) -> None:
        """The hold key."""
        self.gate.toggle_hold(self.time)

    def press_unsure(self) -> None:
        """ "I don't know" went down."""
        self.gate.press_unsure(self.time)

    def release_unsure(self) -> None:
        """ "I don't know" went up."""
        self.gate.release_unsure()

    def release_all(self) -> None:
        """The keyboard went elsewhere (a pause, a confirmation): every held key counts as let go."""
        self.gate.release_all()
        self.frame_timing.pause()

    def frames_paused(self) -> None:
        """The running screen is not shown this frame (a card over it): the next frame starts a new interval."""
        self.frame_timing.pause()

    @property
    def on_hold(self) -> bool:
        """The teacher put the interaction on hold (the hold key): no passive rewarding."""
        return self.gate.on_hold

    def count_frame(self) -> None:
        """A frame of the running screen was shown: timed (``frame_timing``) while the game runs or pauses
        between episodes, and counted in ``query_frames`` while the smiley is up. The frame in which teaching
        ends (the game stops, the final evaluation is set up) closes the run of intervals uncounted."""
        if self.state in (SessionState.RUNNING, SessionState.BETWEEN_EPISODES):
            self.frame_timing.frame()
        else:
            self.frame_timing.pause()
        if self.query_visible:
            self.counts.query_frames += 1

    # ------------------------------------------------------------------ the loop
    def _is_time_up(self) -> bool:
        return self.length.is_up(self.time)

    def _decide(self, now: float) -> None:
        start = self._perf()
        done = self.loop.decide(now)
        given = self.gate.last_given
        if given is not None:
            self.counts.repeats += given.repeat
            self.last_given = (now, given)
            if not given.repeat:
                self.feedback_delays.append(now - given.pressed_at)
        self.decision_seconds.append(self._perf() - start)
        if done:
            self.loop.close_episode()
            self.state = SessionState.BETWEEN_EPISODES
            self._between_since = self.time
        else:
            self._update_within_episode(now)

    def _update_within_episode(self, now: float) -> None:
        """Start the agent's update in the background when ``update_interval_s`` has passed since the last start."""
        interval = self.plan.update_interval_s
        if interval is None or self.agent.update_pending or self._is_time_up():
            return
        if now - self._last_update_start < interval - TIME_TOLERANCE_S:
            return
        if self.agent.update(background=True):
            self.in_episode_updates += 1
            self._update_started(now)

    def _update_started(self, now: float) -> None:
        """A background update started at ``now``: remember when, and with a stepped clock wait for it here."""
        self._last_update_start = now
        if self.plan.blocking_waits:
            self._update_done()

    def _update_done(self) -> bool:
        """The previous background update has finished (waited for here with ``blocking_waits``, unless a stop comes)."""
        if self.plan.blocking_waits:
            while not self.agent.wait(WAIT_POLL_S) and not self._stop_requested():
                pass
        return not self.agent.update_pending

    def _evaluation_done(self) -> bool:
        """The final evaluation has finished (waited for with ``blocking_waits``, unless a stop comes)."""
        assert self._evaluator is not None
        if self.plan.blocking_waits:
            while not self._evaluator.wait(WAIT_POLL_S) and not self._stop_requested():
                pass
        return self._evaluator.done

    def _next_episode(self) -> None:
        summary = self.loop.update(background=True)
        if summary is not None and summary.update_started:
            self._update_started(self.time)
        self._discard_pending("between episodes")
        self.loop.begin_episode()
        self.ticker.restart()
        self.state = SessionState.RUNNING

    def _time_up(self) -> None:
        self._discard_pending("session over")
        if self.state is SessionState.RUNNING:
            self.loop.close_episode()
        self.state = SessionState.FINISHING

    def _start_evaluation(self) -> None:
        self._discard_pending("session over")
        self.loop.update(background=True)
        plan = self.plan
        self._evaluator = PolicyEvaluator(
            self.agent,
            plan.task,
            plan.evaluation_seed,
            plan.evaluation_episodes,
            plan.evaluation_cap,
            noop_max=plan.evaluation_noops,
        )
        self._evaluator.start()
        self.state = SessionState.EVALUATING
        if self.plan.background_evaluation:
            self._close_before_evaluation()

    def _close_before_evaluation(self) -> None:
        """Close the session as completed now; the started evaluation goes on as a ``BackgroundEvaluation``."""
        assert self._evaluator is not None
        self.background = BackgroundEvaluation(self._evaluator, self.recorder, label=self.label)
        # the start is stored first: a crash before the session's completion leaves an interrupted session
        # whose evaluation is then recorded as abandoned (``record_abandoned_evaluations``)
        self.recorder.event(STARTED, started_payload(self._evaluator, self.plan.evaluation_seed), now=self.time)
        self._store_frame_timing()
        self.recorder.event("session_end", self.summary(), now=self.time)
        self.recorder.finish(SessionStatus.COMPLETED)  # with the phase's completion, in one transaction
        self.game.close()
        self.state = SessionState.FINISHED
        if self._on_background_evaluation is not None:
            self._on_background_evaluation(self.background)

    def _finish(self) -> None:
        assert self._evaluator is not None
        self.evaluation = self._evaluator.result()
        for episode in self.evaluation:
            self.recorder.evaluation_episode(episode)
        self._store_frame_timing()
        self.recorder.event("session_end", self.summary(), now=self.time)
        self.recorder.finish(SessionStatus.COMPLETED)
        self.game.close()
        self.state = SessionState.FINISHED

    def ignore_press(self, press: str, reason: str) -> None:
        """A press at a moment that takes no feedback (after the session): counted and recorded, not used."""
        self.counts.discarded += 1
        self.recorder.event("feedback_discarded", {"reason": reason, "kinds": [press]}, now=self.time)

    def _discard_pending(self, reason: str) -> None:
        kinds = self.gate.discard_pending()
        if kinds:
            self.counts.discarded += len(kinds)
            self.recorder.event("feedback_discarded", {"reason": reason, "kinds": list(kinds)}, now=self.time)

    def timing(self) -> dict[str, Any]:
        """What the participant saw of the pace: the frames (``session.live.frame_timing``), the seconds the
        session waited for the learner, and the decision rate achieved against the plan's."""
        seconds = self.time
        decisions = len(self.decision_seconds)
        return {
            **self.frame_timing.summary(),
            "learner_wait_s": round(sum(self.update_waits), 3),
            "decisions": decisions,
            "decision_rate_hz": round(decisions / seconds, 3) if seconds > 0 else None,
            "planned_decision_rate_hz": self.plan.decision_rate_hz,
            "trainer": self.plan.trainer,
        }

    def _store_frame_timing(self) -> None:
        """The ``frame_timing`` event, for a session paced on the wall clock (a stepped clock's frames are not
        paced, and it waits for every update in place: its intervals say nothing of what a person would see)."""
        if not self.plan.blocking_waits:
            self.recorder.event("frame_timing", self.timing(), now=self.time)

    def summary(self) -> dict[str, Any]:
        """The session's counts, returns and timing, as stored with its end event."""
        delays = np.asarray(self.feedback_delays) if self.feedback_delays else None
        return {
            **self.counts.as_dict(),
            "session_seconds": round(self.time, 3),
            "teaching_returns": [round(r, 3) for r in self.returns],
            "evaluation_returns": [round(e.episode_return, 3) for e in self.evaluation],
            "evaluation_episodes": [e.outcome() for e in self.evaluation],
            "dropped_decisions": self.ticker.dropped,
            "in_episode_updates": self.in_episode_updates,
            "trainer": self.plan.trainer,
            "trainer_faults": self.trainer_faults,
            "update_waits": len(self.update_waits),
            "update_wait_s": round(sum(self.update_waits), 3),
            "longest_update_wait_s": round(max(self.update_waits, default=0.0), 3),
            "median_feedback_delay_s": None if delays is None else round(float(np.median(delays)), 4),
        }
