"""A break between two conditions: a suggested length with a countdown; the participant continues when ready."""

from __future__ import annotations

import pygame

from app import theme
from app.scenes.base import Outcome, SceneContext
from app.scenes.pages import PageScene
from app.widgets.text import draw_line, draw_paragraph
from study_protocol import texts


def clock_text(seconds: float) -> str:
    """``m:ss`` of a number of seconds (rounded up, so 0:00 only at the end)."""
    whole = max(0, int(-(-seconds // 1)))
    return f"{whole // 60}:{whole % 60:02d}"


class BreakScene(PageScene):
    """The break after condition ``position``."""

    name = "break"
    title = texts.BREAK_TITLE

    def __init__(self, ctx: SceneContext, minutes: float, position: int, total: int) -> None:
        super().__init__(ctx)
        self.minutes = minutes
        self.position = position
        self.total = total

    @property
    def remaining_s(self) -> float:
        """Seconds left of the suggested break."""
        return max(0.0, 60.0 * self.minutes - self.elapsed)

    def on_button(self, key: str) -> None:
        self.finish(Outcome.DONE, break_seconds=round(self.elapsed, 3))

    def draw_body(self, surface: pygame.Surface, rect: pygame.Rect) -> None:
        text = texts.break_text(self.position, self.total)
        y = draw_paragraph(surface, self.ctx.fonts, text, rect, theme.BODY)
        label = clock_text(self.remaining_s) if self.remaining_s > 0 else texts.BREAK_OVER
        draw_line(
            surface,
            self.ctx.fonts,
            label,
            (rect.centerx, y + 60),
            theme.TITLE,
            theme.ACCENT,
            bold=True,
            anchor="midtop",
        )
