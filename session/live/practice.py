"""Practice: the participant plays the game themselves with the keyboard (Sect. 4.1.2, five minutes).

No agent: at every decision the action is the most recently pressed action key
still held, else the task's "no key" action (``Task.noop_action``), or, for a
task without one (CartPole always pushes), the last action played. Every
decision is stored as a step of the practice session, with the participant's
action as both the policy's and the executed action.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum
from typing import Any

import numpy as np

from common.vocabulary import SessionStatus
from session import StoreRecorder
from session.live.paced import PacedSession
from tasks import Task


class PracticeState(StrEnum):
    """Where a practice phase is."""

    RUNNING = "running"
    BETWEEN_EPISODES = "between_episodes"
    FINISHED = "finished"
    INTERRUPTED = "interrupted"


@dataclass(frozen=True)
class PracticePlan:
    """Task, seed, rate and length of the practice phase."""

    task: Task
    seed: int
    decision_rate_hz: float
    minutes: float
    episode_pause_s: float = 0.6
    max_catch_up: int = 3

    @property
    def env_seed(self) -> int:
        """Seed of the practice environment."""
        return int(np.random.SeedSequence(self.seed).generate_state(1)[0])

    def record(self) -> dict[str, Any]:
        """The settings stored with the practice session."""
        return {
            "mode": "practice",
            "env_seed": self.env_seed,
            "decision_rate_hz": self.decision_rate_hz,
            "minutes": self.minutes,
            "env_id": self.task.env_id,
            "people_env_kwargs": dict(self.task.people_env_kwargs),
        }


class PracticeSession(PacedSession):
    """The participant's own play, driven by ``advance(dt)``."""

    plan: PracticePlan

    def __init__(self, plan: PracticePlan, recorder: StoreRecorder) -> None:
        super().__init__(plan, recorder, 60.0 * plan.minutes)
        self.state = PracticeState.RUNNING
        self._held: list[int] = []
        self._pressed: list[int] = []
        self.last_action: int = plan.task.noop_action if plan.task.noop_action is not None else 0
        self.returns: list[float] = []

    @property
    def over(self) -> bool:
        """Finished or interrupted."""
        return self.state in (PracticeState.FINISHED, PracticeState.INTERRUPTED)

    def press_action(self, action: int) -> None:
        """An action key went down; a tap between two decisions still plays once."""
        if action in self._held:
            self._held.remove(action)
        self._held.append(action)
        self._pressed.append(action)

    def release_action(self, action: int) -> None:
        """An action key went up."""
        if action in self._held:
            self._held.remove(action)

    def release_all(self) -> None:
        """Forget held keys (the keyboard went to an overlay)."""
        self._held.clear()

    def _action(self) -> int:
        if self._pressed:
            return self._pressed.pop(0)
        if self._held:
            return self._held[-1]
        noop = self.plan.task.noop_action
        return self.last_action if noop is None else noop

    def advance(self, dt: float) -> int:
        """Let ``dt`` pass; the number of decisions run."""
        if not self.started:
            raise RuntimeError("PracticeSession.advance before start")
        ran = 0
        if self.state is PracticeState.RUNNING:
            for due in self.ticker.advance(dt):
                self._decide(due)
                ran += 1
                if self.state is not PracticeState.RUNNING:
                    break
        elif self.state is PracticeState.BETWEEN_EPISODES:
            self.ticker.idle(dt)
            if self.time - self._between_since >= self.plan.episode_pause_s:
                self.game.reset()
                self.ticker.restart()
                self.state = PracticeState.RUNNING
        else:
            self.ticker.idle(dt)
        if not self.over and self.length.is_up(self.time):
            if self.state is PracticeState.RUNNING and self.recorder.episode_steps:
                self.returns.append(self.game.episode_return)
            self.recorder.end_episode(None)
            self.recorder.event("session_end", self.summary(), now=self.time)
            self.recorder.finish(SessionStatus.COMPLETED)
            self.game.close()
            self.state = PracticeState.FINISHED
        return ran

    def _decide(self, now: float) -> None:
        action = self._action()
        observation = self.game.observation
        _, reward, done = self.game.step(action)
        self.last_action = action
        self.recorder.step(now=now, observation=observation, executed_action=action, env_reward=reward)
        if done:
            self.returns.append(self.game.episode_return)
            self.recorder.end_episode(None)
            self.state = PracticeState.BETWEEN_EPISODES
            self._between_since = self.time

    def interrupt(self, reason: str) -> None:
        """Close the practice session as interrupted."""
        if self.over:
            return
        try:
            if self.state is PracticeState.RUNNING:
                self.recorder.end_episode(None)
            self.recorder.event("session_interrupted", {"reason": reason, **self.summary()}, now=self.time)
            self.recorder.finish(SessionStatus.INTERRUPTED)
        finally:  # the game stops even when the store can take no more records
            self.game.close()
            self.state = PracticeState.INTERRUPTED

    def summary(self) -> dict[str, Any]:
        """Decisions and returns of the practice."""
        return {
            "decisions": self.ticker.decisions,
            "session_seconds": round(self.time, 3),
            "returns": [round(r, 3) for r in self.returns],
            "dropped_decisions": self.ticker.dropped,
        }
