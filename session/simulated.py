"""The simulated teacher of Sect. 4.1.1: feedback from an oracle expert, with mistakes.

The teacher produces the same feedback values as a person in the app; the loop
never knows which one it has (``session.teacher.Teacher``). At each decision it
asks its oracle for a_h in s_t, looks at the agent's query at s_t (and its cause)
and, for evaluations, at the previous step's oracle and executed actions
(``TeacherObservation``); ``respond`` is that rule on its own.

What the paper fixes:

* feedback on a fixed fraction of the steps (``feedback_rate``) during a fixed
  number of episodes (``feedback_episodes``);
* corrections or evaluations with probability ``correction_share`` (50% or 100%);
* a correction is the oracle's action a_h; an evaluation follows Eq. (9):
  h = +1 if the evaluated action equals the oracle's, else -1;
* ``mistake_rate`` (40%): a wrong correction is a uniformly random *other*
  action, a wrong evaluation has the opposite sign;
* "no mistakes in AQ": no mistakes at steps where the agent queries because of
  aleatoric uncertainty;
* active learners get no more feedback than passive ones: random feedback is
  reduced to compensate for the feedback given to queries.

Where the paper is silent (our choices, all settings):

* Evaluations judge the previous step's executed action against the oracle's
  action in the previous state, since the agent credits an evaluation at step t
  to (s_{t-1}, a_{t-1}) (Sect. 3.1.2). An evaluation drawn at an episode's first
  step, where there is nothing to evaluate, is not given.
* Queries are answered in stretches, as a person does: when a stretch of
  consecutive queried steps begins, the teacher engages with probability
  ``query_response_probability``; engaged, it gives feedback at each queried
  step with probability ``query_feedback_rate``; not engaged, it stays silent for
  the whole stretch (so passive rewarding can happen after the grace period).
  With ``attention_span_steps`` set, the decision to engage or not is drawn
  again after that many queried steps, so a silent spell inside a long stretch
  of queries lasts at most that long (a person's lapse of attention, not a
  whole episode's silence).
* Compensation is a running budget over the episode's steps so far, n of them,
  u unqueried: at an unqueried step random feedback comes with probability
  (rate x n - feedback given at queries) / u, clipped to [0, 1], and queries are
  answered only while the feedback given stays below rate x n + 1. A passive
  learner (no queries) thus gets feedback on ``feedback_rate`` of its steps, and
  an active learner about the same amount, much of it at its queries.
* ``rate_multiplier`` scales the feedback rate (CEILing 3x).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from common.checks import require_fractions, require_int, require_optional_int, require_positive
from learner import Correction, Evaluation, Feedback, SettingsError
from session.teacher import TeachingView
from tasks import Oracle


@dataclass(frozen=True)
class TeacherConfig:
    """The oracle variables of the simulated teacher."""

    feedback_rate: float = 0.3
    """Fraction of steps with feedback (before ``rate_multiplier``)."""
    feedback_episodes: int = 50
    """Episodes with feedback; after them the teacher is silent."""
    correction_share: float = 0.5
    """Probability that a piece of feedback is a correction (else an evaluation); 1.0 = corrections only."""
    mistake_rate: float = 0.4
    """Probability that a piece of feedback is wrong."""
    no_mistakes_in_aq: bool = False
    """No mistakes at steps where the agent queries for aleatoric uncertainty."""
    query_response_probability: float = 0.7
    """Probability of engaging with a new stretch of queries."""
    query_feedback_rate: float = 0.5
    """Per-step feedback probability while engaged with a stretch of queries."""
    rate_multiplier: float = 1.0
    """Scales feedback_rate (CEILing 3x uses 3)."""
    attention_span_steps: int | None = None
    """If set, redraw the engagement decision after this many queried steps of one stretch (None: once per stretch)."""

    def __post_init__(self) -> None:
        fractions = ("feedback_rate", "correction_share", "mistake_rate", "query_response_probability")
        require_fractions(self, (*fractions, "query_feedback_rate"), prefix="teacher ", error=SettingsError)
        require_positive(self.rate_multiplier, "teacher rate_multiplier", error=SettingsError)
        require_int(self.feedback_episodes, "teacher feedback_episodes", error=SettingsError)
        require_optional_int(self.attention_span_steps, "teacher attention_span_steps", minimum=1, error=SettingsError)

    @property
    def effective_rate(self) -> float:
        """The feedback rate after the multiplier, capped at 1."""
        return min(1.0, self.feedback_rate * self.rate_multiplier)


@dataclass(frozen=True)
class TeacherState:
    """Per-episode counters of the teacher (a pure state, advanced by ``teacher_feedback``)."""

    episode: int = 0
    steps: int = 0
    feedback_given: int = 0
    unqueried_steps: int = 0
    query_feedback: int = 0
    engaged: bool = False
    querying: bool = False
    stretch_steps: int = 0
    """Queried steps since the engagement decision was last drawn."""


@dataclass(frozen=True)
class TeacherObservation:
    """What the teacher sees at step t."""

    oracle_action: int
    """a_h = the oracle's action in s_t."""
    query: bool
    """The agent queries at s_t."""
    query_aleatoric: bool
    """The query (if any) is caused by aleatoric uncertainty."""
    previous_oracle_action: int | None
    """The oracle's action in s_{t-1}, or None at the episode's first step."""
    previous_action: int | None
    """The action executed at t-1, or None at the episode's first step."""


def evaluation_label(oracle_action: int, evaluated_action: int) -> int:
    """Eq. (9): h = +1 if the evaluated action equals the oracle's, else -1."""
    return 1 if oracle_action == evaluated_action else -1


def wrong_correction(oracle_action: int, n_actions: int, rng: np.random.Generator) -> int:
    """A uniformly random action other than the oracle's."""
    other = int(rng.integers(0, n_actions - 1))
    return other if other < oracle_action else other + 1


class SimulatedTeacher:
    """A seeded simulated teacher (a ``Teacher``); ``respond`` is its rule for one ``TeacherObservation``.

    With an ``oracle``, ``feedback(view, now)`` runs the oracle's protocol itself:
    ``reset(env)`` at each episode's first decision, ``observe(a_{t-1})`` and
    ``act(env, s_t)`` at every decision, and the agent's query at s_t from
    ``view.prediction``.
    """

    def __init__(
        self, config: TeacherConfig, n_actions: int, rng: np.random.Generator | int, oracle: Oracle | None = None
    ) -> None:
        if n_actions < 2:
            raise SettingsError(f"a teacher needs at least 2 actions, got {n_actions}")
        self.config = config
        self.n_actions = n_actions
        self.rng = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
        self.oracle = oracle
        self.state = TeacherState()
        self._previous_oracle_action: int | None = None

    @property
    def active(self) -> bool:
        """Whether this episode still gets feedback."""
        return self.state.episode < self.config.feedback_episodes

    def end_episode(self) -> None:
        """Start the next episode's counters."""
        self.state = TeacherState(episode=self.state.episode + 1)

    def feedback(self, view: TeachingView, now: float) -> tuple[Feedback, ...]:
        """The feedback for the decision at ``view`` (the ``Teacher`` call; needs an oracle)."""
        oracle = self.oracle
        if oracle is None:
            raise SettingsError("SimulatedTeacher.feedback needs an oracle; give one, or call respond()")
        if view.episode_step == 0:
            oracle.reset(view.env)
            self._previous_oracle_action = None
        else:
            oracle.observe(view.previous_action)
        oracle_action = oracle.act(view.env, view.observation)
        query = view.prediction.query
        seen = TeacherObservation(
            oracle_action, query.query, query.aleatoric, self._previous_oracle_action, view.previous_action
        )
        self._previous_oracle_action = oracle_action
        return self.respond(seen)

    def respond(self, seen: TeacherObservation) -> tuple[Feedback, ...]:
        """The feedback for this step (empty when silent)."""
        c, s, rng = self.config, self.state, self.rng
        steps = s.steps + 1
        target = c.effective_rate * steps  # feedback due over the episode's steps so far
        engaged, give, stretch_steps = s.engaged, False, s.stretch_steps + 1 if seen.query else 0
        if self.active and seen.query:
            span_over = c.attention_span_steps is not None and s.stretch_steps >= c.attention_span_steps
            if not s.querying or span_over:  # a new stretch of queries begins, or attention is redrawn
                engaged = bool(rng.random() < c.query_response_probability)
                stretch_steps = 1
            give = engaged and s.feedback_given < target + 1 and bool(rng.random() < c.query_feedback_rate)
        elif self.active:
            unqueried = s.unqueried_steps + 1
            probability = min(1.0, max(0.0, (target - s.query_feedback) / unqueried))
            give = bool(rng.random() < probability)
        result = self._one_feedback(seen) if give else None
        given = result is not None
        self.state = TeacherState(  # built directly: dataclasses.replace costs more than the rest of the step
            episode=s.episode,
            steps=steps,
            feedback_given=s.feedback_given + given,
            unqueried_steps=s.unqueried_steps + (not seen.query),
            query_feedback=s.query_feedback + (given and seen.query),
            engaged=engaged and seen.query,
            querying=seen.query,
            stretch_steps=stretch_steps,
        )
        return () if result is None else (result,)

    def _one_feedback(self, seen: TeacherObservation) -> Feedback | None:
        c, rng = self.config, self.rng
        mistake_rate = 0.0 if (c.no_mistakes_in_aq and seen.query_aleatoric) else c.mistake_rate
        mistaken = bool(rng.random() < mistake_rate)
        correct = bool(rng.random() < c.correction_share)
        if not correct and seen.previous_action is None:
            return None  # nothing to evaluate at an episode's first step
        if correct:
            action = wrong_correction(seen.oracle_action, self.n_actions, rng) if mistaken else seen.oracle_action
            return Correction(action)
        h = evaluation_label(seen.previous_oracle_action, seen.previous_action)
        return Evaluation(-h if mistaken else h)
