"""Instructions: what the task is, how to play it in practice and how to teach, with the key legend.

The legend is built from the task's key map and the feedback bindings, so it
shows the keys that really work; a small smiley explains the query window.
"""

from __future__ import annotations

import pygame

from app import theme
from app.scenes.base import Outcome, SceneContext
from app.scenes.pages import PageScene
from app.widgets.keycaps import action_rows, draw_legend, feedback_rows, key_label
from app.widgets.smiley import draw_smiley
from app.widgets.text import draw_line, draw_paragraph, paragraph_height
from study_protocol import texts
from study_protocol.texts import DEFAULT_TEMPLATES
from tasks import Task


class InstructionsScene(PageScene):
    """The task, the practice keys and the teaching keys."""

    name = "instructions"
    title = texts.INSTRUCTIONS_TITLE

    def __init__(self, ctx: SceneContext, task: Task, teaching: str | None = None) -> None:
        super().__init__(ctx)
        self.task = task
        keys = {f"{role}_key": key_label(name) for role, name in ctx.keys.feedback_keys().items()}
        self.teaching = teaching or DEFAULT_TEMPLATES["teaching_instructions"].format(**keys)
        """The teaching instructions, filled in from the study (``study_protocol.texts``)."""

    def on_button(self, key: str) -> None:
        self.finish(Outcome.DONE)

    def draw_body(self, surface: pygame.Surface, rect: pygame.Rect) -> None:
        fonts = self.ctx.fonts
        intro = f"{self.task.description} {self.task.instructions}"
        y = draw_paragraph(surface, fonts, intro, rect, theme.BODY)
        y += 10
        column = (rect.width - 40) // 2
        left = pygame.Rect(rect.left, y, column, rect.bottom - y)
        right = pygame.Rect(rect.left + column + 40, y, column, rect.bottom - y)
        draw_line(
            surface,
            fonts,
            texts.GAME_KEYS_HEADING,
            left.topleft,
            theme.BODY,
            theme.ACCENT,
            bold=True,
        )
        draw_legend(
            surface,
            fonts,
            action_rows(self.task.key_map, self.task.action_names),
            (left.left, left.top + 38),
            row_height=42,
        )
        draw_line(surface, fonts, texts.TEACHING_HEADING, right.topleft, theme.BODY, theme.ACCENT, bold=True)
        text_rect = pygame.Rect(right.left, right.top + 36, right.width, 200)
        draw_paragraph(surface, fonts, self.teaching, text_rect, theme.SMALL)
        legend_top = text_rect.top + paragraph_height(fonts, self.teaching, right.width, theme.SMALL) + 8
        bottom = draw_legend(surface, fonts, feedback_rows(self.ctx.keys), (right.left, legend_top), row_height=40)
        draw_smiley(surface, (right.left + 17, bottom + 14), 16)
        draw_line(
            surface,
            fonts,
            texts.SMILEY_LEGEND,
            (right.left + 48, bottom + 14),
            theme.SMALL,
            anchor="midleft",
        )
