"""What the agent tells its caller: a prediction, one step's result, one episode's summary.

``Agent.predict`` returns a ``Prediction`` (pi(s) of Eq. 3, u_e = G(s), u_a = A(s) and
the query decision), ``Agent.step`` a ``StepResult`` (one pass of Algorithm 3: what to
execute, what to show, what was aggregated into D) and ``Agent.end_episode`` an
``EpisodeSummary`` (the episode's feedback and query counts of Fig. 6). The agent keeps
the counts of the episode under way in ``EpisodeTallies``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from common.vocabulary import EpisodeCounts, QueryCause
from learner.queries import QueryDecision, QueryThresholds


@dataclass(frozen=True)
class Prediction:
    """What the agent thinks of a state, without acting on it."""

    policy_action: int
    """pi(s) of Eq. (3)."""
    probabilities: np.ndarray
    """The weighted ensemble mean (C,); for Deep TAMER the softmax of the mean H(s, .)."""
    head_outputs: np.ndarray
    """Every head's output (K, C): probabilities, or H(s, a) values for Deep TAMER."""
    epistemic_uncertainty: float
    """u_e = G(s)."""
    aleatoric_uncertainty: float
    """u_a = A(s), the predicted probability of a policy mistake."""
    query: QueryDecision
    """Which uncertainties exceed their thresholds, as the condition allows."""


@dataclass(frozen=True)
class StepResult:
    """What to execute and what to show after one pass of Algorithm 3."""

    episode: int
    """Episode index, from 0."""
    t: int
    """Step index within the episode, from 0."""
    policy_action: int
    """a_t = pi(s_t) before any correction."""
    action: int
    """The action to execute: the correction a_h if one came, else the policy action."""
    probabilities: np.ndarray
    epistemic_uncertainty: float
    aleatoric_uncertainty: float
    query_epistemic: bool
    """u_e > th_e with EQ enabled."""
    query_aleatoric: bool
    """u_a > th_a with AQ enabled."""
    corrected: bool
    """A correction was given at this step (and executed)."""
    evaluation: int
    """The evaluation given at this step: +1, -1, or 0 for none."""
    evaluation_credited: bool
    """The evaluation was aggregated for (s_{t-1}, a_{t-1}); False at an episode's first step."""
    passive_reward: bool
    """(s_t, a_t, +1) was aggregated by passive rewarding."""
    updated: bool
    """A per-step update of pi ran at this step."""
    on_hold: bool
    unsure: bool

    @property
    def query(self) -> bool:
        """Whether to show the query (the smiley)."""
        return self.query_epistemic or self.query_aleatoric

    @property
    def query_cause(self) -> QueryCause | None:
        """Epistemic, aleatoric, both or None."""
        return QueryDecision(self.query_epistemic, self.query_aleatoric).cause


@dataclass(frozen=True)
class EpisodeSummary:
    """One episode as the agent saw it, returned by ``end_episode``."""

    episode: int
    counts: EpisodeCounts
    """Its feedback counts, queries and uncertain ratios (u > th, whether or not the condition queries): Fig. 6."""
    dataset_size: int
    update_started: bool
    """An end-of-episode update ran (or, in the background, started)."""
    thresholds: QueryThresholds
    """th_e, th_a in force during the episode."""


@dataclass
class EpisodeTallies:
    """The running counts of the episode under way (numbers of steps; ``EpisodeCounts`` at its end)."""

    steps: int = 0
    corrections: int = 0
    rewards: int = 0
    punishments: int = 0
    passive_rewards: int = 0
    queries: int = 0
    queries_epistemic: int = 0
    queries_aleatoric: int = 0
    uncertain_epistemic: int = 0
    uncertain_aleatoric: int = 0
    uncertain: int = 0

    def count_step(self, prediction: Prediction, thresholds: QueryThresholds) -> None:
        """One more step: whether u_e > th_e and u_a > th_a (queried or not), and the query the condition made."""
        self.steps += 1
        epistemic_high = prediction.epistemic_uncertainty > thresholds.epistemic
        aleatoric_high = prediction.aleatoric_uncertainty > thresholds.aleatoric
        self.uncertain_epistemic += epistemic_high
        self.uncertain_aleatoric += aleatoric_high
        self.uncertain += epistemic_high or aleatoric_high
        self.queries += prediction.query.query
        self.queries_epistemic += prediction.query.epistemic
        self.queries_aleatoric += prediction.query.aleatoric

    def counts(self) -> EpisodeCounts:
        """The episode's ``EpisodeCounts`` (counts and uncertain ratios) from these tallies."""
        return EpisodeCounts.from_tallies(
            self.steps,
            corrections=self.corrections,
            rewards=self.rewards,
            punishments=self.punishments,
            passive_rewards=self.passive_rewards,
            queries_epistemic=self.queries_epistemic,
            queries_aleatoric=self.queries_aleatoric,
            queries_total=self.queries,
            uncertain_epistemic=self.uncertain_epistemic,
            uncertain_aleatoric=self.uncertain_aleatoric,
            uncertain_any=self.uncertain,
        )
