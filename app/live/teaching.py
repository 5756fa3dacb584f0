"""One teaching session: the agent plays and learns continuously across episodes (Algorithm 3, live).

At each decision tick (``DecisionTicker``) the session takes at most one piece
of feedback from the ``FeedbackGate``, runs ``agent.step(obs, feedback, now)``
with the session time, executes ``result.action`` and stores the step. At an
episode's end it stores the episode, pauses briefly, waits (without blocking the
frame loop) until the previous background update has finished, calls
``agent.end_episode(background=True)`` and starts the next episode, so training
never runs in the frame loop.

When the session time is up (``TeachingPlan.minutes``) the last presses are
taken by one more decision, the unfinished episode is stored, the last update is
started, and a ``PolicyEvaluator`` plays the final policy off screen; its
episodes are stored as evaluation episodes, then the session is closed as
completed. ``interrupt`` closes it as interrupted at any moment; nothing that
was stored is lost.

States: running -> between_episodes -> running ... -> finishing -> evaluating -> finished
(or interrupted).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any

import numpy as np

from app.live.evaluation import PolicyEvaluator
from app.live.feedback import FeedbackGate, Given, feedback_kind
from app.live.game import GameEnvironment
from app.live.recording import EvaluationEpisode, SessionRecorder
from app.live.ticks import DecisionTicker
from learner import Agent, EpisodeSummary, StepResult, get_condition
from tasks import Task


class SessionState(StrEnum):
    """Where a session is."""

    RUNNING = "running"
    BETWEEN_EPISODES = "between_episodes"
    FINISHING = "finishing"
    EVALUATING = "evaluating"
    FINISHED = "finished"
    INTERRUPTED = "interrupted"


@dataclass(frozen=True)
class TeachingPlan:
    """What a teaching session is: task, condition, seed, rates and lengths."""

    task: Task
    condition: str
    """A learner condition preset (PL, EQ, AQ, EAQ, EAQPR, or any of ``learner.CONDITIONS``)."""
    seed: int
    """The session seed (from the protocol); the agent is seeded with it, the environments with children of it."""
    decision_rate_hz: float
    minutes: float | None
    """Length of the session; None runs until ``stop``."""
    evaluation_episodes: int = 3
    evaluation_max_steps: int | None = None
    """None: the task's episode cap."""
    episode_pause_s: float = 0.6
    max_catch_up: int = 3
    learner_settings: Mapping[str, Any] = field(default_factory=dict)
    blocking_waits: bool = False
    """Wait for background training and the evaluation in place instead of letting session time pass.

    For stepped-clock runs (no person watching): there a frame's app time has no relation
    to real time, so a wait of one real second would otherwise eat a minute of session time.
    """

    def __post_init__(self) -> None:
        get_condition(self.condition)  # a clear error for an unknown condition, before anything starts
        object.__setattr__(self, "learner_settings", dict(self.learner_settings))

    @property
    def env_seed(self) -> int:
        """Seed of the environment the participant sees."""
        return int(np.random.SeedSequence(self.seed).generate_state(2)[0])

    @property
    def evaluation_seed(self) -> int:
        """Seed of the off-screen environment of the final evaluation."""
        return int(np.random.SeedSequence(self.seed).generate_state(2)[1])

    @property
    def duration_s(self) -> float | None:
        """Length in seconds, or None."""
        return None if self.minutes is None else 60.0 * self.minutes

    def record(self) -> dict[str, Any]:
        """The settings stored with the session, enough to rerun it."""
        return {
            "condition": self.condition,
            "agent_seed": self.seed,
            "env_seed": self.env_seed,
            "evaluation_seed": self.evaluation_seed,
            "decision_rate_hz": self.decision_rate_hz,
            "minutes": self.minutes,
            "evaluation_episodes": self.evaluation_episodes,
            "evaluation_max_steps": self.evaluation_max_steps or self.task.max_episode_steps,
            "episode_pause_s": self.episode_pause_s,
            "learner_settings": dict(self.learner_settings),
            "env_id": self.task.env_id,
            "people_env_kwargs": dict(self.task.people_env_kwargs),
            "blocking_waits": self.blocking_waits,
        }


@dataclass
class SessionCounts:
    """Feedback and queries of a session, by the store's kinds (Table 5's counts)."""

    decisions: int = 0
    corrections: int = 0
    rewards: int = 0
    punishments: int = 0
    holds: int = 0
    unsure: int = 0
    repeats: int = 0
    """Feedback sent because a key was held down (included in the kinds above)."""
    passive_rewards: int = 0
    queries: int = 0
    queries_epistemic: int = 0
    queries_aleatoric: int = 0
    discarded: int = 0
    """Presses at moments without a decision (between episodes, after the end)."""
    query_frames: int = 0
    """Display frames with the smiley shown (counted by the scene)."""

    def count(self, given: Given | None, result: StepResult) -> None:
        """Add one decision."""
        self.decisions += 1
        if given is not None:
            kind, _ = feedback_kind(given.feedback)
            attribute = {
                "correction": "corrections",
                "reward": "rewards",
                "punishment": "punishments",
                "hold": "holds",
                "unsure": "unsure",
            }[kind]
            setattr(self, attribute, getattr(self, attribute) + 1)
            self.repeats += given.repeat
        self.passive_rewards += result.passive_reward
        self.queries += result.query
        self.queries_epistemic += result.query_epistemic
        self.queries_aleatoric += result.query_aleatoric


class TeachingSession:
    """An agent, its environment and a session's records; driven by ``advance(dt)`` from the frame loop."""

    def __init__(
        self,
        plan: TeachingPlan,
        recorder: SessionRecorder,
        *,
        perf_counter: Callable[[], float] = time.perf_counter,
        background_started: Callable[[], object] | None = None,
    ) -> None:
        self.plan = plan
        self._background_started = background_started
        self.recorder = recorder
        task = plan.task
        self.agent = Agent(
            task.observation_shape, task.n_actions, plan.condition, seed=plan.seed, **plan.learner_settings
        )
        self.game = GameEnvironment(task, plan.env_seed)
        self.gate = FeedbackGate()
        self.ticker = DecisionTicker(plan.decision_rate_hz, plan.max_catch_up)
        self.counts = SessionCounts()
        self.state = SessionState.RUNNING
        self.last_result: StepResult | None = None
        self.last_given: tuple[float, Given] | None = None
        """Session time and value of the latest feedback a decision took (for the confirmation)."""
        self.returns: list[float] = []
        """Returns of the finished teaching episodes."""
        self.summaries: list[EpisodeSummary] = []
        """The agent's own summaries of the episodes (cross-checked with the stored episodes in tests)."""
        self.evaluation: tuple[EvaluationEpisode, ...] = ()
        self.feedback_delays: list[float] = []
        """Seconds from a press to the decision that took it."""
        self.decision_seconds: list[float] = []
        """Compute time of each decision (agent step, environment step, store append)."""
        self._perf = perf_counter
        self._between_since = 0.0
        self._agent_episode_open = False
        self._evaluator: PolicyEvaluator | None = None
        self.started = False

    # ------------------------------------------------------------------ life cycle
    def start(self) -> None:
        """Reset the environment for the first episode."""
        self.game.reset()
        self.started = True
        self.recorder.event("session_start", self.plan.record(), now=0.0)

    @property
    def time(self) -> float:
        """Session time in seconds (pauses excluded)."""
        return self.ticker.time

    @property
    def remaining_s(self) -> float | None:
        """Seconds left, or None for an open-ended session."""
        duration = self.plan.duration_s
        return None if duration is None else max(0.0, duration - self.time)

    @property
    def accepting_feedback(self) -> bool:
        """Presses now reach a decision (running, not between episodes or after the end)."""
        return self.state is SessionState.RUNNING

    @property
    def training_active(self) -> bool:
        """A background episode update (or the final evaluation) is running."""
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
            self.ticker.idle(dt)
            if self._is_time_up():
                self._time_up()
            elif self.time - self._between_since >= self.plan.episode_pause_s and self._update_done():
                self._next_episode()
        else:
            self.ticker.idle(dt)
        if self.state is SessionState.FINISHING and self._update_done():
            self._start_evaluation()
        if (
            self.state is SessionState.EVALUATING
            and self._evaluator is not None
            and (self.plan.blocking_waits or self._evaluator.done)
        ):
            self._finish()
        return ran

    def interrupt(self, reason: str) -> None:
        """Close the session now as interrupted (a quit, a frame limit); an evaluation under way is completed."""
        if self.over:
            return
        if self.state is SessionState.EVALUATING:
            self._finish()
            return
        self._discard_pending("interrupted")
        if self.state in (SessionState.RUNNING, SessionState.FINISHING):
            self.recorder.end_episode(self.agent.thresholds)
        self.recorder.event(
            "session_interrupted", {"reason": reason, "state": str(self.state), **self.summary()}, now=self.time
        )
        self.recorder.finish("interrupted")
        self.agent.close()
        self.game.close()
        self.state = SessionState.INTERRUPTED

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

    # ------------------------------------------------------------------ the loop
    def _is_time_up(self) -> bool:
        duration = self.plan.duration_s
        return duration is not None and self.time >= duration - 1e-9

    def _decide(self, now: float) -> None:
        start = self._perf()
        given = self.gate.next_feedback(now)
        observation = self.game.observation
        result = self.agent.step(observation, None if given is None else [given.feedback], now)
        self._agent_episode_open = True
        _, reward, done = self.game.step(result.action)
        self.recorder.step(
            now=now,
            observation=observation,
            executed_action=result.action,
            env_reward=reward,
            feedback=None if given is None else given.feedback,
            result=result,
        )
        self.counts.count(given, result)
        if given is not None:
            self.last_given = (now, given)
            if not given.repeat:
                self.feedback_delays.append(now - given.pressed_at)
        self.last_result = result
        self.decision_seconds.append(self._perf() - start)
        if done:
            self.returns.append(self.game.episode_return)
            self.recorder.end_episode(self.agent.thresholds)
            self.state = SessionState.BETWEEN_EPISODES
            self._between_since = self.time

    def _update_done(self) -> bool:
        """The previous background update has finished (waited for here with ``blocking_waits``)."""
        if self.plan.blocking_waits:
            self.agent.wait()
        return not self.agent.update_pending

    def _started_background(self) -> None:
        if self._background_started is not None:
            self._background_started()

    def _next_episode(self) -> None:
        self.summaries.append(self.agent.end_episode(background=True))
        self._started_background()
        self._agent_episode_open = False
        self._discard_pending("between episodes")
        self.game.reset()
        self.last_result = None
        self.ticker.restart()
        self.state = SessionState.RUNNING

    def _time_up(self) -> None:
        self._discard_pending("session over")
        if self.state is SessionState.RUNNING:
            if self.recorder.episode_steps:
                self.returns.append(self.game.episode_return)
            self.recorder.end_episode(self.agent.thresholds)
        self.state = SessionState.FINISHING

    def _start_evaluation(self) -> None:
        self._discard_pending("session over")
        if self._agent_episode_open:
            self.summaries.append(self.agent.end_episode(background=True))
            self._started_background()
            self._agent_episode_open = False
        max_steps = self.plan.evaluation_max_steps or self.plan.task.max_episode_steps
        self._evaluator = PolicyEvaluator(
            self.agent, self.plan.task, self.plan.evaluation_seed, self.plan.evaluation_episodes, max_steps
        )
        self._evaluator.start()
        self._started_background()
        self.state = SessionState.EVALUATING

    def _finish(self) -> None:
        assert self._evaluator is not None
        self.evaluation = self._evaluator.result()
        for episode in self.evaluation:
            self.recorder.evaluation_episode(episode)
        self.recorder.event("session_end", self.summary(), now=self.time)
        self.recorder.finish("completed")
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

    def summary(self) -> dict[str, Any]:
        """The session's counts, returns and timing, as stored with its end event."""
        delays = np.asarray(self.feedback_delays) if self.feedback_delays else None
        return {
            **{name: getattr(self.counts, name) for name in self.counts.__dataclass_fields__},
            "session_seconds": round(self.time, 3),
            "teaching_returns": [round(r, 3) for r in self.returns],
            "evaluation_returns": [round(e.episode_return, 3) for e in self.evaluation],
            "dropped_decisions": self.ticker.dropped,
            "median_feedback_delay_s": None if delays is None else round(float(np.median(delays)), 4),
        }
