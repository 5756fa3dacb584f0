"""The game a person sees: a task's environment for people, its latest observation and screen image.

``GameEnvironment`` builds the task's environment with ``for_people=True`` (no
sticky actions, the people's settings) and ``render_mode="rgb_array"``, seeded
once at its first reset. The image is rendered on demand and cached per
decision, so a time-scaled run with several decisions per frame renders once
per frame.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from typing import Any

import numpy as np

from tasks import Task, unfinished_episode_penalty


@contextlib.contextmanager
def display_kept() -> Iterator[None]:
    """Let an environment close without closing the app's window.

    Gymnasium's classic-control environments (CartPole...) call ``pygame.quit()``
    in ``close()`` once they have rendered; the app owns pygame, so those calls
    are made no-ops while the environment closes.
    """
    import pygame

    quit_all, quit_display = pygame.quit, pygame.display.quit
    pygame.quit = pygame.display.quit = lambda: None
    try:
        yield
    finally:
        pygame.quit, pygame.display.quit = quit_all, quit_display


class GameEnvironment:
    """One environment of ``task`` and what it currently shows."""

    def __init__(self, task: Task, seed: int) -> None:
        self.task = task
        self.seed = int(seed)
        self.env = task.make_env(seed=self.seed, render_mode="rgb_array", for_people=True)
        self.observation: Any = None
        """The observation the next decision is taken at (s_t)."""
        self.episodes = 0
        """Episodes started."""
        self.episode_steps = 0
        self.episode_return = 0.0
        self.version = 0
        """Increases whenever the state (and so the image) changes."""
        self._frame: np.ndarray | None = None
        self._frame_version = -1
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
        if truncated:  # e.g. Skiing's unpassed gates, as the game charges missed gates at the finish
            self.episode_return += unfinished_episode_penalty(terminated, info)
        self.version += 1
        return self.observation, float(reward), bool(terminated or truncated)

    def frame(self) -> np.ndarray:
        """The current screen image (H, W, 3) uint8."""
        if self._frame_version != self.version or self._frame is None:
            image = self.env.render()
            if image is None or np.asarray(image).ndim != 3:
                raise ValueError(
                    f"task {self.task.name!r}: expected render() to return an (H, W, 3) image, got {type(image).__name__}"
                )
            self._frame = np.ascontiguousarray(image, dtype=np.uint8)
            self._frame_version = self.version
        return self._frame

    def close(self) -> None:
        """Release the environment (idempotent)."""
        if not self.closed:
            with display_kept():
                self.env.close()
            self.closed = True
