"""The environment of a teaching session: its latest observation, the episode's return and length.

``EpisodeEnvironment`` wraps a built gymnasium environment (seeded once at its first
reset, by the task). An episode cut by the task's step cap gets the
``info["truncation_penalty"]`` its environment reports (Skiing: 500 per unpassed
gate, as the game charges missed gates at the finish), so a truncated episode does
not look better than a finished one. ``version`` grows whenever the state changes,
so a screen can cache its image per decision.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym

from tasks import unfinished_episode_penalty


class EpisodeEnvironment:
    """One environment and what it currently shows."""

    def __init__(self, env: gym.Env) -> None:
        self.env = env
        self.observation: Any = None
        """The observation the next decision is taken at (s_t)."""
        self.episodes = 0
        """Episodes started."""
        self.episode_steps = 0
        self.episode_return = 0.0
        """Sum of the environment's rewards, with the truncation penalty once the episode is cut."""
        self.version = 0
        """Increases whenever the state (and so the image) changes."""
        self.closed = False

    def reset(self) -> Any:
        """Start an episode; its first observation."""
        self.observation, _ = self.env.reset()
        self.episodes += 1
        self.episode_steps = 0
        self.episode_return = 0.0
        self.version += 1
        return self.observation

    def step(self, action: int) -> tuple[Any, float, bool]:
        """Execute ``action``: the next observation, the reward, and whether the episode is over."""
        self.observation, reward, terminated, truncated, info = self.env.step(int(action))
        self.episode_steps += 1
        self.episode_return += float(reward)
        if truncated:  # e.g. Skiing's unpassed gates
            self.episode_return += unfinished_episode_penalty(terminated, info)
        self.version += 1
        return self.observation, float(reward), bool(terminated or truncated)

    def _close(self) -> None:
        self.env.close()

    def close(self) -> None:
        """Release the environment (idempotent)."""
        if not self.closed:
            self._close()
            self.closed = True
