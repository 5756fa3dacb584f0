"""A scripted participant: it looks at the screen and answers with pygame events, like a person.

It never calls a scene's methods: each frame the main loop shows it the scene
(what a person would see: the game, the smiley, the form's widgets and where
they are) and posts the key and mouse events it returns, which go through the
same input layer as a real keyboard and mouse.

- Reaction times follow TAMER's Gamma(2, 0.28) s model plus a minimum, in app time.
- Practice: it plays the task's oracle (the expert) by holding the oracle's key.
- Teaching, style ``human_like`` (the default): every frame it hands what it sees
  (the session's ``TeachingView`` while the session takes feedback, else nothing)
  to ``session.HumanLikeParticipant`` and turns its key actions into key events: a
  held correction is a KEYDOWN of the action's key and, at its release, the KEYUP
  (the gate repeats the correction at every decision in between); rewards,
  punishments and "I don't know" are tapped. Held keys are released whenever the
  session stops taking feedback, a window covers the game or the screen changes.
- Teaching, style ``closed_loop``: the same, with ``session.ClosedLoopParticipant`` (a style drawn
  from the population with the script's seed, kept in the script's record): it watches the game
  while it holds a key, lets go when the turn is done, notices the smiley, tires.
- Teaching, style ``tapping``: at each look it asks its rules (``session.ScriptedTeacher``,
  the same ``Teacher`` a session could use directly) what to give: a correction with the
  oracle's action, a reward / punishment of the last action, hold, "I don't know",
  or nothing, with mistakes at the script's rate; it taps the key of that value.
  Keys are tapped (pressed and released in one frame), so each press is exactly
  one piece of feedback.
- Either way it counts what it pressed per session (a held correction once: the
  store counts its repeats).
- Forms: it answers every item in order, with the mouse (clicking the box or
  tick) or the keyboard (Tab to the item, digits or arrows and Enter), sometimes
  changes one answer from the review page, then submits; it keeps its answers.
  Free text it types a word at a time (now and then a wrong letter it erases),
  leaves an optional comment empty about half the time, and may tick "prefer not
  to say"; a ranking it puts in a random order by dragging entries with the mouse
  or by picking them up with Enter and moving them with Up / Down.
- Every other screen: it reads, then presses the way forward (I agree, Start,
  Continue, Begin); with ``ScriptSettings.decline_consent`` it selects "I do not
  agree" on the consent form instead.
"""

from __future__ import annotations

import json
from collections import Counter
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import pygame

from app.scenes.base import ButtonScene, Scene
from app.scenes.breaks import BreakScene
from app.scenes.consent import ConsentScene
from app.scenes.instructions import InstructionsScene
from app.scenes.pages import MessageScene
from app.scenes.practice import PracticeScene
from app.scenes.questionnaire import QuestionnaireScene
from app.scenes.setup import SetupScene
from app.scenes.summary import SummaryScene
from app.scenes.teaching import TeachingScene
from app.settings import KeyBindings, ScriptSettings
from common.vocabulary import FeedbackKind
from learner import PUNISHMENT, REWARD, Correction, Evaluation, Feedback, Hold
from questionnaires import FreeTextResponse, NumberResponse, RankingResponse, TickScaleResponse
from session import HumanLikeParticipant, KeyAction, PressCorrection, ReleaseCorrection, ScriptedTeacher, Tap
from session.participant import ClosedLoopParticipant, draw_style
from tasks import Task


def key_event(kind: int, name: str, *, mod: int = 0, text: str = "") -> pygame.event.Event:
    """A KEYDOWN / KEYUP event of the key called ``name``."""
    return pygame.event.Event(kind, key=pygame.key.key_code(name), mod=mod, unicode=text, scancode=0)


def tap(name: str, *, mod: int = 0) -> list[pygame.event.Event]:
    """Press and release a key."""
    text = name if len(name) == 1 else ""
    return [key_event(pygame.KEYDOWN, name, mod=mod, text=text), key_event(pygame.KEYUP, name, mod=mod)]


def type_text(text: str) -> list[pygame.event.Event]:
    """Key presses that type ``text`` (the characters travel as the events' text, as a keyboard sends them)."""
    events = []
    for char in text:
        key = "space" if char == " " else "a"  # the key's name is not read in a text field, its character is
        events += [key_event(pygame.KEYDOWN, key, text=char), key_event(pygame.KEYUP, key)]
    return events


def drag(start: tuple[int, int], end: tuple[int, int]) -> list[pygame.event.Event]:
    """Press the left button at ``start``, move to ``end`` with it held, release."""
    return [
        pygame.event.Event(pygame.MOUSEMOTION, pos=start, rel=(0, 0), buttons=(0, 0, 0)),
        pygame.event.Event(pygame.MOUSEBUTTONDOWN, pos=start, button=1),
        pygame.event.Event(pygame.MOUSEMOTION, pos=end, rel=(0, end[1] - start[1]), buttons=(1, 0, 0)),
        pygame.event.Event(pygame.MOUSEBUTTONUP, pos=end, button=1),
    ]


COMMENTS = (
    "It asked for help quite often.",
    "The agent learnt to turn through the gates.",
    "Hard to tell when it wanted a correction.",
    "Felt quicker than the one before.",
)
GENDERS = ("woman", "man", "non-binary")


def click(pos: tuple[int, int]) -> list[pygame.event.Event]:
    """Move there, press and release the left button."""
    return [
        pygame.event.Event(pygame.MOUSEMOTION, pos=pos, rel=(0, 0), buttons=(0, 0, 0)),
        pygame.event.Event(pygame.MOUSEBUTTONDOWN, pos=pos, button=1),
        pygame.event.Event(pygame.MOUSEBUTTONUP, pos=pos, button=1),
    ]


@dataclass
class ScriptRecord:
    """What the script did: presses per teaching session, the forms it filled, a log of its actions."""

    presses: dict[int, Counter] = field(default_factory=dict)
    """Store session id -> feedback kind ('correction', 'reward', 'punishment', 'hold', 'unsure') -> presses.

    A held correction key counts once; the decisions that repeat it are counted by the session (``repeats``).
    """
    forms: list[dict[str, Any]] = field(default_factory=list)
    """One entry per submitted form, in order: instrument id, answers, items changed from the review."""
    actions: list[tuple[float, str, str]] = field(default_factory=list)
    """(app time, scene, what it did)."""
    style: dict[str, Any] | None = None
    """The closed-loop style it was drawn (``ParticipantStyle.as_dict``), None in the other styles."""

    def as_json(self) -> dict[str, Any]:
        """A JSON-ready copy."""
        return {
            "presses": {str(k): dict(v) for k, v in self.presses.items()},
            "forms": self.forms,
            "actions": [list(a) for a in self.actions],
            "style": self.style,
        }

    def write(self, path: str | Path) -> None:
        """Save as JSON (``icreate study --script-log``)."""
        Path(path).write_text(json.dumps(self.as_json(), indent=1), encoding="utf-8")


STYLE_KEY = 7
"""Spawn key of the closed-loop style's draw, a child of the script's seed (the script's own draws use the seed)."""


class ScriptedParticipant:
    """Posts a simulated person's events (``app.loop.EventSource``)."""

    def __init__(self, settings: ScriptSettings, task: Task, keys: KeyBindings) -> None:
        self.settings = settings
        self.task = task
        self.keys = keys
        self.rng = np.random.default_rng(settings.seed)
        self.record = ScriptRecord()
        self._action_keys = {}
        for name, action in task.key_map.items():
            if not name.startswith("[") and action not in self._action_keys:
                self._action_keys[action] = name
        self.teacher = ScriptedTeacher(settings, task.make_oracle(), tuple(self._action_keys), self.rng)
        """What it gives at a look at the game in the tapping style (and its expert, which it plays in practice)."""
        self.human_like: HumanLikeParticipant | ClosedLoopParticipant | None = None
        """How it teaches in the human-like or closed-loop style (None in the tapping style)."""
        if settings.style == "human_like":
            self.human_like = HumanLikeParticipant(
                settings.human_like_settings, task.make_oracle(), tuple(self._action_keys), self.rng
            )
        elif settings.style == "closed_loop":
            style = draw_style(np.random.default_rng(np.random.SeedSequence(settings.seed, spawn_key=(STYLE_KEY,))))
            region = task.inconsistency_region if style.region_mistake_rate is not None else None
            if style.region_mistake_rate is not None and region is None:
                style = replace(style, region_mistake_rate=None)  # a task without a region: its usual rate
            self.human_like = ClosedLoopParticipant(
                style, task.make_oracle(), tuple(self._action_keys), self.rng, region=region,
                remaining=task.correction_remaining,
            )
        self.record.style = None if not isinstance(self.human_like, ClosedLoopParticipant) else style.as_dict()
        self._scene: Scene | None = None
        self._next_at = 0.0
        self._state: dict[str, Any] = {}
        self._held_key: str | None = None

    # ------------------------------------------------------------------ timing
    def reaction(self) -> float:
        """One reaction time in seconds."""
        s = self.settings
        return s.minimum_reaction_s + float(self.rng.gamma(s.reaction_shape, s.reaction_scale))

    def _wait(self, now: float, seconds: float) -> None:
        self._next_at = now + seconds

    def _note(self, now: float, what: str) -> None:
        self.record.actions.append((round(now, 3), self._scene.name if self._scene else "", what))

    # ------------------------------------------------------------------ the loop's interface
    def events(self, scene: Scene, overlay: Scene | None, now: float) -> list[pygame.event.Event]:
        """The events of this frame."""
        released = self._let_go(now) if scene is not self._scene or overlay is not None else []
        if scene is not self._scene:
            self._scene = scene
            self._state = {}
            self.teacher.begin_session()
            if self.human_like is not None:
                self.human_like.begin_session()
            self._held_key = None
            self._wait(now, self.settings.reading_s)
        if overlay is not None:
            return released
        if isinstance(scene, TeachingScene) and self.human_like is not None:
            return released + self._teaching_human_like(scene, now)
        if now < self._next_at:
            return released
        if isinstance(scene, TeachingScene):
            return self._teaching(scene, now)
        if isinstance(scene, PracticeScene):
            return self._practice(scene, now)
        if isinstance(scene, QuestionnaireScene):
            return self._form(scene, now)
        if isinstance(scene, SetupScene):
            self._wait(now, self.reaction())
            self._note(now, "create the suggested participant")
            return tap("return")
        forward = {
            ConsentScene: "decline" if self.settings.decline_consent else "agree",
            InstructionsScene: "continue",
            BreakScene: "continue",
            SummaryScene: "begin",
            MessageScene: "close",
        }
        for kind, button in forward.items():
            if isinstance(scene, kind):
                return self._press(scene, button, now)
        return []

    def _press(self, scene: ButtonScene, key: str, now: float) -> list[pygame.event.Event]:
        try:
            button = scene.button(key)
        except KeyError:
            return []
        self._wait(now, self.reaction() + self.settings.reading_s)
        self._note(now, f"click {key}")
        return click(button.rect.center)

    # ------------------------------------------------------------------ the game
    def _expert_action(self, game) -> int:
        return self.teacher.expert_action(game.env, game.observation, (id(game.env), game.episodes))

    def _practice(self, scene: PracticeScene, now: float) -> list[pygame.event.Event]:
        if scene.view == "intro":
            return self._press(scene, "start", now)
        if scene.view == "complete":
            events = [key_event(pygame.KEYUP, self._held_key)] if self._held_key else []
            self._held_key = None
            return events + self._press(scene, "continue", now)
        game = scene.session.game
        if game.closed:
            return []
        expert = self._expert_action(game)
        self.teacher.oracle.observe(scene.session.last_action)
        wanted = None if expert == self.task.noop_action else self._action_keys.get(expert)
        events: list[pygame.event.Event] = []
        if wanted != self._held_key:
            if self._held_key is not None:
                events.append(key_event(pygame.KEYUP, self._held_key))
            if wanted is not None:
                events.append(key_event(pygame.KEYDOWN, wanted))
            self._held_key = wanted
        self._wait(now, self.reaction())
        return events

    def _teaching(self, scene: TeachingScene, now: float) -> list[pygame.event.Event]:
        session = scene.session
        if scene.view == "intro":
            return self._press(scene, "start", now)
        if scene.view == "complete":
            return self._press(scene, "continue", now) if session.over else []
        if scene.view != "running" or not session.accepting_feedback:
            self._wait(now, 0.2)
            return []
        counts = self.record.presses.setdefault(session.recorder.session_id, Counter())
        self._wait(now, self.reaction())
        given = self.teacher.feedback(session.loop.view(), now)
        return [event for value in given for event in self._press_feedback(value, now, counts)]

    def _teaching_human_like(self, scene: TeachingScene, now: float) -> list[pygame.event.Event]:
        """Every frame: the human-like participant's key actions as key events (``view=None`` lets go of held keys)."""
        assert self.human_like is not None
        session = scene.session
        if scene.view != "running" or not session.accepting_feedback:
            released = self._let_go(now)
            if now < self._next_at:
                return released
            if scene.view == "intro":
                return released + self._press(scene, "start", now)
            if scene.view == "complete" and session.over:
                return released + self._press(scene, "continue", now)
            return released
        counts = self.record.presses.setdefault(session.recorder.session_id, Counter())
        actions = self.human_like.act(session.loop.view(), now)
        return [event for action in actions for event in self._key_action(action, now, counts)]

    def _let_go(self, now: float) -> list[pygame.event.Event]:
        """No decision to watch: the human-like participant releases its held key (KEYUP) and plans nothing."""
        if self.human_like is None:
            return []
        return [event for action in self.human_like.act(None, now) for event in self._key_action(action, now, None)]

    def _key_action(self, action: KeyAction, now: float, counts: Counter | None) -> list[pygame.event.Event]:
        """The key events of one key action, counted (presses only) and noted."""
        if isinstance(action, PressCorrection | ReleaseCorrection):
            key = self._action_keys[action.action]
            name = self.task.action_names[action.action]
            if isinstance(action, ReleaseCorrection):
                self._note(now, f"release {name}")
                return [key_event(pygame.KEYUP, key)]
            if counts is not None:
                counts[FeedbackKind.CORRECTION] += 1
            self._note(now, f"hold {name}")
            return [key_event(pygame.KEYDOWN, key)]
        assert isinstance(action, Tap)
        if counts is not None:
            counts[action.kind] += 1
        if action.feedback == REWARD:
            self._note(now, "reward")
            return tap(self.keys.reward)
        if action.feedback == PUNISHMENT:
            self._note(now, "punish")
            return tap(self.keys.punish)
        self._note(now, "unsure")
        return tap(self.keys.unsure)

    def _press_feedback(self, value: Feedback, now: float, counts: Counter) -> list[pygame.event.Event]:
        """Tap the key of one feedback value, counted and noted (nothing for an action without a key)."""
        if isinstance(value, Hold):
            counts[FeedbackKind.HOLD] += 1
            self._note(now, "hold on" if value.active else "hold off")
            return tap(self.keys.hold)
        if isinstance(value, Correction):
            key = self._action_keys.get(value.action)
            if key is None:
                return []
            counts[FeedbackKind.CORRECTION] += 1
            self._note(now, f"correct {self.task.action_names[value.action]}")
            return tap(key)
        if isinstance(value, Evaluation):
            good = value.h > 0
            counts[FeedbackKind.REWARD if good else FeedbackKind.PUNISHMENT] += 1
            self._note(now, "reward" if good else "punish")
            return tap(self.keys.reward if good else self.keys.punish)
        counts[FeedbackKind.UNSURE] += 1
        self._note(now, "unsure")
        return tap(self.keys.unsure)

    # ------------------------------------------------------------------ forms
    def _plan_answer(self, scene: QuestionnaireScene, item_id: str) -> Any:
        answers = self._state.setdefault("answers", {})
        if item_id not in answers:
            response = scene.instrument.item(item_id).response
            if isinstance(response, FreeTextResponse):
                if response.decline_label and self.rng.random() < 0.25:
                    answers[item_id] = None
                elif response.optional:
                    answers[item_id] = "" if self.rng.random() < 0.5 else str(self.rng.choice(COMMENTS))
                else:
                    answers[item_id] = str(self.rng.choice(GENDERS))
                answers[item_id] = (
                    answers[item_id] if answers[item_id] is None else answers[item_id][: response.max_length]
                )
            elif isinstance(response, RankingResponse):
                answers[item_id] = tuple(str(o) for o in self.rng.permutation(list(response.option_ids)))
            else:
                values = list(response.values)
                answers[item_id] = int(self.rng.choice(values))
        return answers[item_id]

    def _form(self, scene: QuestionnaireScene, now: float) -> list[pygame.event.Event]:
        form = scene.form
        s = self.settings
        state = self._state
        if form.on_review:
            scales = [i for i in scene.instrument.item_ids if scene.instrument.item(i).response.values]
            if "changed" not in state and scales and self.rng.random() < s.review_change_probability:
                item_id = str(self.rng.choice(scales))
                values = [v for v in scene.instrument.item(item_id).response.values if v != form.answers[item_id]]
                state["answers"][item_id] = int(self.rng.choice(values))
                state["changed"] = item_id
                self._wait(now, self.reaction())
                self._note(now, f"change {item_id} from the review")
                return click(scene.review_targets()[item_id])
            state.setdefault("changed", None)
            answers = {k: list(v) if isinstance(v, tuple) else v for k, v in state["answers"].items()}
            self.record.forms.append(
                {"instrument": scene.instrument.id, "answers": answers, "changed": state["changed"]}
            )
            return self._press(scene, "submit", now)
        page = [item.id for item in form.page_items]
        planned = {i: self._plan_answer(scene, i) for i in page}
        todo = [i for i in page if i not in form.answers or form.answers[i] != planned[i]]
        if not todo:
            key = "review" if form.complete else "next"
            return self._press(scene, key, now)
        item_id = todo[0]
        value = planned[item_id]
        self._wait(now, self.reaction() + 0.3)
        use_mouse = state.setdefault(f"mouse:{item_id}", bool(self.rng.random() < s.mouse_share))
        response = scene.instrument.item(item_id).response
        if isinstance(response, FreeTextResponse | NumberResponse):
            return self._type_answer(scene, item_id, value, use_mouse, now)
        if isinstance(response, RankingResponse):
            return self._rank(scene, item_id, list(value), use_mouse, now)
        if use_mouse:
            self._note(now, f"click {item_id}={value}")
            return click(scene.item_targets()[item_id][value])
        if scene.focused_item != item_id:
            self._wait(now, 0.15)
            return tap("tab")
        item = scene.instrument.item(item_id)
        if isinstance(item.response, TickScaleResponse):
            cursor = form.cursor(item_id)
            if cursor != value:
                self._wait(now, 0.12)
                return tap("right" if value > cursor else "left")
            self._note(now, f"keys {item_id}={value}")
            return tap("return")
        number = list(item.response.values).index(value) + 1
        self._note(now, f"key {number} for {item_id}")
        return tap(str(number))

    # ------------------------------------------------------------------ typed answers and rankings
    def _focus(
        self, scene: QuestionnaireScene, item_id: str, use_mouse: bool, target: int = 0
    ) -> list[pygame.event.Event]:
        """Events that give ``item_id`` the focus (a click on its field, or Tab); [] when it has it."""
        if scene.focused_item == item_id and (target == 0) != scene.decline_focus:
            return []
        if use_mouse and target == 0:
            return click(scene.item_targets()[item_id][0])
        return tap("tab")

    def _type_answer(
        self, scene: QuestionnaireScene, item_id: str, value: Any, use_mouse: bool, now: float
    ) -> list[pygame.event.Event]:
        """Type a free text or number a word at a time (or tick "prefer not to say"), fixing what is wrong."""
        form = scene.form
        if value is None:  # prefer not to say
            if use_mouse:
                self._note(now, f"tick {item_id} prefer not to say")
                return click(scene.item_targets()[item_id][1])
            focus = self._focus(scene, item_id, use_mouse, target=1)
            if focus:
                return focus
            self._note(now, f"keys {item_id} prefer not to say")
            return tap("return")
        if form.declined(item_id):  # changed its mind: un-tick
            return click(scene.item_targets()[item_id][1])
        focus = self._focus(scene, item_id, use_mouse)
        if focus:
            return focus
        wanted, typed = str(value), form.text(item_id)
        if not wanted.startswith(typed):
            self._note(now, f"erase in {item_id}")
            return tap("backspace")
        rest = wanted[len(typed) :]
        word = rest[: rest.find(" ", 1) if rest.find(" ", 1) > 0 else len(rest)]
        if word and not self._state.get(f"slip:{item_id}") and self.rng.random() < 0.3:
            self._state[f"slip:{item_id}"] = True  # one wrong letter, erased at the next look
            word = word + "x"
        self._note(now, f"type {word!r} in {item_id}")
        return type_text(word)

    def _rank(
        self, scene: QuestionnaireScene, item_id: str, wanted: list[str], use_mouse: bool, now: float
    ) -> list[pygame.event.Event]:
        """Bring the ranking into the wanted order one entry at a time (a drag, or Enter / Up / Down / Enter)."""
        order = scene.form.order(item_id)
        wrong = [rank for rank in range(len(wanted)) if order[rank] != wanted[rank]]
        if use_mouse and wrong:
            rank = wrong[0]
            rows = scene.item_targets()[item_id]
            self._note(now, f"drag {wanted[rank]} to rank {rank + 1}")
            return drag(rows[order.index(wanted[rank])], rows[rank])
        focus = self._focus(scene, item_id, False)
        if focus:
            return focus
        cursor, grabbed = scene.ranking_cursor(item_id), scene.grabbed == item_id
        self._wait(now, 0.2)
        if not wrong:  # the order shown is the one wanted: pick up and put down to keep it
            self._note(now, f"keep the order of {item_id}")
            return tap("return")
        rank = wrong[0]
        source = order.index(wanted[rank])
        if grabbed:
            return tap("up") if cursor > rank else tap("return")
        if cursor != source:
            return tap("down" if source > cursor else "up")
        self._note(now, f"pick up {wanted[rank]} to move it to rank {rank + 1}")
        return tap("return")
