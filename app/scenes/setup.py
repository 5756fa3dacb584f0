"""The experimenter's setup screen: the study at a glance, a new participant id, or a participant to resume.

The scene only shows what a ``ParticipantDirectory`` (implemented over the
store by ``app.study``) tells it: the suggested next id, whether a typed id is
usable and which condition order it would get, and every participant with their
status and next phase. Escape asks whether to quit the app (Keep going, or Quit).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import pygame

from app import theme
from app.intents import (
    Cancel,
    Confirm,
    Erase,
    FocusNext,
    InputContext,
    Intent,
    Navigate,
    PointerPressed,
    PointerReleased,
    TextTyped,
)
from app.scenes.base import ButtonScene, Outcome, SceneContext
from app.scenes.game_layout import draw_card
from app.widgets.button import Button, pair_under
from app.widgets.text import draw_line, fit
from app.widgets.text_field import TextField
from study_protocol import texts

MARGIN = 60


@dataclass(frozen=True)
class ParticipantLine:
    """One participant in the resume list."""

    participant_id: str
    status: str
    next_phase: str
    """The phase they continue at ("-" when finished or withdrawn)."""


class ParticipantDirectory(Protocol):
    """What the setup screen needs to know about the study's participants."""

    study_lines: tuple[str, ...]
    """Lines describing the study and the store."""

    def suggest_id(self) -> str:
        """A new participant id that is free."""
        ...

    def check_new(self, participant_id: str) -> tuple[bool, str]:
        """Whether ``participant_id`` can be created; the order it gets, or why not."""
        ...

    def participants(self) -> tuple[ParticipantLine, ...]:
        """Every human participant, in registration order."""
        ...


class SetupScene(ButtonScene):
    """Create or choose the participant."""

    name = "setup"
    context = InputContext.TEXT

    def __init__(self, ctx: SceneContext, directory: ParticipantDirectory) -> None:
        super().__init__(ctx)
        self.directory = directory
        self.text = directory.suggest_id()
        self.lines = directory.participants()
        self.selected: int | None = None
        self.focus = "field"
        width, _ = ctx.size
        half = (width - 3 * MARGIN) // 2
        self.left = pygame.Rect(MARGIN, 250, half, 400)
        self.right = pygame.Rect(2 * MARGIN + half, 250, half, 400)
        self.field = TextField(pygame.Rect(self.left.left + 24, self.left.top + 70, self.left.width - 48, 56))
        self.confirming_quit = False
        """Escape was pressed: the quit question is shown."""

    # ------------------------------------------------------------------ buttons and focus
    def _quit_card(self) -> pygame.Rect:
        card = pygame.Rect(0, 0, 620, 260)
        card.center = (self.ctx.size[0] // 2, self.ctx.size[1] // 2)
        return card

    def buttons(self) -> list[Button]:
        if self.confirming_quit:
            card = self._quit_card()
            stay, leave = pair_under(card, 230, 24)
            return [Button("stay", texts.KEEP_GOING, stay, primary=True), Button("quit", texts.QUIT, leave)]
        create = pygame.Rect(self.left.left + 24, self.left.bottom - 80, 260, 54)
        resume = pygame.Rect(self.right.left + 24, self.right.bottom - 80, 260, 54)
        return [
            Button("create", texts.CREATE_AND_CONTINUE, create, primary=True),
            Button("resume", texts.RESUME_SELECTED, resume),
        ]

    def button_enabled(self, key: str) -> bool:
        if key == "create":
            return self.directory.check_new(self.text)[0]
        if key == "resume":
            return self.selected is not None
        return True

    def on_button(self, key: str) -> None:
        if key == "quit":
            self.finish(Outcome.QUIT)
        elif key == "stay":
            self.confirming_quit, self.focus = False, "field"
        elif key == "create":
            self.finish(Outcome.DONE, mode="new", participant_id=self.text)
        elif key == "resume" and self.selected is not None:
            self.finish(Outcome.DONE, mode="resume", participant_id=self.lines[self.selected].participant_id)

    def row_rect(self, index: int) -> pygame.Rect:
        """The resume list's row ``index``."""
        return pygame.Rect(self.right.left + 24, self.right.top + 70 + index * 38, self.right.width - 48, 34)

    def visible_rows(self) -> int:
        """How many rows of the list fit."""
        return max(0, (self.right.height - 170) // 38)

    def _focus_order(self) -> list[str]:
        order = ["field", "create"]
        order += [f"row{i}" for i in range(min(len(self.lines), self.visible_rows()))]
        return order + ["resume"]

    def on_intent(self, intent: Intent) -> None:
        if isinstance(intent, Cancel):
            self.confirming_quit = not self.confirming_quit  # Escape asks; Escape again goes back
            self.focus = "stay" if self.confirming_quit else "field"
            return
        if self.confirming_quit:
            self.handle_buttons(intent)
            return
        if isinstance(intent, TextTyped) and self.focus == "field":
            self.text = self.field.typed(self.text, intent.text)
            return
        if isinstance(intent, Erase) and self.focus == "field":
            self.text = self.field.erased(self.text)
            return
        if isinstance(intent, PointerPressed | PointerReleased):
            if self.field.rect.collidepoint(intent.pos):
                self.focus = "field"
                return
            for index in range(min(len(self.lines), self.visible_rows())):
                if self.row_rect(index).collidepoint(intent.pos):
                    self.selected, self.focus = index, f"row{index}"
                    return
        if isinstance(intent, FocusNext | Navigate) and not (isinstance(intent, Navigate) and intent.dx):
            order = self._focus_order()
            backward = (isinstance(intent, FocusNext) and intent.backward) or (
                isinstance(intent, Navigate) and intent.dy < 0
            )
            index = order.index(self.focus) if self.focus in order else 0
            self.focus = order[(index + (-1 if backward else 1)) % len(order)]
            if self.focus.startswith("row"):
                self.selected = int(self.focus[3:])
            return
        if self.focus == "field" and isinstance(intent, Confirm):
            if self.button_enabled("create"):
                self.on_button("create")
            return
        self.handle_buttons(intent)

    # ------------------------------------------------------------------ drawing
    def on_draw(self, surface: pygame.Surface) -> None:
        fonts = self.ctx.fonts
        draw_line(surface, fonts, texts.SETUP_TITLE, (MARGIN, 40), theme.TITLE, bold=True)
        y = 100
        for line in self.directory.study_lines:
            draw_line(surface, fonts, line, (MARGIN, y), theme.SMALL, theme.MUTED)
            y += 26
        for box, title in ((self.left, texts.NEW_PARTICIPANT), (self.right, texts.RESUME_PARTICIPANT)):
            pygame.draw.rect(surface, theme.PANEL, box, border_radius=14)
            pygame.draw.rect(surface, theme.PANEL_EDGE, box, width=1, border_radius=14)
            draw_line(surface, fonts, title, (box.left + 24, box.top + 22), theme.HEADING, theme.ACCENT, bold=True)
        placeholder = texts.PARTICIPANT_ID_PLACEHOLDER
        self.field.draw(surface, fonts, self.text, focused=self.focus == "field", placeholder=placeholder)
        ok, message = self.directory.check_new(self.text)
        colour = theme.MUTED if ok else theme.WARNING
        for index, part in enumerate(message.split("\n")):
            draw_line(
                surface,
                fonts,
                part,
                (self.left.left + 24, self.field.rect.bottom + 20 + index * 26),
                theme.SMALL,
                colour,
            )
        if not self.lines:
            draw_line(
                surface,
                fonts,
                texts.NO_PARTICIPANT_YET,
                (self.right.left + 24, self.right.top + 80),
                theme.BODY,
                theme.MUTED,
            )
        for index, line in enumerate(self.lines[: self.visible_rows()]):
            rect = self.row_rect(index)
            if index == self.selected:
                pygame.draw.rect(surface, theme.ACCENT_DARK, rect, border_radius=6)
            if self.focus == f"row{index}":
                pygame.draw.rect(surface, theme.FOCUS, rect, width=2, border_radius=6)
            draw_line(
                surface,
                fonts,
                line.participant_id,
                (rect.left + 10, rect.centery),
                theme.BODY,
                bold=True,
                anchor="midleft",
            )
            detail = fit(fonts, texts.participant_row(line.status, line.next_phase), theme.SMALL, rect.width - 130)
            draw_line(
                surface, fonts, detail, (rect.left + 120, rect.centery), theme.SMALL, theme.MUTED, anchor="midleft"
            )
        hidden = len(self.lines) - self.visible_rows()
        if hidden > 0:
            draw_line(
                surface,
                fonts,
                texts.more_participants(hidden),
                (self.right.left + 24, self.row_rect(self.visible_rows()).top + 4),
                theme.SMALL,
                theme.MUTED,
            )
        if self.confirming_quit:  # over the dimmed screen, with its own two buttons
            title, body = texts.QUIT_CARD
            draw_card(surface, fonts, self._quit_card(), title, body, None, focused=False, hovered=False)
        self.draw_buttons(surface)
