"""The teaching screen: the agent plays and learns; the teacher corrects, rewards, punishes (Fig. 4).

The game is on the left, the dark query window on the right shows a smiley
whenever the condition's queries fire (PL never), with a discreet confirmation
of each feedback under it and the key legend below. The session
(``session.live.teaching.LiveSession``) starts when the participant presses
Start and runs for the planned minutes; then the final policy is evaluated off
screen while the screen says the session is complete, and Continue leads on.

In free play (``icreate play``) Escape asks whether to end the session.
"""

from __future__ import annotations

import pygame

from app import theme
from app.intents import (
    ActionPressed,
    Cancel,
    HoldToggled,
    InputContext,
    Intent,
    PunishPressed,
    RewardPressed,
    UnsurePressed,
    UnsureReleased,
)
from app.scenes.base import SceneContext
from app.scenes.breaks import clock_text
from app.scenes.game_layout import draw_banner, draw_card, draw_game, draw_header
from app.scenes.game_scene import GameScene
from app.widgets.button import Button, pair_under
from app.widgets.keycaps import action_rows, draw_legend, feedback_rows, key_label
from app.widgets.smiley import draw_smiley
from app.widgets.text import draw_line
from common.vocabulary import FeedbackKind
from session import Given, feedback_kind
from session.live.teaching import LiveSession, SessionState
from study_protocol import texts

_FEEDBACK_INTENTS = (ActionPressed, RewardPressed, PunishPressed, HoldToggled, UnsurePressed)


class TeachingScene(GameScene):
    """One teaching session on screen."""

    name = "teaching"
    context = InputContext.CONTROL

    def __init__(
        self,
        ctx: SceneContext,
        session: LiveSession,
        *,
        title: str,
        free_play: bool = False,
        feedback_flash_s: float = 0.7,
    ) -> None:
        super().__init__(ctx, session)
        self.session: LiveSession = session
        # self.view: 'intro', 'running', 'confirm_stop' or 'complete'
        self.title = title
        self.free_play = free_play
        self.feedback_flash_s = feedback_flash_s

    # ------------------------------------------------------------------ life cycle

    def suspend(self) -> None:
        """The keyboard goes elsewhere (pause, confirmation): forget held keys."""
        self.session.release_all()
        self.held_keys.clear()

    @property
    def training_active(self) -> bool:
        return self.session.training_active

    # ------------------------------------------------------------------ buttons
    def _card(self) -> pygame.Rect:
        return self.layout.card(660, 320)

    @property
    def phase_done(self) -> bool:
        """The session is finished and stored, whether or not Continue was pressed."""
        return self.session.state is SessionState.FINISHED

    def buttons(self) -> list[Button]:
        card = self._card()
        if self.view == "intro":
            return [self.layout.card_button("start", texts.START, card)]
        if self.view == "complete" and self.session.state is SessionState.FINISHED:
            return [self.layout.card_button("continue", texts.CONTINUE, card)]
        if self.view == "confirm_stop":
            left, right = pair_under(card, 230, 24)
            return [Button("keep", texts.KEEP_TEACHING, left), Button("stop", texts.END_SESSION, right, primary=True)]
        return []

    def on_button(self, key: str) -> None:
        if key == "keep":
            self.show_running()
        elif key == "stop":
            self.session.stop()
            self.show_running()
        else:
            super().on_button(key)

    # ------------------------------------------------------------------ intents
    def on_intent(self, intent: Intent) -> None:
        if self.view != "running":
            if self.view == "complete" and isinstance(intent, _FEEDBACK_INTENTS):
                self.session.ignore_press(type(intent).__name__, "session over")
            self.handle_buttons(intent)
            return
        session = self.session
        if self.handle_action(intent):
            return
        if isinstance(intent, RewardPressed):
            session.reward()
        elif isinstance(intent, PunishPressed):
            session.punish()
        elif isinstance(intent, HoldToggled):
            session.toggle_hold()
        elif isinstance(intent, UnsurePressed):
            session.press_unsure()
            self.held_keys.add(self.ctx.keys.unsure)  # lit while held, as the game keys are
        elif isinstance(intent, UnsureReleased):
            session.release_unsure()
            self.held_keys.discard(self.ctx.keys.unsure)
        elif isinstance(intent, Cancel) and self.free_play and not session.over:
            self.suspend()
            self.view = "confirm_stop"
            self.focus = "keep"

    # ------------------------------------------------------------------ time
    def on_update(self, dt: float) -> None:
        if self.view != "running":
            self.session.frames_paused()
            if self.view == "complete" and not self.session.over:
                self.session.advance(dt)  # the evaluation finishes behind the card
                if self.session.over:
                    self.focus = "continue"
            return
        self.session.advance(dt)
        self.session.count_frame()
        self._refresh_image()
        if self.session.state in (SessionState.EVALUATING, SessionState.FINISHED):
            self.view = "complete"
            self.focus = "continue" if self.session.over else None

    # ------------------------------------------------------------------ drawing
    def _right_header(self) -> str:
        remaining = self.session.remaining_s
        if remaining is None:
            return texts.free_play_clock(clock_text(self.session.time))
        return texts.time_left(clock_text(remaining))

    def on_draw(self, surface: pygame.Surface) -> None:
        fonts = self.ctx.fonts
        layout = self.layout
        session = self.session
        draw_header(surface, fonts, layout, self.title, self._right_header())
        game_rect = draw_game(surface, layout, self.image)
        window = layout.query_window
        pygame.draw.rect(surface, theme.QUERY_WINDOW, window)
        pygame.draw.rect(surface, theme.PANEL_EDGE, window, width=1)
        if self.view == "running" and session.query_visible:
            draw_smiley(surface, window.center, min(window.width, window.height) // 2 - 40)
        self._draw_confirmation(surface)
        task = session.plan.task
        corrections = [texts.correct_legend(n) for n in task.action_names]
        rows = action_rows(task.key_map, corrections) + feedback_rows(self.ctx.keys)
        draw_legend(
            surface,
            fonts,
            rows,
            (layout.column.left, layout.legend_top),
            row_height=38,
            key_size=32,
            active=self.lit_keys(),
        )
        if self.view == "running" and session.state is SessionState.BETWEEN_EPISODES:
            if session.waiting_for_update:
                waited = session.update_waits[-1] if session.update_waits else 0.0
                text = texts.agent_learning_waited(waited)
            else:
                text = texts.AGENT_LEARNING if session.training_active else texts.NEW_EPISODE
            draw_banner(surface, fonts, game_rect, text)
        if self.view == "intro":
            self._draw_card(surface, *texts.TEACHING_INTRO)
        elif self.view == "complete":
            self._draw_card(surface, texts.SESSION_COMPLETE_TITLE, self._complete_text())
        elif self.view == "confirm_stop":
            self._draw_card(surface, *texts.CONFIRM_END_SESSION)

    def _complete_text(self) -> str:
        """What the card says after the session: done, or what the agent is still doing and how far it is."""
        session = self.session
        if session.over:
            return texts.SESSION_OVER
        progress = session.evaluation_progress
        if progress is None:
            return texts.SESSION_FINISHING_UPDATE
        return texts.session_evaluating(progress.text, progress.decisions, clock_text(progress.seconds))

    def lit_keys(self) -> frozenset[str]:
        """Keys lit in the legend: those held (game keys, "I don't know") and the hold key while on hold."""
        lit = set(self.held_keys)
        if self.session.on_hold:
            lit.add(self.ctx.keys.hold)
        return frozenset(lit)

    def _draw_card(self, surface: pygame.Surface, title: str, body: str) -> None:
        card = self._card()
        draw_card(surface, self.ctx.fonts, card, title, body, None, focused=False, hovered=False)
        self.draw_buttons(surface)

    def _draw_confirmation(self, surface: pygame.Surface) -> None:
        rect = self.layout.confirmation
        session = self.session
        if session.on_hold:
            draw_line(
                surface,
                self.ctx.fonts,
                texts.ON_HOLD,
                (rect.right, rect.centery),
                theme.SMALL,
                theme.WARNING,
                bold=True,
                anchor="midright",
            )
        if session.last_given is None or self.view != "running":
            return
        when, given = session.last_given
        if session.time - when > self.feedback_flash_s:
            return
        text, colour = self._confirmation_text(given)
        pill = pygame.Rect(rect.left, rect.top + 4, self.ctx.fonts.width(text, theme.SMALL, bold=True) + 28, 32)
        pygame.draw.rect(surface, theme.PANEL, pill, border_radius=16)
        pygame.draw.rect(surface, colour, pill, width=2, border_radius=16)
        draw_line(surface, self.ctx.fonts, text, pill.center, theme.SMALL, colour, bold=True, anchor="center")

    def _confirmation_text(self, given: Given) -> tuple[str, tuple[int, int, int]]:
        kind, label = feedback_kind(given.feedback)
        if kind == FeedbackKind.CORRECTION:
            task = self.session.plan.task
            keys = [k for k, a in task.key_map.items() if a == label and not k.startswith("[")]
            key = key_label(keys[0]) if keys else None
            return texts.correction_flash(task.action_names[label], key), theme.ACCENT
        return {
            FeedbackKind.REWARD: (texts.FLASH_REWARD, theme.GOOD),
            FeedbackKind.PUNISHMENT: (texts.FLASH_PUNISHMENT, theme.BAD),
            FeedbackKind.HOLD: (texts.FLASH_HOLD_ON if label else texts.FLASH_HOLD_OFF, theme.WARNING),
            FeedbackKind.UNSURE: (texts.FLASH_UNSURE, theme.MUTED),
        }[kind]

    def screenshot_tags(self) -> tuple[str, ...]:
        if self.view == "running":
            return ("teaching", "teaching-query") if self.session.query_visible else ("teaching",)
        return (f"teaching-{self.view}",)
