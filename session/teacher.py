"""The teacher of a session: whoever gives the feedback, a person at the keyboard or a simulation.

Every teacher answers one call per decision, ``feedback(view, now)``, with the
feedback values for that decision (empty when silent), and hears ``end_episode()``
after each episode; the loop (``session.loop.TeachingSession``) never knows which
one it has. Behind the protocol:

- ``session.gate.FeedbackGate``: a person's key presses, handed out one per decision;
- ``session.simulated.SimulatedTeacher``: the oracle expert with mistakes of Sect. 4.1.1;
- ``session.scripted.ScriptedTeacher``: the scripted participant's rules of headless
  study runs (what it presses, the app turns into key events).

A ``TeachingView`` is what a teacher may look at when it decides: the environment
and its observation s_t, the step within the episode, the action executed at t-1,
the query window as shown (the smiley of the previous decision), and, for simulated
teachers only, the agent's own assessment of s_t (``prediction``: the query a
simulated teacher answers is the one the agent raises at s_t, Sect. 4.1.1).
"""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

from learner import Agent, Feedback, Prediction


class TeachingView:
    """What a teacher sees at one decision; ``prediction`` is computed on first use only."""

    __slots__ = (
        "env",
        "observation",
        "episode",
        "episode_step",
        "previous_action",
        "query_shown",
        "_agent",
        "_prediction",
    )

    def __init__(
        self,
        *,
        env: Any,
        observation: Any,
        episode: int,
        episode_step: int,
        previous_action: int | None,
        query_shown: bool,
        agent: Agent | None = None,
    ) -> None:
        self.env = env
        """The environment (oracles read its state: RAM, screen); never to be stepped by a teacher."""
        self.observation = observation
        """s_t, the observation the decision is taken at."""
        self.episode = episode
        """Episodes started in this session (1 during the first)."""
        self.episode_step = episode_step
        """t within the episode (0 at its first decision)."""
        self.previous_action = previous_action
        """a_{t-1}, the action executed at the previous decision, or None at t = 0."""
        self.query_shown = query_shown
        """The query window shows the smiley (the previous decision asked)."""
        self._agent = agent
        self._prediction: Prediction | None = None

    @property
    def prediction(self) -> Prediction:
        """The agent's action, uncertainties and query at s_t (``Agent.predict``)."""
        if self._prediction is None:
            if self._agent is None:
                raise RuntimeError("this view has no agent to predict with")
            self._prediction = self._agent.predict(self.observation)
        return self._prediction


@runtime_checkable
class Teacher(Protocol):
    """Gives the feedback of each decision."""

    def feedback(self, view: TeachingView, now: float) -> tuple[Feedback, ...]:
        """The feedback for the decision at session time ``now`` (empty: none)."""
        ...

    def end_episode(self) -> None:
        """The episode is over (per-episode counters start again)."""
        ...
