"""Waiting for the final evaluation of earlier sessions, with what is happening and how far it is.

The study lets a session's final evaluation run in the background while the
participant answers the questionnaires (``session.background``). If it is not
done when the next teaching session (or the end) comes, this page shows which
session's agent is being evaluated, the episode being played of the planned,
the decisions and the time so far, and a bar of the episodes played; it moves on
by itself when every evaluation is stored. With a stepped clock (no person
watching) it waits for them in place, so scripted runs stay deterministic.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import pygame

from app import theme
from app.scenes.base import Outcome, SceneContext
from app.scenes.breaks import clock_text
from app.scenes.pages import PageScene
from app.widgets.text import draw_line, draw_paragraph
from session.background import BackgroundEvaluation
from study_protocol import texts


def progress_line(evaluation: BackgroundEvaluation) -> str:
    """'Teaching session 2 of 5: episode 2 of 3, 1,234 decisions, 0:41'."""
    progress = evaluation.progress
    who = evaluation.label or texts.session_number(evaluation.session_id)
    return texts.evaluation_progress(who, progress.text, progress.decisions, clock_text(progress.seconds))


class EvaluationWaitScene(PageScene):
    """Shown until every ``BackgroundEvaluation`` given is stored."""

    name = "evaluation-wait"
    title = texts.EVALUATION_WAIT_TITLE

    def __init__(
        self,
        ctx: SceneContext,
        evaluations: Sequence[BackgroundEvaluation],
        *,
        blocking: bool = False,
        stop_requested: Callable[[], bool] = lambda: False,
    ) -> None:
        super().__init__(ctx)
        self.evaluations = tuple(evaluations)
        self.blocking = blocking
        self.stop_requested = stop_requested

    def button_specs(self) -> list[tuple[str, str, bool]]:
        return []

    def on_update(self, dt: float) -> None:
        for evaluation in self.evaluations:
            if self.blocking:
                evaluation.settle(leave_now=False, reason="", stop_requested=self.stop_requested)
            else:
                evaluation.poll()
        if all(e.settled for e in self.evaluations):
            self.finish(Outcome.DONE, waited_s=round(self.elapsed, 3))

    def draw_body(self, surface: pygame.Surface, rect: pygame.Rect) -> None:
        fonts = self.ctx.fonts
        y = draw_paragraph(surface, fonts, texts.EVALUATION_WAIT_TEXT, rect, theme.BODY)
        for evaluation in self.evaluations:
            if evaluation.settled:
                continue
            y += 36
            draw_line(surface, fonts, progress_line(evaluation), (rect.left, y), theme.SMALL, theme.MUTED)
            y += 36
            progress = evaluation.progress
            bar = pygame.Rect(rect.left, y, rect.width, 18)
            pygame.draw.rect(surface, theme.PANEL, bar, border_radius=9)
            filled = int(bar.width * progress.share)
            if filled > 0:
                pygame.draw.rect(surface, theme.ACCENT, (bar.left, bar.top, filled, bar.height), border_radius=9)
            pygame.draw.rect(surface, theme.PANEL_EDGE, bar, width=1, border_radius=9)
            y = bar.bottom
