"""A task's oracle expert as a scripted person consults it: at looks at a running game, not at every step.

The ``tasks.Oracle`` protocol asks for ``reset(env)`` after each ``env.reset()`` and
``act`` / ``observe`` around every step. A scripted participant only looks now and
then, so ``EpisodeOracle`` resets the oracle at the first look of each episode (the
episode is named by the caller) and tells it the action executed at the previous
decision after asking it (stateful experts, e.g. Pong's, follow the executed action).
Shared by the tapping rules (``session.scripted``) and the human-like participant
(``session.humanlike``).
"""

from __future__ import annotations

from collections.abc import Hashable
from typing import Any

from session.teacher import TeachingView
from tasks import Oracle


class EpisodeOracle:
    """An oracle reset once per episode and told the executed actions it is shown."""

    def __init__(self, oracle: Oracle) -> None:
        self.oracle = oracle
        self._episode: Hashable | None = None

    def action(self, env: Any, observation: Any, episode: Hashable) -> int:
        """The oracle's action now; ``episode`` names the episode, so the oracle is reset when it changes."""
        if episode != self._episode:
            self.oracle.reset(env)
            self._episode = episode
        return int(self.oracle.act(env, observation))

    def look(self, view: TeachingView) -> int:
        """The oracle's action at a look at ``view`` (then it is told a_{t-1}, if there was one)."""
        expert = self.action(view.env, view.observation, (id(view.env), view.episode))
        if view.previous_action is not None:
            self.oracle.observe(view.previous_action)
        return expert
