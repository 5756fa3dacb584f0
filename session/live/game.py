"""The game a person sees: a task's environment for people, its latest observation and screen image.

``GameEnvironment`` is the session's ``EpisodeEnvironment`` built with
``for_people=True`` (no sticky actions, the people's settings) and
``render_mode="rgb_array"``, seeded once at its first reset. The image is rendered
on demand and cached per decision, so a time-scaled run with several decisions per
frame renders once per frame.
"""

from __future__ import annotations

import contextlib
import sys
from collections.abc import Iterator

import numpy as np

from session import EpisodeEnvironment
from tasks import Task


@contextlib.contextmanager
def display_kept() -> Iterator[None]:
    """Let an environment close without closing the app's window.

    Gymnasium's classic-control environments (CartPole...) call ``pygame.quit()``
    in ``close()`` once they have rendered; the app owns pygame, so those calls
    are made no-ops while the environment closes. The session never imports pygame
    itself: when nothing has loaded it (no window, no rendering with it) there is
    nothing to keep.
    """
    pygame = sys.modules.get("pygame")
    if pygame is None:
        yield
        return
    quit_all, quit_display = pygame.quit, pygame.display.quit
    pygame.quit = pygame.display.quit = lambda: None
    try:
        yield
    finally:
        pygame.quit, pygame.display.quit = quit_all, quit_display


class GameEnvironment(EpisodeEnvironment):
    """The environment a person sees: the task's environment for people, rendered as RGB images."""

    def __init__(self, task: Task, seed: int) -> None:
        super().__init__(task.make_env(seed=int(seed), render_mode="rgb_array", for_people=True))
        self.task = task
        self.seed = int(seed)
        self._frame: np.ndarray | None = None
        self._frame_version = -1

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

    def _close(self) -> None:
        with display_kept():
            self.env.close()
