"""Settings of the desktop application as frozen dataclasses, parsed only at the entry point (``app.cli``).

``AppSettings`` groups what the window looks like (``DisplaySettings``), which
keys and gamepad controls give feedback (``KeyBindings``, ``GamepadBindings``),
how time passes (``RunSettings``: real time or a stepped clock, a time scale, a
frame limit), how the live teaching loop behaves (``LiveSettings``) and, for
headless runs, the scripted participant (``ScriptSettings``).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal, get_args

from app.errors import AppError, BindingError
from common.checks import (
    require_at_least,
    require_fractions,
    require_in,
    require_int,
    require_optional_int,
    require_positive,
)
from session.humanlike import HumanLikeSettings
from session.live.plan import LiveTeachingSettings
from session.scripted import TappingSettings
from study_protocol.texts import StudyTexts

ClockKind = Literal["wall", "stepped"]
ScriptStyle = Literal["human_like", "tapping", "closed_loop"]
SCRIPT_STYLES: tuple[str, ...] = get_args(ScriptStyle)


@dataclass(frozen=True)
class DisplaySettings:
    """The window."""

    width: int = 1280
    """Logical width in pixels; every scene lays itself out for this size."""
    height: int = 720
    """Logical height in pixels."""
    fps: float = 60.0
    """Display frames per second (the decision rate is separate, see ``LiveSettings``)."""
    fullscreen: bool = False
    """Scale the logical window to the whole screen."""
    title: str = "ICREATe"
    """Window caption."""

    def __post_init__(self) -> None:
        require_int(self.width, "width", minimum=960, error=AppError)
        require_int(self.height, "height", minimum=600, error=AppError)
        require_in(self.fps, "fps", 10, 240, error=AppError)

    @property
    def size(self) -> tuple[int, int]:
        """(width, height)."""
        return (self.width, self.height)

    @property
    def frame_budget_s(self) -> float:
        """Seconds per display frame (1 / fps)."""
        return 1.0 / self.fps


@dataclass(frozen=True)
class KeyBindings:
    """Keys (pygame key names, lowercase) of the feedback that does not name an action.

    The actions' keys come from the task (``Task.key_map``); the authors used R to
    reward and F to punish.
    """

    reward: str = "r"
    """Reward the last action (h = +1)."""
    punish: str = "f"
    """Punish the last action (h = -1)."""
    hold: str = "h"
    """Toggle "on hold": no passive rewarding while the teacher is busy (Sect. 3.3)."""
    unsure: str = "u"
    """"I don't know": suspends passive rewarding while held (Sect. 3.3)."""
    pause: str = "p"
    """With Ctrl: the experimenter pauses and resumes."""

    def feedback_keys(self) -> dict[str, str]:
        """Role -> key name of the four feedback keys."""
        return {"reward": self.reward, "punish": self.punish, "hold": self.hold, "unsure": self.unsure}

    def check_against(self, task_name: str, key_map: Mapping[str, int]) -> None:
        """Refuse a feedback key that is also one of the task's action keys, or a key used for two roles."""
        seen: dict[str, str] = {}
        for role, key in self.feedback_keys().items():
            if key in seen:
                raise BindingError(f"expected distinct feedback keys, got {key!r} for both {seen[key]} and {role}")
            seen[key] = role
            if key in key_map:
                raise BindingError(
                    f"the {role} key {key!r} is also an action key of task {task_name!r} "
                    f"(action keys: {', '.join(key_map)}); choose another key"
                )


@dataclass(frozen=True)
class GamepadBindings:
    """Gamepad controls of the feedback that does not name an action; the task maps the others."""

    reward: str = "button_rb"
    punish: str = "button_lb"
    hold: str = "button_start"
    unsure: str = "button_back"
    button_names: tuple[str, ...] = (
        "button_a",
        "button_b",
        "button_x",
        "button_y",
        "button_lb",
        "button_rb",
        "button_back",
        "button_start",
        "button_guide",
        "button_ls",
        "button_rs",
    )
    """Names of joystick buttons 0, 1, 2, ... (the common XInput layout); later buttons are ``button_<n>``."""
    axis_dead_zone: float = 0.5
    """An axis counts as pressed (``axis<i>-`` / ``axis<i>+``) beyond this deflection."""

    def __post_init__(self) -> None:
        require_in(self.axis_dead_zone, "axis_dead_zone", 0.05, 0.95, error=AppError)

    def feedback_controls(self) -> dict[str, str]:
        """Role -> control name of the four feedback controls."""
        return {"reward": self.reward, "punish": self.punish, "hold": self.hold, "unsure": self.unsure}

    def button_name(self, index: int) -> str:
        """The control name of joystick button ``index``."""
        return self.button_names[index] if 0 <= index < len(self.button_names) else f"button_{index}"

    def check_against(self, task_name: str, gamepad_map: Mapping[str, int]) -> None:
        """Refuse a feedback control that the task also maps to an action."""
        for role, control in self.feedback_controls().items():
            if control in gamepad_map:
                raise BindingError(
                    f"the gamepad {role} control {control!r} is also an action control of task {task_name!r}; "
                    "choose another control"
                )


@dataclass(frozen=True)
class RunSettings:
    """How time passes and when the program stops."""

    clock: ClockKind = "wall"
    """"wall": real time, frames paced at ``fps``; "stepped": every frame advances a fixed time, unpaced."""
    time_scale: float = 1.0
    """App seconds per real second (wall clock) or per ``1/fps`` of a frame (stepped clock)."""
    frame_limit: int | None = None
    """Stop after this many frames (as an interruption: the current phase is resumed later)."""
    headless: bool = False
    """SDL's dummy video and audio drivers: no window, the real application code."""

    def __post_init__(self) -> None:
        if self.clock not in get_args(ClockKind):
            raise AppError(f"clock must be 'wall' or 'stepped', got {self.clock!r}")
        require_in(self.time_scale, "time_scale", 0, 1000, open_low=True, error=AppError)
        require_optional_int(self.frame_limit, "frame_limit", minimum=1, error=AppError)


_TEACHING = LiveTeachingSettings()
"""The live session's own defaults, which the app's take."""


@dataclass(frozen=True)
class LiveSettings:
    """The live teaching loop (``AppSettings.teaching_settings`` hands a session what it needs of it)."""

    decision_rate_hz: float | None = None
    """Decisions per second; None takes the study's setting, else the task's rate for people."""
    evaluation_episodes: int = _TEACHING.evaluation_episodes
    """Episodes of the final policy without feedback after each teaching session, off screen."""
    evaluation_max_steps: int | None = _TEACHING.evaluation_max_steps
    """Cap of an evaluation episode in decisions; None keeps the task's episode cap."""
    episode_pause_s: float = _TEACHING.episode_pause_s
    """Pause between episodes (session time), so that a new run does not surprise the teacher."""
    max_catch_up: int | None = None
    """Most decisions run in one frame after a stall; None derives it from the rates
    (``session.live.plan.catch_up_decisions``)."""
    store_observations: bool = True
    """Keep every decision's observation in the store (zlib-compressed when large)."""
    learner_overrides: tuple[tuple[str, Any], ...] = ()
    """``learner.LearnerSettings`` overrides for pilots and tests; recorded with every session."""
    feedback_flash_s: float = 0.7
    """How long the discreet confirmation of a feedback stays on screen (session time)."""

    def __post_init__(self) -> None:
        if self.decision_rate_hz is not None:
            require_in(self.decision_rate_hz, "decision_rate_hz", 0, 60, open_low=True, error=AppError)
        require_int(self.evaluation_episodes, "evaluation_episodes", minimum=0, error=AppError)
        require_optional_int(self.evaluation_max_steps, "evaluation_max_steps", minimum=1, error=AppError)
        require_at_least(self.episode_pause_s, "episode_pause_s", 0.0, error=AppError)
        require_optional_int(self.max_catch_up, "max_catch_up", minimum=1, error=AppError)


_TAPPING = TappingSettings()
"""The scripted participant's own defaults (``session.scripted``), which the app's take."""


@dataclass(frozen=True)
class ScriptSettings:
    """The scripted participant of headless runs (``app.scripted``).

    Two styles of teaching: ``human_like`` (``session.HumanLikeParticipant``: it holds
    correction keys over stretches and taps evaluations, with ``human_like_settings``)
    and ``tapping`` (``session.ScriptedTeacher``: one tapped key per look, with the
    chances below). ``mistake_rate`` is shared by both; the practice, the forms and
    the other screens are the same in both.
    """

    seed: int = 0
    """Seed of every random choice of the script (reaction times, answers, mistakes)."""
    style: ScriptStyle = "human_like"
    """How it teaches: ``human_like`` (held corrections, tapped evaluations), ``tapping`` (one tap per look) or
    ``closed_loop`` (``session.ClosedLoopParticipant``, a style drawn from ``session.participant.POPULATION`` with
    the script's seed: it watches the game while it holds a key and lets go when the turn is done)."""
    mistake_rate: float = _TAPPING.mistake_rate
    """Share of the feedback that is wrong (a wrong correction, or a flipped evaluation), in either style."""
    human_like: HumanLikeSettings | None = None
    """The human-like style's chances and times (None: the defaults, with ``mistake_rate``); see ``human_like_settings``."""
    feedback_probability: float = _TAPPING.feedback_probability
    """Chance of giving feedback at a look at the game when the agent does not ask; tapping style."""
    query_feedback_probability: float = _TAPPING.query_feedback_probability
    """Chance of giving feedback at a look at the game while the smiley is shown; tapping style."""
    correction_share: float = _TAPPING.correction_share
    """Share of corrections (the rest are rewards and punishments); tapping style."""
    reaction_shape: float = _TAPPING.reaction_shape
    """Gamma shape of the reaction time (TAMER's Gamma(2, 0.28) s model), outside the human-like teaching."""
    reaction_scale: float = _TAPPING.reaction_scale
    """Gamma scale of the reaction time in seconds."""
    minimum_reaction_s: float = _TAPPING.minimum_reaction_s
    """No person reacts faster than this (the human-like teaching has its own reaction times)."""
    hold_probability: float = _TAPPING.hold_probability
    """Chance per look of putting the interaction on hold for a few seconds; tapping style."""
    unsure_probability: float = _TAPPING.unsure_probability
    """Chance per look of pressing "I don't know"; tapping style."""
    mouse_share: float = 0.6
    """Share of form answers given with the mouse (the rest with the keyboard)."""
    review_change_probability: float = 0.3
    """Chance of changing one answer from the review page before submitting."""
    reading_s: float = 1.5
    """Time spent reading a screen of text before acting."""
    decline_consent: bool = False
    """Select "I do not agree" on the consent form (``--script-decline-consent``: the path of a person who declines)."""

    def __post_init__(self) -> None:
        shares = (
            "mistake_rate",
            "feedback_probability",
            "query_feedback_probability",
            "correction_share",
            "hold_probability",
            "unsure_probability",
            "mouse_share",
            "review_change_probability",
        )
        require_fractions(self, shares, error=AppError)
        require_positive(self.reaction_shape, "reaction_shape", error=AppError)
        require_positive(self.reaction_scale, "reaction_scale", error=AppError)
        require_at_least(self.minimum_reaction_s, "minimum_reaction_s", 0.0, error=AppError)
        require_at_least(self.reading_s, "reading_s", 0.0, error=AppError)
        if self.style not in SCRIPT_STYLES:
            raise AppError(f"script style must be one of {', '.join(SCRIPT_STYLES)}, got {self.style!r}")
        if self.human_like is not None:
            if not isinstance(self.human_like, HumanLikeSettings):
                raise AppError(f"human_like must be None or HumanLikeSettings, got {type(self.human_like).__name__}")
            if self.human_like.mistake_rate != self.mistake_rate:
                raise AppError(
                    f"human_like.mistake_rate must equal the script's mistake_rate ({self.mistake_rate:g}), "
                    f"got {self.human_like.mistake_rate!r}"
                )

    @property
    def human_like_settings(self) -> HumanLikeSettings:
        """The human-like style's settings, with the script's ``mistake_rate``."""
        return self.human_like if self.human_like is not None else HumanLikeSettings(mistake_rate=self.mistake_rate)


@dataclass(frozen=True)
class AppSettings:
    """Everything the application is configured with besides the study itself."""

    display: DisplaySettings = field(default_factory=DisplaySettings)
    keys: KeyBindings = field(default_factory=KeyBindings)
    gamepad: GamepadBindings = field(default_factory=GamepadBindings)
    run: RunSettings = field(default_factory=RunSettings)
    live: LiveSettings = field(default_factory=LiveSettings)
    script: ScriptSettings | None = None
    """Run with the scripted participant instead of a person at the keyboard."""
    screenshot_dir: Path | None = None
    """Save the first frame of every new screen (``Scene.screenshot_tags``) as PNG here."""
    screenshot_after_frames: int = 1
    """Take a screen's picture once it has been shown for this many frames."""
    texts: StudyTexts = field(default_factory=StudyTexts)
    """The participant-facing templates: the built-in ones, or the study's own files (``study_protocol.texts``)."""

    def teaching_settings(self) -> LiveTeachingSettings:
        """What a live teaching session takes of these settings (``session.live.plan.live_teaching_plan``)."""
        live = self.live
        return LiveTeachingSettings(
            fps=self.display.fps,
            time_scale=self.run.time_scale,
            stepped_clock=self.run.clock == "stepped",
            evaluation_episodes=live.evaluation_episodes,
            evaluation_max_steps=live.evaluation_max_steps,
            episode_pause_s=live.episode_pause_s,
            max_catch_up=live.max_catch_up,
            learner_overrides=live.learner_overrides,
        )
