"""Every text the study app shows a participant, in one place; the long ones are templates filled from the config.

Templates (``TEMPLATE_NAMES``: the consent form, the practice and teaching
instructions, the end and withdrawal pages) are Python format strings whose
fields come from the study's configuration, the task and the keys
(``PLACEHOLDERS``; e.g. ``{sessions}`` -> "three teaching sessions",
``{session_minutes}`` -> "5 minutes"; literal braces are written ``{{`` and ``}}``).
A study can replace any of them with its own file (``icreate study --text
consent=FILE``, or ``--consent-text FILE``); such a file is a template too, and
an unknown placeholder in it is refused before anything starts, naming the text
and the placeholders known. What was shown is recorded: the ``study_texts`` event
at each participant's start gives every text's source and the SHA-256 of its
template and of the text filled in, and the consent event keeps the SHA-256 of
the consent text agreed to (``text_sha256``).

The short strings (buttons, hints, headings, cards, legends, messages) are the
constants and small functions below, grouped by screen; the scenes, widgets and
the study flow take every one from here (``tests/study_protocol/test_texts_in_one_place.py``
checks that none is left in ``app/scenes`` or ``app/widgets``). The
experimenter's setup and summary screens have theirs here too, at the end. Two
pieces come from elsewhere: the task's own description and instructions
(``tasks``), and the words of an evaluation's progress ("episode 2 of 3",
``session.evaluation.EvaluationProgress.text``, also printed on the console),
which the teaching and waiting screens put into the lines below.
"""

from __future__ import annotations

import hashlib
import string
from collections.abc import Mapping
from dataclasses import dataclass

from study_protocol.errors import ProtocolError

TEMPLATE_NAMES = ("consent", "practice_instructions", "teaching_instructions", "end", "withdrawn")
"""The texts a study can override with its own file."""

PLACEHOLDERS: dict[str, str] = {
    "sessions": "the teaching sessions, counted in words ('five teaching sessions')",
    "session_minutes": "the length of a session ('10 minutes')",
    "practice_minutes": "the length of the practice ('5 minutes')",
    "practice": "the sentence about the practice, or nothing when there is none",
    "questionnaires": "the questionnaires after each session, counted ('three short questionnaires')",
    "questionnaire_names": "their titles ('System Usability Scale, NASA Task Load Index (raw TLX) and Acceptance Scale')",
    "other_forms": "the sentence about the other forms (demographics, comments, ranking), or nothing",
    "systems": "the versions of the learning system, counted ('five versions of the learning system')",
    "task": "the task's name ('Skiing')",
    "reward_key": "the reward key ('R')",
    "punish_key": "the punish key ('F')",
    "hold_key": "the hold key ('H')",
    "unsure_key": "the \"I don't know\" key ('U')",
}
"""Every field a template may use, with what it becomes."""

DEFAULT_TEMPLATES: dict[str, str] = {
    "consent": (
        "You are invited to take part in a study on how people teach a computer agent to play a video game "
        "({task}).\n\n"
        "{practice}Then you will teach an agent in {sessions} of about {session_minutes} each, each time with "
        "another of {systems}, and answer {questionnaires} after each one. {other_forms}\n\n"
        "We record the keys you press while teaching, the game, and your answers. No names are stored: your "
        "data are kept under a participant code. Taking part is voluntary; you may stop at any moment without "
        "giving a reason, and you may ask questions at any time.\n\n"
        'Select "I agree" if you have read this information and agree to take part.'
    ),
    "practice_instructions": (
        "First, play the game yourself for {practice_minutes} to get to know it. Use the keys below; the game "
        "starts when you continue."
    ),
    "teaching_instructions": (
        "Now the agent plays and you teach it. It learns from you while it plays, and it gets better over the "
        "episodes. Correct it with the game keys: the action you press is done at once, and a key held down "
        "keeps correcting. Tell it whether its last action was good ({reward_key}) or bad ({punish_key}). When "
        "a smiley appears in the dark window, the agent is asking for your help. If you are busy, press the "
        'hold key ({hold_key}); if you do not know whether the agent is right, hold the "I don\'t know" key '
        "({unsure_key})."
    ),
    "end": (
        "The study is complete. Thank you very much for taking part.\n\n"
        "Please tell the experimenter that you have finished."
    ),
    "withdrawn": "You chose not to take part. Nothing more will be asked and no further data are recorded.",
}

# ---------------------------------------------------------------------- short strings
CONSENT_TITLE = "Information and consent"
AGREE = "I agree"
DECLINE = "I do not agree"
INSTRUCTIONS_TITLE = "Instructions"
GAME_KEYS_HEADING = "Keys of the game (practice and corrections)"
TEACHING_HEADING = "Teaching"
SMILEY_LEGEND = "in the dark window: the agent asks for your help"
START = "Start"
CONTINUE = "Continue"
CLOSE = "Close"
BACK = "Back"
NEXT = "Next"
REVIEW = "Review answers"
SUBMIT = "Submit"
REVIEW_PAGE = "Review"
ABOUT_SYSTEM = "the system you just taught"
REVIEW_INSTRUCTIONS = "Check your answers. Click an answer (or select it and press Enter) to change it, then Submit."
PRACTICE_HEADER = "Practice: play the game yourself"
YOU_PLAY = "You play"
NEW_EPISODE = "New episode"
PRACTICE_INTRO = ("Practice", "Play the game yourself for a few minutes. Press Start when ready.")
PRACTICE_COMPLETE = ("Practice complete", "Well done. Press Continue.")
BREAK_TITLE = "Break"
BREAK_OVER = "0:00 - continue when you are ready"
END_TITLE = "Thank you!"
WITHDRAWN_TITLE = "Thank you"
FINISHED_TITLE = "Nothing left to do"
UNANSWERED = "(not answered)"
LEFT_EMPTY = "(left empty)"
CHANGE = "change"
TEXT_PLACEHOLDER = "Type here"
NUMBER_PLACEHOLDER = "Type a number"
RANKING_NOT_ANSWERED = "Move an entry, or press Enter twice to keep this order."
SESSION_LABEL = "Teaching session {position}"
"""How a condition is named to the participant (the ranking's entries): its session, never its code."""
FORM_HEADINGS = {
    "after_consent": "Before we start",
    "before_practice": "Before the practice",
    "after_session": "After teaching session {position} of {sessions}",
    "end": "At the end of the study",
}
"""The line above a form's title, by where the form runs (``StudyConfig.forms``)."""
OTHER_FORM_PHRASES = {
    "demographics": "answer a few questions about yourself and your experience",
    "session_comment": "comment on each session in your own words if you like",
    "ranking": "put the sessions in order of preference at the end",
    "open_question": "tell us anything else at the end if you like",
}
"""How the consent text mentions each of the other forms ("We will also ask you to ...")."""

# ---------------------------------------------------------------------- key legends (instructions, practice, teaching)
KEY_CAPS = {"left": "←", "right": "→", "up": "↑", "down": "↓", "space": "Space", "return": "Enter"}
"""What a key cap shows for these pygame key names (others: one letter upper-cased, else title case)."""
LEGEND_REWARD = "good: reward the last action"
LEGEND_PUNISH = "bad: punish the last action"
LEGEND_HOLD = "hold on / off (I am busy)"
LEGEND_UNSURE = "I don't know (hold down)"

# ---------------------------------------------------------------------- teaching screen
TEACHING_INTRO = (
    "Ready to teach?",
    "The agent plays now and learns from you. Correct it with the game keys, reward or punish "
    "its last action, and help it when the smiley appears.",
)
SESSION_COMPLETE_TITLE = "Session complete"
SESSION_OVER = "Well done - this session is over. Thank you!"
SESSION_FINISHING_UPDATE = "This session is over. The agent is finishing its last update..."
CONFIRM_END_SESSION = ("End this session?", "The agent's final policy is evaluated and saved.")
KEEP_TEACHING = "Keep teaching"
END_SESSION = "End session"
AGENT_LEARNING = "The agent is learning..."
ON_HOLD = "ON HOLD"
FLASH_REWARD = "Reward: good"
FLASH_PUNISHMENT = "Punishment: bad"
FLASH_HOLD_ON = "Hold on"
FLASH_HOLD_OFF = "Hold off"
FLASH_UNSURE = "I don't know"

# ---------------------------------------------------------------------- closing the window (the detail under the question)
CLOSE_NO_PARTICIPANT = "No participant has started yet."

# ---------------------------------------------------------------------- evaluation wait page
EVALUATION_WAIT_TITLE = "One moment, please"
EVALUATION_WAIT_TEXT = (
    "The agent you taught is playing a few rounds on its own, so that we can measure what it learnt. "
    "The study goes on by itself when it is done."
)

# ---------------------------------------------------------------------- overlays (pause, closing the window)
PAUSED_TITLE = "Paused by the experimenter"
RESUME = "Resume"
CLOSE_APP_TITLE = "Close the study app?"
CLOSE_APP_NOTE = "Paused while this is open"
KEEP_GOING = "Keep going"
CLOSE_APP = "Close the app"

# ---------------------------------------------------------------------- forms (widgets)
RANKING_MOVING = "↑ ↓ moving"
"""Beside the ranking entry being moved."""
RANKING_GRIP = "≡"
"""Beside the other ranking entries."""

# ---------------------------------------------------------------------- experimenter: setup screen
SETUP_TITLE = "ICREATe user study - experimenter setup"
NEW_PARTICIPANT = "New participant"
RESUME_PARTICIPANT = "Resume a participant"
CREATE_AND_CONTINUE = "Create and continue"
RESUME_SELECTED = "Resume selected"
PARTICIPANT_ID_PLACEHOLDER = "participant id"
NO_PARTICIPANT_YET = "No participant yet."
QUIT = "Quit"
QUIT_CARD = ("Quit?", "Nothing is lost: every participant so far is stored. Quit the study app?")

# ---------------------------------------------------------------------- experimenter: participant summary
BEGIN = "Begin"
PHASE_RESTARTS = "This phase was interrupted: it restarts from its beginning (the earlier attempt stays in the store)."
HAND_OVER = "The participant does not see the condition names. Hand over the keyboard after pressing the button."

_NUMBERS = ("no", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten", "eleven", "twelve")


def unanswered_message(numbers: str) -> str:
    """The warning on a page with unanswered items (their numbers)."""
    return f"Please answer every item (unanswered: {numbers})."


def answered_count(answered: int, total: int) -> str:
    """The count under a form."""
    return f"{answered} of {total} answered"


def page_of(page: int, pages: int) -> str:
    """Where in a form the participant is."""
    return f"Page {page} of {pages}"


def time_left(clock: str) -> str:
    """The practice's clock."""
    return f"Time left {clock}"


def break_text(position: int, total: int) -> str:
    """The break page's text."""
    return (
        f"You have finished {position} of {total} teaching sessions. Take a short break; continue when you are ready."
    )


def questionnaire_heading(number: int, total: int, about: str) -> str:
    """The line above a questionnaire's title."""
    return f"Questionnaire {number} of {total} - about {about}"


def form_heading(position: str, *, session: int | None = None, sessions: int | None = None) -> str:
    """The line above one of the other forms' title, by where it runs."""
    return FORM_HEADINGS[position].format(position=session, sessions=sessions)


def number_hint(minimum: int, maximum: int) -> str:
    """The hint beside a number field."""
    return f"a whole number from {minimum} to {maximum}"


def session_label(position: int) -> str:
    """The name of the condition taught at ``position``, as the participant knows it."""
    return SESSION_LABEL.format(position=position)


def free_play_clock(clock: str) -> str:
    """The teaching screen's clock in free play (no planned end)."""
    return f"Time {clock}  ·  Esc ends"


def agent_learning_waited(seconds: float) -> str:
    """The banner between episodes while the clock waits for the agent's update."""
    return f"The agent is learning... the clock waits for it ({seconds:.0f} s)"


def session_evaluating(progress: str, decisions: int, clock: str) -> str:
    """The session-complete card while the final policy is evaluated (``progress``: 'episode 2 of 3')."""
    return (
        f"This session is over. The agent's final policy plays on its own to measure what it learnt: "
        f"{progress}, {decisions:,} decisions, {clock}."
    )


def correction_flash(action: str, key: str | None) -> str:
    """The flash after a correction: the action and the key that gave it."""
    shown = f" ({key})" if key else ""
    return f"Correction: {action}{shown}"


def correct_legend(action: str) -> str:
    """The teaching legend's row of a game key."""
    return f"correct: {action}"


def evaluation_progress(who: str, progress: str, decisions: int, clock: str) -> str:
    """'Teaching session 2 of 5: episode 2 of 3, 1,234 decisions, 0:41'."""
    return f"{who}: {progress}, {decisions:,} decisions, {clock}"


def session_number(session_id: object) -> str:
    """An evaluation's name when it has no label."""
    return f"session {session_id}"


def pause_hint(keys: str) -> str:
    """Under the pause title: how the pause ends."""
    return f"{keys} or Resume continues"


def item_problem(number: int | str, problem: str) -> str:
    """The message under a form when a typed answer is not usable."""
    return f"Item {number}: {problem}."


def item_name(number: int | str) -> str:
    """A tick item's heading when it has no label."""
    return f"Item {number}"


def participant_row(status: str, next_phase: str) -> str:
    """A participant's line in the setup screen's resume list (after the id)."""
    return f"{status} - next: {next_phase}"


def more_participants(hidden: int) -> str:
    """Under the resume list when it does not fit."""
    return f"... and {hidden} more (use --resume ID)"


def summary_title(participant_id: str, *, new: bool, kind: str) -> str:
    """The summary page's title: 'Participant P007 (new)', 'Participant X1 (returning, pilot)'."""
    state = "new" if new else "returning"
    shown_kind = "" if kind == "human" else f", {kind}"
    return f"Participant {participant_id} ({state}{shown_kind})"


def summary_order(kind: str, participant_index: int, order_id: int) -> str:
    """The summary's first line: the participant's index and condition order."""
    who = "Participant" if kind == "human" else kind.capitalize()
    return f"{who} index {participant_index} - condition order #{order_id}"


def summary_session(position: int) -> str:
    """Above a condition's name in the summary's order."""
    return f"session {position}"


def nothing_left(status: str) -> str:
    """The summary of a participant who has finished or withdrawn."""
    state = "has finished the study" if status == "finished" else "withdrew from the study"
    return f"This participant {state}; there is nothing left to run."


def starts_at(completed: int, phase: str) -> str:
    """Where the participant starts (nothing completed yet) or continues."""
    verb = "Starts at" if completed == 0 else "Continues at"
    return f"{verb}: {phase}"


def phases_completed(completed: int, total: int, next_phase: str) -> str:
    """How far the participant is, with the next phase's id."""
    return f"{completed} of {total} phases completed (next phase id: {next_phase})"


def teaching_title(position: int, total: int) -> str:
    """The teaching screen's header."""
    return f"Teaching session {position} of {total}"


def close_all_done(participant_id: str) -> str:
    """Closing the window when the participant has done every phase."""
    return f"Everything recorded so far is kept. Participant {participant_id} has done every phase."


def close_resumes_at(participant_id: str, phase: str) -> str:
    """Closing the window during a phase: where the participant continues."""
    return (
        f"Everything recorded so far is kept. Participant {participant_id} continues at the start of "
        f"'{phase}' when resumed (icreate study --resume {participant_id})."
    )


def finished_text(participant_id: str) -> str:
    """The page for a participant who has done every phase already."""
    return f"Participant {participant_id} has completed every phase of the study."


def counted(n: int, thing: str, plural: str | None = None) -> str:
    """``n`` things in words: 'one teaching session', 'three teaching sessions', '14 teaching sessions'."""
    word = _NUMBERS[n] if 0 <= n < len(_NUMBERS) else str(n)
    return f"{word} {thing if n == 1 else plural or thing + 's'}"


def minutes(value: float) -> str:
    """'1 minute', '10 minutes', '0.5 minutes'."""
    return f"{value:g} minute" + ("" if value == 1 else "s")


def joined(parts: list[str]) -> str:
    """'a', 'a and b', 'a, b and c'."""
    return parts[0] if len(parts) == 1 else f"{', '.join(parts[:-1])} and {parts[-1]}"


def text_sha256(text: str) -> str:
    """SHA-256 of a text (UTF-8), stored with the consent event."""
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


class TextTemplateError(ProtocolError):
    """A text template with an unknown placeholder or broken braces; the message names the text."""


def template_fields(template: str, name: str = "text") -> tuple[str, ...]:
    """The placeholders a template uses; ``TextTemplateError`` for an unknown one or a stray brace."""
    try:
        found = [field for _, field, _, _ in string.Formatter().parse(template) if field is not None]
    except ValueError as error:
        raise TextTemplateError(
            f"{name}: {error} (write a literal brace as '{{{{' or '}}}}'; placeholders look like {{sessions}})"
        ) from None
    for field in found:
        if field not in PLACEHOLDERS:
            raise TextTemplateError(
                f"{name}: unknown placeholder {{{field}}}; expected one of "
                f"{', '.join('{' + p + '}' for p in PLACEHOLDERS)}"
            )
    return tuple(found)


def fill(template: str, values: Mapping[str, str], name: str = "text") -> str:
    """``template`` with its placeholders replaced by ``values`` (checked with ``template_fields`` first)."""
    template_fields(template, name)
    return template.format_map(values)


@dataclass(frozen=True)
class TextTemplate:
    """One text the study shows, as a template, and where it came from."""

    name: str
    template: str
    source: str = "built-in"
    """"built-in", or the path of the study's own file."""

    def __post_init__(self) -> None:
        if self.name not in TEMPLATE_NAMES:
            raise TextTemplateError(f"unknown text {self.name!r}; the texts are {', '.join(TEMPLATE_NAMES)}")
        label = self.name if self.source == "built-in" else f"{self.name} text {self.source}"
        template_fields(self.template, label)


@dataclass(frozen=True)
class StudyTexts:
    """The participant-facing templates of a study: the built-in ones, some replaced by the study's files."""

    templates: tuple[TextTemplate, ...] = tuple(TextTemplate(n, DEFAULT_TEMPLATES[n]) for n in TEMPLATE_NAMES)

    @classmethod
    def with_overrides(cls, overrides: Mapping[str, tuple[str, str]]) -> StudyTexts:
        """The built-in templates with ``overrides`` (name -> (template, source path)) in place of some."""
        unknown = sorted(set(overrides) - set(TEMPLATE_NAMES))
        if unknown:
            raise TextTemplateError(f"unknown text {unknown[0]!r}; the texts are {', '.join(TEMPLATE_NAMES)}")
        return cls(
            tuple(
                TextTemplate(name, *overrides[name])
                if name in overrides
                else TextTemplate(name, DEFAULT_TEMPLATES[name])
                for name in TEMPLATE_NAMES
            )
        )

    def template(self, name: str) -> TextTemplate:
        """The template called ``name``."""
        for template in self.templates:
            if template.name == name:
                return template
        raise KeyError(f"no text {name!r}; the texts are {', '.join(TEMPLATE_NAMES)}")

    def text(self, name: str, values: Mapping[str, str]) -> str:
        """The text ``name`` filled in with ``values`` (``study_values``)."""
        template = self.template(name)
        return fill(template.template, values, name)

    def record(self, values: Mapping[str, str]) -> dict[str, dict[str, str]]:
        """What the ``study_texts`` event stores: per text its source and the SHA-256 of template and text shown."""
        return {
            t.name: {
                "source": t.source,
                "template_sha256": text_sha256(t.template),
                "sha256": text_sha256(fill(t.template, values, t.name)),
            }
            for t in self.templates
        }


def study_values(
    *,
    conditions: int,
    session_minutes: float,
    practice_minutes: float,
    questionnaire_titles: list[str],
    other_forms: list[str],
    task: str,
    keys: Mapping[str, str],
) -> dict[str, str]:
    """The value of every placeholder, from the study's configuration (``keys``: role -> key cap label)."""
    others = [OTHER_FORM_PHRASES[f] for f in other_forms if f in OTHER_FORM_PHRASES]
    return {
        "sessions": counted(conditions, "teaching session"),
        "session_minutes": minutes(session_minutes),
        "practice_minutes": minutes(practice_minutes),
        "practice": (
            f"First you will play the game yourself for about {minutes(practice_minutes)}. " if practice_minutes else ""
        ),
        "questionnaires": counted(len(questionnaire_titles), "short questionnaire"),
        "questionnaire_names": joined(questionnaire_titles) if questionnaire_titles else "",
        "other_forms": f"We will also ask you to {joined(others)}." if others else "",
        "systems": counted(conditions, "version of the learning system", "versions of the learning system"),
        "task": task.replace("_", " ").capitalize(),
        "reward_key": keys["reward"],
        "punish_key": keys["punish"],
        "hold_key": keys["hold"],
        "unsure_key": keys["unsure"],
    }
