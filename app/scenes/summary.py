"""Before the participant takes the seat: their condition order and where they start or continue.

For a new participant the order is the one the allocation table gives the next
participant index (they are registered when the experimenter presses Begin);
for a returning one the screen says how many phases are done and which phase
is next, restarted from its beginning if it had been started.
"""

from __future__ import annotations

from dataclasses import dataclass

import pygame

from app import theme
from app.scenes.base import Outcome, SceneContext
from app.scenes.pages import PageScene
from app.widgets.text import draw_line
from study_protocol import texts


@dataclass(frozen=True)
class ParticipantPreview:
    """What the experimenter checks before a participant starts."""

    participant_id: str
    new: bool
    participant_index: int
    order_id: int
    conditions: tuple[str, ...]
    completed: int
    """Phases completed."""
    total: int
    """Phases in the plan."""
    next_phase: str | None
    """Id of the phase shown next (None when finished or withdrawn)."""
    next_label: str
    """That phase in words."""
    redoing: bool
    """The next phase had been started and restarts from its beginning."""
    status: str
    kind: str = "human"
    """'human', or 'pilot' / 'scripted' (numbered apart from people, not analysed by default)."""


class SummaryScene(PageScene):
    """The participant's order and starting point; Begin starts (or resumes) the plan."""

    name = "summary"

    def __init__(self, ctx: SceneContext, preview: ParticipantPreview, *, can_go_back: bool) -> None:
        super().__init__(ctx)
        self.preview = preview
        self.can_go_back = can_go_back
        self.title = texts.summary_title(preview.participant_id, new=preview.new, kind=preview.kind)
        self.focus = "begin"

    def button_specs(self) -> list[tuple[str, str, bool]]:
        specs = [("back", texts.BACK, False)] if self.can_go_back else []
        if self.preview.next_phase is not None:
            specs.append(("begin", texts.BEGIN if self.preview.new else texts.RESUME, True))
        else:
            specs.append(("close", texts.CLOSE, True))
        return specs

    def on_button(self, key: str) -> None:
        if key == "back":
            self.finish(Outcome.BACK)
        elif key == "begin":
            self.finish(Outcome.DONE)
        elif key == "close":
            self.finish(Outcome.QUIT)

    def draw_body(self, surface: pygame.Surface, rect: pygame.Rect) -> None:
        fonts = self.ctx.fonts
        p = self.preview
        y = rect.top
        draw_line(
            surface,
            fonts,
            texts.summary_order(p.kind, p.participant_index, p.order_id),
            (rect.left, y),
            theme.BODY,
            theme.MUTED,
        )
        y += 48
        x = rect.left
        for position, condition in enumerate(p.conditions, start=1):
            box = pygame.Rect(x, y, 170, 74)
            pygame.draw.rect(surface, theme.PANEL, box, border_radius=10)
            pygame.draw.rect(surface, theme.PANEL_EDGE, box, width=1, border_radius=10)
            draw_line(
                surface,
                fonts,
                texts.summary_session(position),
                (box.centerx, box.top + 10),
                theme.TINY,
                theme.MUTED,
                anchor="midtop",
            )
            draw_line(surface, fonts, condition, (box.centerx, box.top + 32), theme.HEADING, bold=True, anchor="midtop")
            x = box.right + 16
        y += 110
        if p.next_phase is None:
            draw_line(
                surface,
                fonts,
                texts.nothing_left(p.status),
                (rect.left, y),
                theme.HEADING,
                theme.WARNING,
                bold=True,
            )
            return
        starts = texts.starts_at(p.completed, p.next_label)
        draw_line(surface, fonts, starts, (rect.left, y), theme.HEADING, theme.ACCENT, bold=True)
        y += 44
        draw_line(
            surface,
            fonts,
            texts.phases_completed(p.completed, p.total, p.next_phase),
            (rect.left, y),
            theme.BODY,
        )
        if p.redoing:
            y += 36
            draw_line(
                surface,
                fonts,
                texts.PHASE_RESTARTS,
                (rect.left, y),
                theme.BODY,
                theme.WARNING,
            )
        y += 56
        draw_line(
            surface,
            fonts,
            texts.HAND_OVER,
            (rect.left, y),
            theme.SMALL,
            theme.MUTED,
        )
