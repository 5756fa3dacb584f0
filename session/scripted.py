"""The scripted participant's teaching rules: what a simulated person gives at one look at the game.

The headless study runs (``icreate study --script``) are driven by a scripted
participant that presses keys through the app's real input layer
(``app.scripted``). What it decides to press at a look is this ``Teacher``; the
app turns each value into the key a person would tap. At each look:

- on hold, it waits until its hold time is over, then presses hold again;
- with ``hold_probability`` it puts the interaction on hold for 2-5 s, with
  ``unsure_probability`` it says "I don't know";
- otherwise it gives feedback with ``feedback_probability`` (``query_feedback_probability``
  while the smiley is shown): with ``correction_share`` (always at an episode's
  first step) a correction with its oracle's action, else a reward or punishment of
  the last action by whether it matches the oracle's; with ``mistake_rate`` the
  correction is another action that has a key, or the evaluation is flipped.

Unlike ``session.simulated.SimulatedTeacher`` it sees only what a person sees: the
game and the smiley of the previous decision, never the agent's assessment of s_t.
All draws come from the one generator it is given (the script's), in a fixed order.
"""

from __future__ import annotations

from collections.abc import Hashable, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from learner import HOLD_OFF, HOLD_ON, PUNISHMENT, REWARD, UNSURE, Correction, Feedback
from session.oracle import EpisodeOracle
from session.teacher import TeachingView
from tasks import Oracle


class ScriptedTeachingSettings(Protocol):
    """The chances the rules use (``TappingSettings`` and the app's ``ScriptSettings`` have them)."""

    mistake_rate: float
    feedback_probability: float
    query_feedback_probability: float
    correction_share: float
    hold_probability: float
    unsure_probability: float


@dataclass(frozen=True)
class TappingSettings:
    """The tapping participant's chances and reaction times, the defaults of the app's scripted participant.

    A look at the game comes a reaction time after the one before: ``minimum_reaction_s`` plus
    Gamma(``reaction_shape``, ``reaction_scale``) seconds (TAMER's Gamma(2, 0.28) s model).
    """

    mistake_rate: float = 0.2
    """Share of the feedback that is wrong (a wrong correction, or a flipped evaluation)."""
    feedback_probability: float = 0.4
    """Chance of giving feedback at a look at the game when the agent does not ask."""
    query_feedback_probability: float = 0.6
    """Chance of giving feedback at a look at the game while the smiley is shown."""
    correction_share: float = 0.6
    """Share of corrections (the rest are rewards and punishments)."""
    hold_probability: float = 0.02
    """Chance per look of putting the interaction on hold for a few seconds."""
    unsure_probability: float = 0.03
    """Chance per look of pressing "I don't know"."""
    reaction_shape: float = 2.0
    """Gamma shape of the reaction time."""
    reaction_scale: float = 0.28
    """Gamma scale of the reaction time in seconds."""
    minimum_reaction_s: float = 0.25
    """No person reacts faster than this."""


class ScriptedTeacher:
    """The scripted participant's feedback at one look (a ``Teacher``); its oracle is reset once per episode."""

    def __init__(
        self, settings: ScriptedTeachingSettings, oracle: Oracle, actions: Sequence[int], rng: np.random.Generator
    ) -> None:
        self.settings = settings
        self.oracle = oracle
        self.actions = tuple(actions)
        """The actions it can press a key for, in the key map's order (wrong corrections are drawn from them)."""
        self.rng = rng
        self._hold_until: float | None = None
        self._expert = EpisodeOracle(oracle)

    def expert_action(self, env: Any, observation: Any, episode: Hashable) -> int:
        """The oracle's action now; ``episode`` names the episode, so the oracle is reset when it changes."""
        return self._expert.action(env, observation, episode)

    def begin_session(self) -> None:
        """A new teaching screen: no hold carries over."""
        self._hold_until = None

    def end_episode(self) -> None:
        """Nothing per episode: the oracle is reset at the first look of the next one."""

    def feedback(self, view: TeachingView, now: float) -> tuple[Feedback, ...]:
        """What it presses at this look (empty: nothing)."""
        s, rng = self.settings, self.rng
        if self._hold_until is not None:
            if now < self._hold_until:
                return ()
            self._hold_until = None
            return (HOLD_OFF,)
        roll = rng.random()
        if roll < s.hold_probability:
            self._hold_until = now + float(rng.uniform(2.0, 5.0))
            return (HOLD_ON,)
        if roll < s.hold_probability + s.unsure_probability:
            return (UNSURE,)
        chance = s.query_feedback_probability if view.query_shown else s.feedback_probability
        if rng.random() >= chance:
            return ()
        expert = self._expert.look(view)
        mistaken = rng.random() < s.mistake_rate
        if rng.random() < s.correction_share or view.previous_action is None:
            action = expert
            if mistaken:
                others = [a for a in self.actions if a != expert]
                action = int(rng.choice(others)) if others else expert
            return (Correction(action),)
        good = view.previous_action == expert
        if mistaken:
            good = not good
        return (REWARD if good else PUNISHMENT,)
