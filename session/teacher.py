"""The teacher of a session: whoever gives the feedback, a person at the keyboard or a simulation.

Every teacher answers one call per decision, ``feedback(view, now)``, with the
feedback values for that decision (empty when silent), and hears ``end_episode()``
after each episode; the loop (``session.loop.TeachingSession``) never knows which
one it has. Behind the protocol:

- ``session.gate.FeedbackGate``: a person's key presses, handed out one per decision;
- ``session.simulated.SimulatedTeacher``: the oracle expert with mistakes of Sect. 4.1.1;
- ``session.scripted.ScriptedTeacher``: the scripted participant's rules of headless
  study runs (what it presses, the app turns into key events).

``session.humanlike.HumanLikeParticipant`` is no ``Teacher``: like a person it
presses and releases keys (for a gate) at its own times, not once per decision.

A ``TeachingView`` is what a teacher may look at when it decides: the environment
and its observation s_t, the step within the episode, the action executed at t-1,
the query window as shown (the smiley of the previous decision), and, for simulated
teachers only, the agent's own assessment of s_t (``prediction``: the query a
simulated teacher answers is the one the agent raises at s_t, Sect. 4.1.1).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

from learner import Agent, Feedback, Prediction


@dataclass(slots=True)
class TeachingView:
    """What a teacher sees at one decision; ``prediction`` is computed on first use only."""

    env: Any
    """The environment (oracles read its state: RAM, screen); never to be stepped by a teacher."""
    observation: Any
    """s_t, the observation the decision is taken at."""
    episode: int
    """Episodes started in this session (1 during the first)."""
    episode_step: int
    """t within the episode (0 at its first decision)."""
    previous_action: int | None
    """a_{t-1}, the action executed at the previous decision, or None at t = 0."""
    query_shown: bool
    """The query window shows the smiley (the previous decision asked)."""
    agent: Agent | None = field(default=None, repr=False)
    """The agent being taught, for ``prediction`` (simulated teachers only)."""
    _prediction: Prediction | None = field(default=None, repr=False)

    @property
    def prediction(self) -> Prediction:
        """The agent's action, uncertainties and query at s_t (``Agent.predict``)."""
        if self._prediction is None:
            if self.agent is None:
                raise RuntimeError("this view has no agent to predict with")
            self._prediction = self.agent.predict(self.observation)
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
