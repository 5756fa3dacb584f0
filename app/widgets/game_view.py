"""The game's image in its frame: scaled to fit (integer factors when they fit, for crisp Atari pixels)."""

from __future__ import annotations

import numpy as np
import pygame


def fit_size(image_size: tuple[int, int], box: tuple[int, int]) -> tuple[int, int]:
    """Size of an image of ``image_size`` (w, h) scaled into ``box``: the largest integer factor, else a fraction."""
    w, h = image_size
    factor = min(box[0] / w, box[1] / h)
    if factor >= 1:
        factor = float(int(factor))
    return max(1, round(w * factor)), max(1, round(h * factor))


def image_surface(frame: np.ndarray, box: tuple[int, int]) -> pygame.Surface:
    """An (H, W, 3) uint8 image as a surface fitted into ``box``."""
    if frame.ndim != 3 or frame.shape[2] != 3:
        raise ValueError(f"expected an (H, W, 3) image, got shape {frame.shape}")
    surface = pygame.surfarray.make_surface(np.ascontiguousarray(frame.swapaxes(0, 1)))
    size = fit_size((frame.shape[1], frame.shape[0]), box)
    if size == surface.get_size():
        return surface
    integer = size[0] % frame.shape[1] == 0 and size[1] % frame.shape[0] == 0
    return pygame.transform.scale(surface, size) if integer else pygame.transform.smoothscale(surface, size)
