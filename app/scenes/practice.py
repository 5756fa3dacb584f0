"""The practice screen: the participant plays the game themselves with the keyboard for a few minutes."""

from __future__ import annotations

import pygame

from app import theme
from app.intents import InputContext, Intent
from app.scenes.base import SceneContext
from app.scenes.breaks import clock_text
from app.scenes.game_layout import draw_banner, draw_card, draw_game, draw_header
from app.scenes.game_scene import GameScene
from app.widgets.button import Button
from app.widgets.keycaps import action_rows, draw_legend
from app.widgets.text import draw_line, draw_paragraph
from session.live.practice import PracticeSession, PracticeState
from study_protocol import texts
from study_protocol.texts import DEFAULT_TEMPLATES


class PracticeScene(GameScene):
    """Practice on screen."""

    name = "practice"
    context = InputContext.CONTROL

    def __init__(self, ctx: SceneContext, session: PracticeSession, instructions: str | None = None) -> None:
        super().__init__(ctx, session)
        self.session: PracticeSession = session
        minutes = texts.minutes(session.plan.minutes)
        self.instructions = instructions or DEFAULT_TEMPLATES["practice_instructions"].format(practice_minutes=minutes)
        """The practice instructions, filled in from the study (``study_protocol.texts``)."""
        # self.view: 'intro', 'running' or 'complete'

    def suspend(self) -> None:
        self.session.release_all()
        self.held_keys.clear()

    @property
    def phase_done(self) -> bool:
        """The session is finished and stored, whether or not Continue was pressed."""
        return self.session.state is PracticeState.FINISHED

    def buttons(self) -> list[Button]:
        card = self.layout.card(660, 300)
        if self.view == "intro":
            return [self.layout.card_button("start", texts.START, card)]
        if self.view == "complete":
            return [self.layout.card_button("continue", texts.CONTINUE, card)]
        return []

    def on_intent(self, intent: Intent) -> None:
        if self.view != "running":
            self.handle_buttons(intent)
            return
        self.handle_action(intent)

    def on_update(self, dt: float) -> None:
        if self.view != "running":
            return
        self.session.advance(dt)
        self._refresh_image()
        if self.session.over:
            self.view = "complete"
            self.focus = "continue"

    def on_draw(self, surface: pygame.Surface) -> None:
        fonts = self.ctx.fonts
        layout = self.layout
        draw_header(
            surface,
            fonts,
            layout,
            texts.PRACTICE_HEADER,
            texts.time_left(clock_text(self.session.remaining_s)),
        )
        game_rect = draw_game(surface, layout, self.image)
        column = layout.column
        task = self.session.plan.task
        draw_line(surface, fonts, texts.YOU_PLAY, column.topleft, theme.HEADING, theme.ACCENT, bold=True)
        y = draw_paragraph(
            surface,
            fonts,
            f"{task.description} {self.instructions}",
            pygame.Rect(column.left, column.top + 44, column.width, 220),
            theme.BODY,
        )
        draw_legend(
            surface,
            fonts,
            action_rows(task.key_map, task.action_names),
            (column.left, y + 16),
            active=frozenset(self.held_keys),
        )
        if self.view == "running" and self.session.state is PracticeState.BETWEEN_EPISODES:
            draw_banner(surface, fonts, game_rect, texts.NEW_EPISODE)
        if self.view in ("intro", "complete"):
            title, body = texts.PRACTICE_INTRO if self.view == "intro" else texts.PRACTICE_COMPLETE
            card = layout.card(660, 300)
            draw_card(surface, fonts, card, title, body, None, focused=False, hovered=False)
            self.draw_buttons(surface)

    def screenshot_tags(self) -> tuple[str, ...]:
        return ("practice",) if self.view == "running" else (f"practice-{self.view}",)
