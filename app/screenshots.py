"""Screenshots of the real app: the display surface saved as PNG when something new is on screen.

Each scene names what it shows (``Scene.screenshot_tags``: "teaching",
"teaching-query", "questionnaire-tlx-page1"...). A tag's picture is taken once,
after it has been on screen for ``after_frames`` consecutive frames (1: its first
frame), as ``<directory>/<tag>.png``.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

import pygame

from app.errors import AppError


class ScreenshotTaker:
    """Saves the first settled frame of each tag."""

    def __init__(self, directory: str | Path, after_frames: int = 1) -> None:
        if after_frames < 1:
            raise AppError(f"expected after_frames >= 1, got {after_frames}")
        self.directory = Path(directory)
        self.directory.mkdir(parents=True, exist_ok=True)
        self.after_frames = after_frames
        self.saved: dict[str, Path] = {}
        self._streak: dict[str, int] = {}

    def capture(self, surface: pygame.Surface, tags: Iterable[str]) -> None:
        """Count the tags on screen and save those that have just settled."""
        tags = set(tags)
        self._streak = {tag: self._streak.get(tag, 0) + 1 for tag in tags}
        for tag, frames in self._streak.items():
            if frames >= self.after_frames and tag not in self.saved:
                path = self.directory / f"{tag}.png"
                pygame.image.save(surface, str(path))
                self.saved[tag] = path
