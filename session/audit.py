"""The label audit of a simulated run: how many of the labels that reached the agent were right.

Only a simulated teacher knows the oracle's action at every state, so only a simulated run can
say how good the data set D is. ``LabelAudit`` is a recorder that sits in front of another one
(every call is handed on unchanged) and checks each label against the oracle at the state where
it lands:

* a correction ``Correction(a)`` given at step t labels (s_t, a, +1): right iff a is the oracle's
  action in s_t (with a response delay this is the state it lands on, not the one it was meant for);
* an evaluation ``Evaluation(h)`` at step t labels (s_{t-1}, a_{t-1}, h): right iff h is Eq. (9)'s
  sign for a_{t-1} against the oracle's action in s_{t-1};
* a passive reward at step t labels (s_t, a_t, +1) (Sect. 3.3): right iff a_t is the oracle's action.

``oracle_action`` is called at each step after the teacher has answered it (the simulated
teacher's ``last_oracle_action``).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from common.vocabulary import SessionStatus
from learner import Correction, EpisodeSummary, Evaluation, Feedback, QueryThresholds, StepResult
from session.evaluation import EvaluationEpisode
from session.recorders import Recorder


@dataclass
class LabelTally:
    """Labels that reached the agent during teaching, and how many of them agree with the oracle."""

    teaching_steps: int = 0
    teacher_labels: int = 0
    """Corrections and evaluations delivered by the teacher."""
    teacher_labels_right: int = 0
    passive_labels: int = 0
    """(s_t, a_t, +1) aggregated by passive rewarding."""
    passive_labels_right: int = 0
    correction_labels: int = 0
    """Of the teacher labels, the corrections (a held key's repeats included)."""
    correction_labels_right: int = 0

    def as_dict(self) -> dict[str, int]:
        return asdict(self)


def label_is_right(value: Feedback, oracle_action: int, previous: tuple[int, int] | None) -> bool | None:
    """Whether a teacher's label agrees with the oracle where it lands (None if ``value`` is not a label).

    ``previous`` is (oracle action in s_{t-1}, executed a_{t-1}), None at an episode's first step.
    """
    if isinstance(value, Correction):
        return value.action == oracle_action
    if isinstance(value, Evaluation):
        if previous is None:
            return None
        oracle_before, executed_before = previous
        return value.h == (1 if oracle_before == executed_before else -1)
    return None


class LabelAudit:
    """A ``Recorder`` in front of ``inner`` that tallies the labels of a simulated run (module docstring)."""

    def __init__(self, inner: Recorder, oracle_action: Callable[[], int | None]) -> None:
        self.inner = inner
        self.tally = LabelTally()
        self._oracle_action = oracle_action
        self._previous: tuple[int, int] | None = None

    def step(
        self,
        *,
        now: float,
        observation: np.ndarray,
        executed_action: int,
        env_reward: float,
        feedback: Sequence[Feedback] = (),
        result: StepResult | None = None,
    ) -> object:
        self._audit(self._oracle_action(), executed_action, feedback, result)
        return self.inner.step(
            now=now,
            observation=observation,
            executed_action=executed_action,
            env_reward=env_reward,
            feedback=feedback,
            result=result,
        )

    def _audit(
        self, oracle: int | None, executed_action: int, feedback: Sequence[Feedback], result: StepResult | None
    ) -> None:
        """Tally one step's labels against ``oracle`` (the oracle's action in s_t; None: not known, not judged)."""
        tally = self.tally
        tally.teaching_steps += 1
        if oracle is None:
            self._previous = None  # an evaluation of this step's action at the next one cannot be judged
            return
        for value in feedback:
            right = label_is_right(value, oracle, self._previous)
            if right is not None:
                tally.teacher_labels += 1
                tally.teacher_labels_right += right
                if isinstance(value, Correction):
                    tally.correction_labels += 1
                    tally.correction_labels_right += right
                self._label_checked(value, right)
        if result is not None and result.passive_reward:
            tally.passive_labels += 1
            tally.passive_labels_right += executed_action == oracle
        self._previous = (oracle, executed_action)

    def _label_checked(self, value: Feedback, right: bool) -> None:
        """Called for every teacher label judged (a hook of ``session.informativeness.InformativenessAudit``)."""

    def _episode_ended(self, thresholds: QueryThresholds | None) -> None:
        """Called as an episode closes, with the thresholds in force during it (the agent's ``summary``'s
        when given, as ``StoreRecorder.end_episode`` takes them); a hook of ``InformativenessAudit``."""

    def end_episode(
        self,
        thresholds: QueryThresholds | None,
        *,
        summary: EpisodeSummary | None = None,
        now: float | None = None,
        episode_return: float = 0.0,
    ) -> object:
        self._previous = None
        self._episode_ended(summary.thresholds if summary is not None else thresholds)
        return self.inner.end_episode(thresholds, summary=summary, now=now, episode_return=episode_return)

    def evaluation_episode(self, episode: EvaluationEpisode, *, now: float | None = None) -> object:
        return self.inner.evaluation_episode(episode, now=now)

    def event(self, kind: str, payload: Mapping[str, Any] | None = None, *, now: float | None = None) -> None:
        self.inner.event(kind, payload, now=now)

    def finish(self, status: str = SessionStatus.COMPLETED) -> None:
        self.inner.finish(status)
