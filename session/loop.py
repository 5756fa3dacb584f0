"""The one teaching loop: decide -> feedback -> step -> record -> episode end -> update (Algorithm 3).

``TeachingSession`` holds an agent, a teacher (a person's feedback gate, the
simulated oracle teacher or the scripted participant: ``session.teacher``), a
recorder (``session.recorders``) and the environment. One ``decide(now)`` is one
time step (docs/architecture.md, "The one loop"):

1. the teacher sees the state (``TeachingView``) and gives the step's feedback;
2. ``agent.step(s_t, feedback, now)`` runs one pass of Algorithm 3;
3. the environment executes ``result.action``;
4. the recorder keeps the step; the session counts it.

At an episode's end ``close_episode`` records the episode and ``update`` runs the
agent's episodic update (lines 36-37; in the background for the app) and tells the
teacher. The app drives these calls from its frame loop at the decision rate
(``session.live.teaching``); the simulated runs call ``run_episode`` with a simulated
clock and ``evaluate`` for the final greedy episodes (``experiments.run``). Neither
has a step loop of its own.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

from common.vocabulary import FeedbackKind
from learner import Agent, EpisodeSummary, Feedback, StepResult
from session.clock import TIME_TOLERANCE_S, SimulatedClock
from session.environment import EpisodeEnvironment
from session.evaluation import EvaluationEpisode, evaluate_policy
from session.gate import feedback_kind
from session.recorders import Recorder
from session.teacher import Teacher, TeachingView

_COUNTED = {
    FeedbackKind.CORRECTION: "corrections",
    FeedbackKind.REWARD: "rewards",
    FeedbackKind.PUNISHMENT: "punishments",
    FeedbackKind.HOLD: "holds",
    FeedbackKind.UNSURE: "unsure",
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

    def count(self, feedback: Sequence[Feedback], result: StepResult) -> None:
        """Add one decision."""
        self.decisions += 1
        for value in feedback:
            attribute = _COUNTED[feedback_kind(value)[0]]
            setattr(self, attribute, getattr(self, attribute) + 1)
        self.passive_rewards += result.passive_reward
        self.queries += result.query
        self.queries_epistemic += result.query_epistemic
        self.queries_aleatoric += result.query_aleatoric

    def as_dict(self) -> dict[str, int]:
        """Name -> count, in the order above."""
        return {name: getattr(self, name) for name in self.__dataclass_fields__}


class TeachingSession:
    """An agent taught by a teacher on an environment, its records kept by a recorder."""

    def __init__(self, agent: Agent, teacher: Teacher, recorder: Recorder, environment: EpisodeEnvironment) -> None:
        self.agent = agent
        self.teacher = teacher
        self.recorder = recorder
        self.environment = environment
        self.counts = SessionCounts()
        self.last_result: StepResult | None = None
        """The latest decision's result (None at an episode's start): its query is the smiley shown."""
        self.last_feedback: tuple[Feedback, ...] = ()
        """The feedback the latest decision took."""
        self.previous_action: int | None = None
        self.returns: list[float] = []
        """Returns of the finished teaching episodes (with a truncation penalty)."""
        self.summaries: list[EpisodeSummary] = []
        """The agent's own summaries of the episodes it ended."""
        self.episode_open = False
        """The agent has steps of an episode it has not ended yet."""
        self.last_update_time = 0.0
        """Clock time of the latest update started by ``run_episode`` (the session's start counts as one)."""
        self.in_episode_updates = 0
        """Updates ``run_episode`` ran within episodes (``update_interval_s``)."""

    # ------------------------------------------------------------------ one step
    def begin_episode(self) -> None:
        """Reset the environment for the next episode."""
        self.environment.reset()
        self.previous_action = None
        self.last_result = None

    def view(self) -> TeachingView:
        """What the teacher sees now."""
        environment = self.environment
        return TeachingView(
            env=environment.env,
            observation=environment.observation,
            episode=environment.episodes,
            episode_step=environment.episode_steps,
            previous_action=self.previous_action,
            query_shown=self.last_result is not None and self.last_result.query,
            agent=self.agent,
        )

    def decide(self, now: float) -> bool:
        """One time step at session time ``now``; whether the episode is over."""
        view = self.view()
        feedback = tuple(self.teacher.feedback(view, now))
        result = self.agent.step(view.observation, feedback, now)
        self.episode_open = True
        _, reward, done = self.environment.step(result.action)
        self.recorder.step(
            now=now,
            observation=view.observation,
            executed_action=result.action,
            env_reward=reward,
            feedback=feedback,
            result=result,
        )
        self.counts.count(feedback, result)
        self.previous_action = result.action
        self.last_result = result
        self.last_feedback = feedback
        return done

    # ------------------------------------------------------------------ episode ends
    def close_episode(
        self, *, now: float | None = None, summary: EpisodeSummary | None = None, keep_return: bool = True
    ) -> None:
        """Record the episode under way (nothing if it has no step); its return joins ``returns``."""
        environment = self.environment
        if keep_return and environment.episode_steps:
            self.returns.append(environment.episode_return)
        self.recorder.end_episode(
            self.agent.thresholds, summary=summary, now=now, episode_return=environment.episode_return
        )

    def update(self, *, background: bool = False) -> EpisodeSummary | None:
        """Algorithm 3 lines 36-37 for the episode the agent has open (None if none); the teacher is told."""
        if not self.episode_open:
            return None
        summary = self.agent.end_episode(background=background)
        self.teacher.end_episode()
        self.summaries.append(summary)
        self.episode_open = False
        return summary

    # ------------------------------------------------------------------ synchronous runs
    def run_episode(
        self,
        clock: SimulatedClock,
        *,
        update_interval_s: float | None = None,
        until: float | None = None,
    ) -> EpisodeSummary | None:
        """One teaching episode on ``clock``, its update, then its record.

        ``update_interval_s``: also run the agent's bounded update within the episode once that much clock
        time has passed since the last update started (at an episode's end or within one), as the live
        study does (``session.live.teaching``), waited for in place. ``until``: the episode is cut when the clock
        reaches this time (a study session's end); its update still runs, as the study's last one does.
        """
        self.begin_episode()
        done = False
        while not done and (until is None or clock.time < until):
            done = self.decide(clock.time)
            clock.tick()
            waited = clock.time - self.last_update_time
            due = not done and update_interval_s is not None and waited >= update_interval_s - TIME_TOLERANCE_S
            if due and self.agent.update():  # False while D is empty: tried again at the next decision, as live
                self.in_episode_updates += 1
                self.last_update_time = clock.time
        summary = self.update()
        if summary is not None and summary.update_started:
            self.last_update_time = clock.time
        self.close_episode(now=clock.time, summary=summary)
        return summary

    def evaluate(
        self,
        episodes: int,
        max_steps: int,
        *,
        tick: Callable[[], None] | None = None,
        now: Callable[[], float] | None = None,
    ) -> tuple[EvaluationEpisode, ...]:
        """The final policy's greedy episodes on the session's environment (``evaluate_policy``), recorded."""

        def record(episode: EvaluationEpisode) -> None:
            self.recorder.evaluation_episode(episode, now=None if now is None else now())

        return evaluate_policy(self.agent, self.environment.env, episodes, max_steps, tick=tick, on_episode=record)
