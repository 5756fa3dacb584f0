"""Informed consent: only the explicit "I agree" button is consent.

"I do not agree" ends the participation (the flow records the withdrawal).
Escape is never consent: it is recorded as a ``consent_escape`` event and the
form stays; closing the window is recorded by the main loop as a
``window_close`` event and asks for confirmation. The agreement records the
SHA-256 of the text that was shown.
"""

from __future__ import annotations

from app.intents import Cancel, Intent
from app.scenes.base import Outcome, SceneContext
from app.scenes.pages import PageScene
from study_protocol import texts
from study_protocol.texts import text_sha256


class ConsentScene(PageScene):
    """The consent form."""

    name = "consent"
    title = texts.CONSENT_TITLE
    focus_main_button = False  # an Enter meant for the screen before (or a key repeat) must not agree

    def __init__(self, ctx: SceneContext, text: str) -> None:
        super().__init__(ctx)
        self.body = text
        self.escapes = 0

    def button_specs(self) -> list[tuple[str, str, bool]]:
        return [("decline", texts.DECLINE, False), ("agree", texts.AGREE, True)]

    def on_intent(self, intent: Intent) -> None:
        if isinstance(intent, Cancel):
            self.escapes += 1
            self.ctx.journal("consent_escape", {"escapes": self.escapes, "note": "Escape is not consent"})
            return
        super().on_intent(intent)

    def on_button(self, key: str) -> None:
        if key == "agree":
            self.finish(Outcome.DONE, consent_sha256=text_sha256(self.body))
        elif key == "decline":
            self.finish(Outcome.DECLINED, consent_sha256=text_sha256(self.body))
