"""The simulated teachers of Sect. 4.1.1: feedback from an oracle expert, with mistakes.

A teacher produces the same feedback values as a person in the app; the loop
never knows which one it has (``session.teacher.Teacher``). At each decision it
asks its oracle for a_h in s_t, looks at the agent's query at s_t (and its cause)
and action, and, for evaluations, at the previous step's oracle and executed
actions (``TeacherObservation``); ``respond`` is that rule on its own.

What the paper fixes, for every model below:

* feedback on a fixed fraction r of the steps (``feedback_rate``) during a fixed
  number of episodes (``feedback_episodes``);
* corrections or evaluations with probability ``correction_share`` (50% or 100%);
* a correction is the oracle's action a_h; an evaluation follows Eq. (9):
  h = +1 if the evaluated action equals the oracle's, else -1;
* ``mistake_rate`` (40%): a wrong correction is a uniformly random *other*
  action, a wrong evaluation has the opposite sign;
* "no mistakes in AQ": no mistakes at steps where the agent queries because of
  aleatoric uncertainty;
* where the mistakes fall (``inconsistency``): ``uniform`` (the paper's) errs at
  ``mistake_rate`` wherever the state is; ``regional`` errs at ``region_mistake_rate``
  where the judged state lies in the task's ``inconsistency_region`` (``tasks.StateRegion``:
  one scalar a person sees beyond a threshold, e.g. "the pole swings fast") and at
  ``mistake_rate`` elsewhere, so that a person who is "inconsistent in some situations"
  (Sect. 3.2.2) can be simulated and the aleatoric queries (A(s) > th_a) checked against
  the region. A correction judges s_t, an evaluation (s_{t-1}, a_{t-1}), so an evaluation
  uses whether s_{t-1} was in the region; "no mistakes in AQ" still makes it 0 at
  aleatoric-queried steps. The rule of when feedback is given, and so its budget, is the
  same in both modes for every model below, and so is the order of the draws (a regional
  teacher with both rates equal gives exactly a uniform teacher's feedback; with other rates
  the steps with feedback differ only because a wrong correction draws its action);
* active learners get no more feedback than passive ones: "the random feedback
  is controlled in order to compensate for the number of time steps wherein the
  learner requested feedback".

Evaluations judge the previous step's executed action against the oracle's action
in the previous state, since the agent credits an evaluation at step t to
(s_{t-1}, a_{t-1}) (Sect. 3.1.2); one drawn at an episode's first step, with
nothing to evaluate, is not given. ``rate_multiplier`` scales r (CEILing 3x).

The models (``TeacherConfig.model``):

* ``paper`` (the default; the literal reading of Sect. 4.1.1): one budget of r per
  step for every learner. The share of queried steps is q, a running mean over the last
  ``QUERY_WINDOW_STEPS`` decisions. A queried step is answered at random with
  probability min(1, r / q), so queries take the whole budget when the learner
  asks on more than r of its steps; an unqueried step gets feedback with
  probability max(0, r - q) / (1 - q), so whatever the queries leave of the budget
  goes to random unqueried steps; the expected share is r either way. Nothing is
  paced: silences fall where the draws put them.
* ``error_driven`` (a test of Sect. 3.3's assumption that silence means approval):
  the same budget, with the probability of each step tilted towards steps where the
  agent's action differs from the oracle's (``error_weight`` times as likely as a
  step where it agrees, the class's total unchanged: probability x w / (1 + (w - 1) e)
  for an error step, x 1 / (1 + (w - 1) e) otherwise, e the share of error steps so
  far in the class, capped at 1), the same mistakes, and a response time: the
  feedback decided at step t arrives at the first decision at least
  Gamma(``response_shape``, ``response_scale``) seconds later (Eq. 8's model of a
  person's delay), so a late correction lands on a later state. At most one value
  arrives per decision; what is still on its way when the episode ends is lost
  (counted in ``dropped``).
* ``stretches`` (our earlier teacher, kept as a named variant, never the default):
  queries answered in stretches, engaging with a new stretch of consecutive queried
  steps with probability ``query_response_probability`` and then answering each of
  its steps with probability ``query_feedback_rate``; redrawn after
  ``attention_span_steps`` if set. It starves agents that query on most steps of
  feedback (measured: 18-26% of steps instead of 30%), so it is not Sect. 4.1.1's.

``TeacherTally`` counts what a teacher gave (feedback, mistakes, arrivals, drops, and
of the feedback and mistakes those judging a state in the region), for the evidence
columns of the results tables. A teacher given a region says at every decision whether
its state lies in it (``last_in_region``), in either mode.
"""

from __future__ import annotations

import heapq
from dataclasses import dataclass, field

import numpy as np

from common.checks import require_fractions, require_in, require_int, require_optional_int, require_positive
from learner import Correction, Evaluation, Feedback, SettingsError
from session.teacher import TeachingView
from tasks import Oracle, StateRegion, Task

TEACHER_MODELS = ("paper", "error_driven", "stretches")
"""The simulated teachers (module docstring); 'paper' is the default."""
TEACHER_INCONSISTENCIES = ("uniform", "regional")
"""Where a teacher's mistakes fall (module docstring): everywhere alike, or more often in the task's region."""
QUERY_WINDOW_STEPS = 100
"""paper: the query share q is a running mean over about this many decisions (10 s at 10 Hz), across episode ends.

Long enough to average over blocks of queries (a cumulative per-episode mean lagged behind
them: 0.288 instead of 0.3 with queries in blocks of 20), short enough to follow a learner
whose query rate changes (a 400-step window gave one episode 0.13 instead of 0.3)."""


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
    """Probability that a piece of feedback is wrong (regional: outside the task's region)."""
    no_mistakes_in_aq: bool = False
    """No mistakes at steps where the agent queries for aleatoric uncertainty."""
    model: str = "paper"
    """How feedback is spread over the steps: 'paper', 'error_driven' or 'stretches' (module docstring)."""
    error_weight: float = 4.0
    """error_driven: how many times likelier feedback is at a step where the agent's action is wrong."""
    response_shape: float = 2.0
    """error_driven: Gamma shape of the response time (Eq. 8's Gamma(2, 0.28 s))."""
    response_scale: float = 0.28
    """error_driven: Gamma scale of the response time in seconds."""
    query_response_probability: float = 0.7
    """stretches: probability of engaging with a new stretch of queries."""
    query_feedback_rate: float = 0.5
    """stretches: per-step feedback probability while engaged with a stretch of queries."""
    rate_multiplier: float = 1.0
    """Scales feedback_rate (CEILing 3x uses 3)."""
    attention_span_steps: int | None = None
    """stretches: redraw the engagement after this many queried steps of one stretch (None: once per stretch)."""
    inconsistency: str = "uniform"
    """Where mistakes fall: 'uniform' (mistake_rate everywhere, the paper's) or 'regional' (module docstring)."""
    region_mistake_rate: float = 0.4
    """regional: probability that feedback judging a state in the task's inconsistency region is wrong."""

    def __post_init__(self) -> None:
        if self.model not in TEACHER_MODELS:
            raise SettingsError(f"teacher model must be one of {', '.join(TEACHER_MODELS)}, got {self.model!r}")
        if self.inconsistency not in TEACHER_INCONSISTENCIES:
            raise SettingsError(
                f"teacher inconsistency must be one of {', '.join(TEACHER_INCONSISTENCIES)}, got {self.inconsistency!r}"
            )
        fractions = ("feedback_rate", "correction_share", "mistake_rate", "region_mistake_rate")
        fractions += ("query_response_probability", "query_feedback_rate")
        require_fractions(self, fractions, prefix="teacher ", error=SettingsError)
        require_positive(self.rate_multiplier, "teacher rate_multiplier", error=SettingsError)
        require_in(self.error_weight, "teacher error_weight", 1.0, error=SettingsError)
        require_positive(self.response_shape, "teacher response_shape", error=SettingsError)
        require_positive(self.response_scale, "teacher response_scale", error=SettingsError)
        require_int(self.feedback_episodes, "teacher feedback_episodes", error=SettingsError)
        require_optional_int(self.attention_span_steps, "teacher attention_span_steps", minimum=1, error=SettingsError)

    @property
    def effective_rate(self) -> float:
        """The feedback rate after the multiplier, capped at 1."""
        return min(1.0, self.feedback_rate * self.rate_multiplier)

    @property
    def regional(self) -> bool:
        """Whether the mistakes depend on the state (``inconsistency == 'regional'``)."""
        return self.inconsistency == "regional"

    @property
    def mistakes_in_words(self) -> str:
        """How often it errs, for the text of tables and figures ("wrong 40% of the time")."""
        if self.regional:
            return (
                f"wrong {100 * self.region_mistake_rate:.0f}% of the time in the task's inconsistency region "
                f"and {100 * self.mistake_rate:.0f}% elsewhere"
            )
        return f"wrong {100 * self.mistake_rate:.0f}% of the time"


def task_region(task: Task, config: TeacherConfig) -> StateRegion | None:
    """The region a simulated teacher of ``task`` is given: the task's ``inconsistency_region``.

    A regional teacher needs one: a ``SettingsError`` naming the task if it has none. A uniform
    teacher gets it too (None if the task has none), to say where each state lies (``last_in_region``).
    """
    region = task.inconsistency_region
    if config.regional and region is None:
        raise SettingsError(
            f"teacher inconsistency 'regional' needs the task's inconsistency_region, but task {task.name!r} has none; "
            "give the task a tasks.StateRegion or use inconsistency 'uniform'"
        )
    return region


@dataclass
class TeacherState:
    """Per-episode counters of the teacher."""

    episode: int = 0
    steps: int = 0
    feedback_given: int = 0
    queried_steps: int = 0
    unqueried_steps: int = 0
    query_feedback: int = 0
    error_steps: list[int] = field(default_factory=lambda: [0, 0])
    """error_driven: steps with a wrong agent action so far, [unqueried, queried]."""
    class_steps: list[int] = field(default_factory=lambda: [0, 0])
    """error_driven: steps so far, [unqueried, queried]."""
    engaged: bool = False
    querying: bool = False
    stretch_steps: int = 0
    """stretches: queried steps since the engagement decision was last drawn."""


@dataclass
class TeacherTally:
    """What a teacher has given over a run (for the evidence columns of the tables)."""

    decided: int = 0
    """Pieces of feedback decided (before any response delay)."""
    mistakes: int = 0
    """Of those, wrong on purpose (a wrong correction, a flipped evaluation)."""
    delivered: int = 0
    """Pieces that reached a decision."""
    dropped: int = 0
    """Pieces still on their way when an episode ended (error_driven only)."""
    decided_in_region: int = 0
    """Pieces decided whose judged state (s_t for a correction, s_{t-1} for an evaluation) lay in the region."""
    mistakes_in_region: int = 0
    """Of those, wrong on purpose."""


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
    agent_action: int | None = None
    """pi(s_t), the agent's own action at s_t (error_driven tilts its attention by it)."""
    in_region: bool = False
    """s_t lies in the task's inconsistency region (what a correction judges)."""
    previous_in_region: bool = False
    """s_{t-1} lay in the region (what an evaluation judges); False at the episode's first step."""


def budget_probability(rate: float, query_share: float, queried: bool) -> float:
    """paper: the chance of feedback at a step, for a budget of ``rate`` per step and a query share q.

    A queried step: min(1, r / q). An unqueried one: max(0, r - q) / (1 - q), what the queries leave of
    the budget spread over the unqueried steps. Either way q * p_queried + (1 - q) * p_unqueried = r.
    """
    if queried:
        return min(1.0, rate / query_share)
    return min(1.0, max(0.0, rate - query_share) / (1.0 - query_share))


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
    ``act(env, s_t)`` at every decision, and the agent's query and action at s_t from
    ``view.prediction``. With a ``region`` (the task's ``inconsistency_region``, see
    ``task_region``) it also asks whether s_t lies in it (``last_in_region``); a regional
    teacher (``TeacherConfig.inconsistency``) needs one.
    """

    def __init__(
        self,
        config: TeacherConfig,
        n_actions: int,
        rng: np.random.Generator | int,
        oracle: Oracle | None = None,
        region: StateRegion | None = None,
    ) -> None:
        if n_actions < 2:
            raise SettingsError(f"a teacher needs at least 2 actions, got {n_actions}")
        if config.regional and region is None:
            raise SettingsError(
                "teacher inconsistency 'regional' needs a region (the task's inconsistency_region), got None"
            )
        self.config = config
        self.region = region
        """Where the teacher asks whether each state lies (None: nowhere)."""
        self.last_in_region: bool | None = None
        """Whether s_t of the latest decision lies in the region (None without a region or before a decision)."""
        self._previous_in_region = False
        self.n_actions = n_actions
        self.rng = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
        self.oracle = oracle
        self.state = TeacherState()
        self.tally = TeacherTally()
        self.last_oracle_action: int | None = None
        """a_h of the latest decision (None before the first)."""
        self._previous_oracle_action: int | None = None
        self._decisions = 0
        self._query_share_estimate = 0.0
        self._on_the_way: list[tuple[float, int, Feedback]] = []
        """(arrival time, order, value), a heap: the earliest arrival first."""

    @classmethod
    def for_task(cls, config: TeacherConfig, task: Task, rng: np.random.Generator | int) -> SimulatedTeacher:
        """The teacher of a simulated run on ``task``: its actions, a new oracle and its region (``task_region``)."""
        return cls(config, task.n_actions, rng, oracle=task.make_oracle(), region=task_region(task, config))

    @property
    def active(self) -> bool:
        """Whether this episode still gets feedback."""
        return self.state.episode < self.config.feedback_episodes

    def end_episode(self) -> None:
        """Start the next episode's counters; feedback still on its way is lost."""
        self.tally.dropped += len(self._on_the_way)
        self._on_the_way.clear()
        self.state = TeacherState(episode=self.state.episode + 1)

    def feedback(self, view: TeachingView, now: float) -> tuple[Feedback, ...]:
        """The feedback for the decision at ``view`` (the ``Teacher`` call; needs an oracle)."""
        oracle = self.oracle
        if oracle is None:
            raise SettingsError("SimulatedTeacher.feedback needs an oracle; give one, or call respond()")
        if view.episode_step == 0:
            oracle.reset(view.env)
            self._previous_oracle_action = None
            self._previous_in_region = False
        else:
            oracle.observe(view.previous_action)
        oracle_action = oracle.act(view.env, view.observation)
        in_region = None if self.region is None else self.region.contains(view.env, view.observation)
        self.last_in_region = in_region
        prediction = view.prediction
        query = prediction.query
        seen = TeacherObservation(
            oracle_action,
            query.query,
            query.aleatoric,
            self._previous_oracle_action,
            view.previous_action,
            prediction.policy_action,
            bool(in_region),
            self._previous_in_region,
        )
        self._previous_oracle_action = oracle_action
        self._previous_in_region = bool(in_region)
        return self.respond(seen, now)

    def respond(self, seen: TeacherObservation, now: float = 0.0) -> tuple[Feedback, ...]:
        """The feedback for this step (empty when silent); ``now`` matters for the response delay only."""
        self.last_oracle_action = seen.oracle_action
        model = self.config.model
        give = self._stretches(seen) if model == "stretches" else self._budget(seen)
        decided = self._one_feedback(seen) if give else None
        if model != "error_driven":
            if decided is not None:
                self.tally.delivered += 1
            return () if decided is None else (decided,)
        if decided is not None:
            delay = float(self.rng.gamma(self.config.response_shape, self.config.response_scale))
            heapq.heappush(self._on_the_way, (now + delay, self.tally.decided, decided))
        if self._on_the_way and self._on_the_way[0][0] <= now:
            self.tally.delivered += 1
            return (heapq.heappop(self._on_the_way)[2],)
        return ()

    # ------------------------------------------------------------------ when to give feedback
    def _budget(self, seen: TeacherObservation) -> bool:
        """The paper's budget (and error_driven's tilt of it): whether to give feedback at this step."""
        c, s, rng = self.config, self.state, self.rng
        s.steps += 1
        if seen.query:
            s.queried_steps += 1
        else:
            s.unqueried_steps += 1
        if not self.active:
            return False
        rate, q = c.effective_rate, self._query_share(seen.query)
        probability = budget_probability(rate, q, seen.query)
        if c.model == "error_driven" and seen.agent_action is not None:
            probability = min(1.0, probability * self._error_tilt(seen))
        give = bool(rng.random() < probability)
        s.query_feedback += give and seen.query
        return give

    def _query_share(self, query: bool) -> float:
        """q: the share of the recent steps that the agent queried (a running mean over QUERY_WINDOW_STEPS)."""
        self._decisions += 1
        self._query_share_estimate += (float(query) - self._query_share_estimate) / min(self._decisions, QUERY_WINDOW_STEPS)
        return self._query_share_estimate

    def _error_tilt(self, seen: TeacherObservation) -> float:
        """w / (1 + (w - 1) e) at an error step, 1 / (1 + (w - 1) e) otherwise (e: error share of the class)."""
        s, w = self.state, self.config.error_weight
        group = int(seen.query)
        wrong = seen.agent_action != seen.oracle_action
        s.class_steps[group] += 1
        s.error_steps[group] += wrong
        share = s.error_steps[group] / s.class_steps[group]
        return (w if wrong else 1.0) / (1.0 + (w - 1.0) * share)

    def _stretches(self, seen: TeacherObservation) -> bool:
        """Our earlier teacher: queries answered in stretches, compensated by a running budget."""
        c, s, rng = self.config, self.state, self.rng
        s.steps += 1
        target = c.effective_rate * s.steps  # feedback due over the episode's steps so far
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
        s.unqueried_steps += not seen.query
        s.query_feedback += give and seen.query
        s.engaged, s.querying, s.stretch_steps = engaged and seen.query, seen.query, stretch_steps
        return give

    # ------------------------------------------------------------------ what feedback
    def _one_feedback(self, seen: TeacherObservation) -> Feedback | None:
        c, rng = self.config, self.rng
        mistake_draw = rng.random()  # drawn before the kind, as ever: the same seed gives the same feedback
        correct = bool(rng.random() < c.correction_share)
        if not correct and seen.previous_action is None:
            return None  # nothing to evaluate at an episode's first step
        judged_in_region = seen.in_region if correct else seen.previous_in_region
        mistaken = bool(mistake_draw < self._mistake_probability(seen, judged_in_region))
        self.state.feedback_given += 1
        self.tally.decided += 1
        self.tally.mistakes += mistaken
        self.tally.decided_in_region += judged_in_region
        self.tally.mistakes_in_region += judged_in_region and mistaken
        if correct:
            action = wrong_correction(seen.oracle_action, self.n_actions, rng) if mistaken else seen.oracle_action
            return Correction(action)
        h = evaluation_label(seen.previous_oracle_action, seen.previous_action)
        return Evaluation(-h if mistaken else h)

    def _mistake_probability(self, seen: TeacherObservation, judged_in_region: bool) -> float:
        """The chance that this piece is wrong: 0 at an aleatoric query with "no mistakes in AQ", else the
        region's rate (regional, the judged state in the region) or ``mistake_rate``."""
        c = self.config
        if c.no_mistakes_in_aq and seen.query_aleatoric:
            return 0.0
        return c.region_mistake_rate if c.regional and judged_in_region else c.mistake_rate
