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

from app.display import pygame_started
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


# ---------------------------------------------------------------------- the forms' screens, in chosen states
FORM_SCREENS = ("consent", "demographics", "session-comment", "ranking", "open-question")
"""The screens ``render_form_screens`` saves (``<name>.png``)."""


def _context(size: tuple[int, int]):
    from app.scenes.base import SceneContext
    from app.settings import KeyBindings
    from app.theme import FontBook

    return SceneContext(size=size, fonts=FontBook(), keys=KeyBindings(), wall_time=lambda: 0.0, journal=lambda *_: None)


def _typed(scene, text: str) -> None:
    from app.intents import TextTyped

    for char in text:
        scene.handle(TextTyped(char))


def form_scenes(config, size: tuple[int, int] = (1280, 720)) -> dict[str, object]:
    """The consent (its text filled from ``config``) and the new forms, entered and answered part way, by name.

    The states are reached with intents, as a participant's keys and clicks would.
    """
    from app.intents import Choose, Confirm, FocusNext, Navigate, PointerPressed
    from app.scenes.consent import ConsentScene
    from app.scenes.questionnaire import QuestionnaireScene
    from app.study import ranking_options
    from questionnaires import builtin_instrument, with_ranking_options
    from study_protocol import participant_schedule, phase_plan, texts

    ctx = _context(size)
    values = texts.study_values(
        conditions=config.n_conditions,
        session_minutes=config.session_minutes,
        practice_minutes=config.practice_minutes,
        questionnaire_titles=[builtin_instrument(q).title for q in config.questionnaires],
        other_forms=list(config.forms.all),
        task=config.task,
        keys={"reward": "R", "punish": "F", "hold": "H", "unsure": "U"},
    )
    consent = ConsentScene(ctx, texts.StudyTexts().text("consent", values))
    consent.enter()
    consent.focus = "agree"

    demographics = QuestionnaireScene(
        ctx, builtin_instrument("demographics"), number=1, total=1, heading=texts.form_heading("before_practice")
    )
    demographics.enter()
    demographics.handle(PointerPressed(demographics.item_targets()["age_band"][2]))
    demographics.handle(FocusNext())
    _typed(demographics, "woman")
    demographics.handle(FocusNext())
    demographics.handle(FocusNext())
    demographics.handle(Navigate(1, 0))
    demographics.handle(Navigate(1, 0))  # the cursor on "Monthly", not yet an answer

    comment = QuestionnaireScene(
        ctx,
        builtin_instrument("session_comment"),
        number=1,
        total=1,
        heading=texts.form_heading("after_session", session=2, sessions=config.n_conditions),
    )
    comment.enter()
    _typed(comment, "It asked for help often at first, then less. The smiley was easy to miss while I corrected it.")

    plan = phase_plan(config, participant_schedule(config, 0))
    ranking = QuestionnaireScene(
        ctx,
        with_ranking_options(builtin_instrument("ranking"), ranking_options(plan)),
        number=1,
        total=len(config.forms.end) or 1,
        heading=texts.form_heading("end"),
    )
    ranking.enter()
    ranking.handle(Choose(3))  # session 1 to rank 3
    ranking.handle(Navigate(0, 1))
    ranking.handle(Navigate(0, 1))  # the highlight on rank 5
    ranking.handle(Confirm())  # picked up, being moved
    ranking.handle(Navigate(0, -1))

    question = QuestionnaireScene(
        ctx, builtin_instrument("open_question"), number=2, total=2, heading=texts.form_heading("end")
    )
    question.enter()
    return {
        "consent": consent,
        "demographics": demographics,
        "session-comment": comment,
        "ranking": ranking,
        "open-question": question,
    }


def render_form_screens(directory: str | Path, config, size: tuple[int, int] = (1280, 720)) -> dict[str, Path]:
    """Draw ``form_scenes`` headless and save each as ``<directory>/<name>.png`` (files of those names replaced)."""
    with pygame_started(headless=True):
        directory = Path(directory)
        directory.mkdir(parents=True, exist_ok=True)
        surface = pygame.Surface(size)
        saved = {}
        for name, scene in form_scenes(config, size).items():
            scene.draw(surface)
            saved[name] = directory / f"{name}.png"
            pygame.image.save(surface, str(saved[name]))
        return saved
