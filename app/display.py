"""Where the app's pictures go: SDL's dummy drivers for headless runs, and pygame started and stopped.

``use_dummy_drivers`` selects SDL's dummy video and audio drivers (no window, the
same code); it must run before pygame opens the display. ``pygame_started`` starts
the display and the fonts (and the joysticks, for the app's input) for as long as
its block runs, and quits pygame afterwards, whatever happens.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager

import pygame


def use_dummy_drivers() -> None:
    """Select SDL's dummy video and audio drivers (call before pygame opens the display)."""
    os.environ["SDL_VIDEODRIVER"] = "dummy"
    os.environ["SDL_AUDIODRIVER"] = "dummy"


@contextmanager
def pygame_started(*, headless: bool, joysticks: bool = False) -> Iterator[None]:
    """pygame's display and fonts (and joysticks) for the block; ``headless``: SDL's dummy drivers first."""
    if headless:
        use_dummy_drivers()
    pygame.display.init()
    pygame.font.init()
    if joysticks:
        pygame.joystick.init()
    try:
        yield
    finally:
        pygame.quit()
