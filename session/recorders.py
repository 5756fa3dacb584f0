"""What a session keeps: every step in the study store, or only the episodes for fast sweeps.

Both recorders take the same calls from ``session.loop.TeachingSession``
(``step``, ``end_episode``, ``evaluation_episode``, ``event``, ``finish``):

- ``StoreRecorder`` numbers the session's decisions and episodes, appends one
  ``StepRecord`` per decision at once (the store commits each on its own), and
  summarises each finished episode from exactly the steps it stored
  (``data.summarize_episode``), so the episode counts always agree with the steps.
  A person's session and a simulated run stored this way have the same records;
  a simulated run adds the oracle's audit of each step (``audit_step``).
- ``EpisodeLog`` keeps one row per episode (the agent's own ``EpisodeCounts``, the
  return, |D| and the simulated time) and nothing per step: what the sweeps of
  Tables 1-4 need, at no cost per decision.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any, Protocol

import numpy as np

from common.vocabulary import EPISODE_COUNT_FIELDS, SessionStatus
from data import (
    EpisodeRecord,
    EventRecord,
    StepAuditRecord,
    StepRecord,
    StudyStore,
    encode_observation,
    summarize_episode,
)
from learner import EpisodeSummary, Feedback, QueryThresholds, StepResult
from session.errors import SessionError
from session.evaluation import EvaluationEpisode
from session.gate import feedback_kind

WallTime = Callable[[], float]
"""Unix time for records (``time.time`` in the app, a fake in tests)."""


class Recorder(Protocol):
    """Where a session's steps, episodes and events go."""

    def step(
        self,
        *,
        now: float,
        observation: np.ndarray,
        executed_action: int,
        env_reward: float,
        feedback: Sequence[Feedback] = (),
        result: StepResult | None = None,
    ) -> object: ...

    def end_episode(
        self,
        thresholds: QueryThresholds | None,
        *,
        summary: EpisodeSummary | None = None,
        now: float | None = None,
        episode_return: float = 0.0,
    ) -> object:
        """Close the episode; ``episode_return`` is the session's (with a truncation penalty)."""
        ...

    def evaluation_episode(self, episode: EvaluationEpisode, *, now: float | None = None) -> object: ...

    def event(self, kind: str, payload: Mapping[str, Any] | None = None, *, now: float | None = None) -> None: ...

    def finish(self, status: str = SessionStatus.COMPLETED) -> None: ...


def _one_feedback(feedback: Feedback | Sequence[Feedback] | None) -> Feedback | None:
    """The single feedback value a stored step keeps (the store has one kind per decision)."""
    if feedback is None or isinstance(feedback, Feedback):
        return feedback
    if len(feedback) > 1:
        raise SessionError(f"a stored step keeps one feedback value per decision, got {len(feedback)}: {feedback!r}")
    return feedback[0] if feedback else None


class StoreRecorder:
    """The records of one running session of the study store, step by step."""

    def __init__(
        self,
        store: StudyStore,
        session_id: int,
        participant_id: str,
        wall_time: WallTime,
        *,
        store_observations: bool = True,
        on_completed: Callable[[], object] | None = None,
    ) -> None:
        self.store = store
        self.session_id = session_id
        self.participant_id = participant_id
        self._wall_time = wall_time
        self._store_observations = store_observations
        self._on_completed = on_completed
        """Writes stored in the one transaction that closes the session as completed (the study completes its phase)."""
        self.step_index = 0
        self.episode_index = 0
        self._episode_steps: list[StepRecord] = []
        self.episodes: list[EpisodeRecord] = []
        """Every episode recorded, teaching and evaluation."""
        self.status = SessionStatus.RUNNING

    # ------------------------------------------------------------------ steps
    def step(
        self,
        *,
        now: float,
        observation: np.ndarray,
        executed_action: int,
        env_reward: float,
        feedback: Feedback | Sequence[Feedback] | None = (),
        result: StepResult | None = None,
    ) -> StepRecord:
        """Store one decision; ``result`` is the agent's (None when the participant plays).

        Without a result the participant's own action is both the policy and the executed action.
        """
        given = _one_feedback(feedback)
        kind, label = feedback_kind(given) if given is not None else (None, None)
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

    def audit_step(
        self, oracle_action: int | None, label_right: bool | None, in_region: bool | None
    ) -> StepAuditRecord:
        """Store the oracle's audit of the step stored last (``session.InformativenessAudit``'s ``on_step``)."""
        if self.step_index == 0:
            raise SessionError("audit_step: expected a stored step to audit, got none yet")
        record = StepAuditRecord(
            self.session_id,
            self.step_index - 1,
            oracle_action=None if oracle_action is None else int(oracle_action),
            label_right=label_right,
            in_region=None if in_region is None else bool(in_region),
        )
        self.store.append_step_audit(record)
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
    def end_episode(
        self,
        thresholds: QueryThresholds | None,
        *,
        summary: EpisodeSummary | None = None,
        now: float | None = None,
        episode_return: float = 0.0,
    ) -> EpisodeRecord | None:
        """Store the current episode's summary from its steps (None if it has no step) and start the next one.

        The counts and the return come from the stored steps (the return is the sum of
        their rewards; a truncation penalty, in ``episode_return``, is not a step's reward
        and is left to the analysis), the uncertain ratios from ``thresholds`` (the
        agent's ``summary``, if given, supplies the thresholds in force during the episode).
        """
        if summary is not None:
            thresholds = summary.thresholds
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

    def evaluation_episode(self, episode: EvaluationEpisode, *, now: float | None = None) -> EpisodeRecord:
        """Store one evaluation episode of the final policy (no steps are stored for it)."""
        record = EpisodeRecord.from_counts(
            self.session_id,
            self.episode_index,
            episode.episode_return,
            episode.counts,
            evaluation=True,
            wall_time=self._wall_time(),
        )
        self.store.append_episode(record)
        self.episodes.append(record)
        self.episode_index += 1
        return record

    def evaluation_after_end(self, episodes: Sequence[EvaluationEpisode], payload: Mapping[str, Any]) -> None:
        """Store the evaluation episodes of the final policy and an ``evaluation_end`` event in one transaction.

        For an evaluation that ran after the session closed as completed (or while it
        still runs); nothing is stored when there are no episodes but the event.
        """
        records = [
            EpisodeRecord.from_counts(
                self.session_id,
                self.episode_index + k,
                episode.episode_return,
                episode.counts,
                evaluation=True,
                wall_time=self._wall_time(),
            )
            for k, episode in enumerate(episodes)
        ]
        with self.store.atomic(f"storing the evaluation of session {self.session_id}"):
            if records:
                self.store.append_evaluation_episodes(records)
            self.event("evaluation_end", payload)
        self.episodes += records
        self.episode_index += len(records)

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

    def finish(self, status: str = SessionStatus.COMPLETED) -> None:
        """Close the session as 'completed' or 'interrupted' (once; later calls do nothing).

        A completed session is closed in one transaction with ``on_completed``'s writes:
        both are stored or neither (also when the program is killed).
        """
        if self.status != SessionStatus.RUNNING:
            return
        with self.store.atomic(f"closing session {self.session_id}"):
            self.store.end_session(self.session_id, status=status, wall_time=self._wall_time())
            if status == SessionStatus.COMPLETED and self._on_completed is not None:
                self._on_completed()
        self.status = status


class EpisodeLog:
    """One row per episode, nothing per step: the light recorder of the simulated sweeps.

    A teaching episode's row holds the agent's ``EpisodeCounts`` (``summary``), |D| after
    it and the session time; an evaluation episode's row the counts of
    ``evaluate_policy`` (no feedback). ``identity`` (run, task, method, seed) starts
    every row; ``on_episode`` is called with each row as it is made.
    """

    def __init__(
        self,
        identity: Mapping[str, Any],
        *,
        dataset_size: Callable[[], int],
        on_episode: Callable[[dict], None] | None = None,
    ) -> None:
        self.identity = dict(identity)
        self.rows: list[dict] = []
        self._dataset_size = dataset_size
        self._on_episode = on_episode
        self.status = SessionStatus.RUNNING

    def step(self, **_: Any) -> None:
        """Nothing per decision."""

    def _row(self, teaching: bool, episode_return: float, counts: dict, now: float | None) -> dict:
        row = {
            **self.identity,
            "episode": len(self.rows),
            "teaching": teaching,
            "return": episode_return,
            **counts,
            "dataset_size": self._dataset_size(),
            "sim_seconds": now,
        }
        self.rows.append(row)
        if self._on_episode is not None:
            self._on_episode(row)
        return row

    def end_episode(
        self,
        thresholds: QueryThresholds | None,
        *,
        summary: EpisodeSummary | None = None,
        now: float | None = None,
        episode_return: float = 0.0,
    ) -> dict:
        """The row of a teaching episode; needs the agent's ``summary``."""
        if summary is None:
            raise SessionError("EpisodeLog keeps the agent's own counts: end the episode's update first")
        return self._row(True, episode_return, summary.counts.as_dict(), now)

    def evaluation_episode(self, episode: EvaluationEpisode, *, now: float | None = None) -> dict:
        """The row of an evaluation episode."""
        return self._row(False, episode.episode_return, episode.counts.as_dict(), now)

    def event(self, kind: str, payload: Mapping[str, Any] | None = None, *, now: float | None = None) -> None:
        """Events are not kept."""

    def finish(self, status: str = SessionStatus.COMPLETED) -> None:
        """Close the log."""
        self.status = SessionStatus(status)


EPISODE_LOG_COLUMNS: tuple[str, ...] = (
    "run",
    "task",
    "method",
    "seed",
    "episode",
    "teaching",
    "return",
    *EPISODE_COUNT_FIELDS,
    "dataset_size",
    "sim_seconds",
)
"""The columns of an ``EpisodeLog`` row of a simulated run."""
