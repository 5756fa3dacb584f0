"""Writing one session to the study store as it happens: steps, episodes, events, the session's end.

``SessionRecorder`` numbers the session's decisions and episodes, appends one
``StepRecord`` per decision at once (the store commits each on its own), and
summarises each finished episode from exactly the steps it stored
(``data.summarize_episode``), so the episode counts always agree with the steps.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from app.clock import WallTime
from app.live.feedback import feedback_kind
from data import EpisodeRecord, EventRecord, StepRecord, StudyStore, encode_observation, summarize_episode
from learner import Feedback, QueryThresholds, StepResult


@dataclass(frozen=True)
class EvaluationEpisode:
    """One greedy episode of the final policy, without feedback (``app.live.evaluation``)."""

    episode_return: float
    length: int
    queries_epistemic: int
    """Decisions at which EQ would have asked (condition permitting)."""
    queries_aleatoric: int
    queries_total: int
    uncertain_epistemic: int
    """Decisions with u_e above th_e, whatever the condition."""
    uncertain_aleatoric: int
    uncertain_any: int


class SessionRecorder:
    """The records of one running session of the store."""

    def __init__(
        self,
        store: StudyStore,
        session_id: int,
        participant_id: str,
        wall_time: WallTime,
        *,
        store_observations: bool = True,
    ) -> None:
        self.store = store
        self.session_id = session_id
        self.participant_id = participant_id
        self._wall_time = wall_time
        self._store_observations = store_observations
        self.step_index = 0
        self.episode_index = 0
        self._episode_steps: list[StepRecord] = []
        self.episodes: list[EpisodeRecord] = []
        """Every episode recorded, teaching and evaluation."""
        self.status = "running"

    # ------------------------------------------------------------------ steps
    def step(
        self,
        *,
        now: float,
        observation: np.ndarray,
        executed_action: int,
        env_reward: float,
        feedback: Feedback | None = None,
        result: StepResult | None = None,
    ) -> StepRecord:
        """Store one decision; ``result`` is the agent's (None when the participant plays).

        Without a result the participant's own action is both the policy and the executed action.
        """
        kind, label = feedback_kind(feedback) if feedback is not None else (None, None)
        record = StepRecord(
            session_id=self.session_id,
            step_index=self.step_index,
            episode_index=self.episode_index,
            episode_step=len(self._episode_steps),
            monotonic_time=float(now),
            wall_time=self._wall_time(),
            policy_action=int(result.policy_action if result is not None else executed_action),
            executed_action=int(executed_action),
            env_reward=float(env_reward),
            observation=encode_observation(observation) if self._store_observations else None,
            feedback_kind=kind,
            feedback_label=label,
            passive=bool(result.passive_reward) if result is not None else False,
            epistemic_uncertainty=float(result.epistemic_uncertainty) if result is not None else None,
            aleatoric_uncertainty=float(result.aleatoric_uncertainty) if result is not None else None,
            query=bool(result.query) if result is not None else False,
            query_cause=result.query_cause if result is not None else None,
            updated=bool(result.updated) if result is not None else False,
        )
        self.store.append_step(record)
        self._episode_steps.append(record)
        self.step_index += 1
        return record

    @property
    def episode_steps(self) -> int:
        """Decisions stored in the current episode."""
        return len(self._episode_steps)

    @property
    def episode_return(self) -> float:
        """Sum of the environment's rewards in the current episode so far."""
        return float(sum(s.env_reward for s in self._episode_steps))

    # ------------------------------------------------------------------ episodes
    def end_episode(self, thresholds: QueryThresholds | None) -> EpisodeRecord | None:
        """Store the current episode's summary (None if it has no step) and start the next one."""
        if not self._episode_steps:
            return None
        record = summarize_episode(
            self._episode_steps,
            epistemic_threshold=thresholds.epistemic if thresholds else float("inf"),
            aleatoric_threshold=thresholds.aleatoric if thresholds else float("inf"),
            wall_time=self._wall_time(),
        )
        self.store.append_episode(record)
        self.episodes.append(record)
        self._episode_steps = []
        self.episode_index += 1
        return record

    def evaluation_episode(self, episode: EvaluationEpisode) -> EpisodeRecord:
        """Store one evaluation episode of the final policy (no steps are stored for it)."""
        length = max(episode.length, 1)
        record = EpisodeRecord(
            session_id=self.session_id,
            episode_index=self.episode_index,
            episode_return=float(episode.episode_return),
            length=int(episode.length),
            queries_epistemic=episode.queries_epistemic,
            queries_aleatoric=episode.queries_aleatoric,
            queries_total=episode.queries_total,
            uncertain_ratio_epistemic=episode.uncertain_epistemic / length,
            uncertain_ratio_aleatoric=episode.uncertain_aleatoric / length,
            uncertain_ratio_any=episode.uncertain_any / length,
            evaluation=True,
            wall_time=self._wall_time(),
        )
        self.store.append_episode(record)
        self.episodes.append(record)
        self.episode_index += 1
        return record

    # ------------------------------------------------------------------ events and the end
    def event(self, kind: str, payload: Mapping[str, Any] | None = None, *, now: float | None = None) -> None:
        """An event of this session (session time ``now`` when known)."""
        self.store.log_event(
            EventRecord(
                kind,
                self._wall_time(),
                participant_id=self.participant_id,
                session_id=self.session_id,
                monotonic_time=now,
                payload=dict(payload or {}),
            )
        )

    def finish(self, status: str = "completed") -> None:
        """Close the session as 'completed' or 'interrupted' (once; later calls do nothing)."""
        if self.status != "running":
            return
        self.store.end_session(self.session_id, status=status, wall_time=self._wall_time())
        self.status = status
