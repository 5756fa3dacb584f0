"""Texts shown to participants: the default consent form and the teaching instructions.

The consent text is a neutral default; a study's ethics committee usually
prescribes its own, given with ``icreate study --consent-text FILE`` (its
SHA-256 is stored with the consent event, so it is known which text was agreed to).
"""

from __future__ import annotations

import hashlib

DEFAULT_CONSENT = (
    "You are invited to take part in a study on how people teach a computer agent to play a video game.\n\n"
    "First you will play the game yourself for a few minutes. Then you will teach an agent five times, "
    "about ten minutes each time, with five versions of the learning system, and answer three short "
    "questionnaires after each one.\n\n"
    "We record the keys you press while teaching, the game, and your answers. No names are stored: your "
    "data are kept under a participant code. Taking part is voluntary; you may stop at any moment without "
    "giving a reason, and you may ask questions at any time.\n\n"
    'Select "I agree" if you have read this information and agree to take part.'
)

TEACHING_INSTRUCTIONS = (
    "Now the agent plays and you teach it. It learns from you while it plays, and it gets better over the "
    "episodes. Correct it with the game keys: the action you press is done at once, and a key held down "
    "keeps correcting. Tell it whether its last action was good or bad. When a smiley appears in the dark "
    "window, the agent is asking for your help. If you are busy, press the hold key; if you do not know "
    'whether the agent is right, hold the "I don\'t know" key.'
)

PRACTICE_INSTRUCTIONS = (
    "First, play the game yourself for a few minutes to get to know it. Use the keys below; the game "
    "starts when you continue."
)


def text_sha256(text: str) -> str:
    """SHA-256 of a text (UTF-8), stored with the consent event."""
    return hashlib.sha256(text.encode("utf-8")).hexdigest()
