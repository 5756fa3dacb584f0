"""Project-level intents: what a key press, click or gamepad control means, independent of pygame.

The input layer (``app.input``) turns pygame events into these values through
the task's key map and the app's bindings; scenes only ever see intents. Which
intents a key produces depends on the scene's ``InputContext``: the arrow keys
correct the agent while teaching but move between items in a questionnaire.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum


class InputContext(StrEnum):
    """How a scene wants keys to be read."""

    CONTROL = "control"
    """The game: action keys, feedback keys (practice and teaching)."""
    FORM = "form"
    """Questionnaires and menus: navigation, digits, confirm."""
    TEXT = "text"
    """Typing (the participant id): printable keys become text."""


Point = tuple[int, int]


@dataclass(frozen=True, slots=True)
class ActionPressed:
    """A control that names one of the task's actions went down (a correction while teaching)."""

    action: int
    control: str
    """Where it came from, e.g. ``key:left`` or ``gamepad:dpad_left`` (for records and tests)."""


@dataclass(frozen=True, slots=True)
class ActionReleased:
    """A control that names one of the task's actions went up."""

    action: int
    control: str


@dataclass(frozen=True, slots=True)
class RewardPressed:
    """Reward the last action (h = +1)."""


@dataclass(frozen=True, slots=True)
class PunishPressed:
    """Punish the last action (h = -1)."""


@dataclass(frozen=True, slots=True)
class HoldToggled:
    """Put the interaction on hold, or resume it (Sect. 3.3)."""


@dataclass(frozen=True, slots=True)
class UnsurePressed:
    """ "I don't know" went down; it lasts while held."""


@dataclass(frozen=True, slots=True)
class UnsureReleased:
    """ "I don't know" went up."""


@dataclass(frozen=True, slots=True)
class Navigate:
    """Move focus or a cursor: dx for left/right, dy for up/down (+1 = down)."""

    dx: int
    dy: int


@dataclass(frozen=True, slots=True)
class FocusNext:
    """Tab (``backward`` with Shift)."""

    backward: bool = False


@dataclass(frozen=True, slots=True)
class Choose:
    """A digit key: pick option ``number`` (1-based) of the focused item."""

    number: int


@dataclass(frozen=True, slots=True)
class Confirm:
    """Enter or Space: activate the focused element."""


@dataclass(frozen=True, slots=True)
class Cancel:
    """Escape. Never consent, never an answer."""


@dataclass(frozen=True, slots=True)
class TextTyped:
    """Printable text typed in a text context."""

    text: str


@dataclass(frozen=True, slots=True)
class Erase:
    """Backspace in a text context."""


@dataclass(frozen=True, slots=True)
class PointerPressed:
    """The primary mouse button went down at ``pos``."""

    pos: Point


@dataclass(frozen=True, slots=True)
class PointerReleased:
    """The primary mouse button went up at ``pos``."""

    pos: Point


@dataclass(frozen=True, slots=True)
class PointerMoved:
    """The mouse moved to ``pos``."""

    pos: Point


@dataclass(frozen=True, slots=True)
class PauseToggled:
    """The experimenter's pause combination (Ctrl+P by default)."""


@dataclass(frozen=True, slots=True)
class CloseRequested:
    """The window's close button (or the system's quit request)."""


Intent = (
    ActionPressed
    | ActionReleased
    | RewardPressed
    | PunishPressed
    | HoldToggled
    | UnsurePressed
    | UnsureReleased
    | Navigate
    | FocusNext
    | Choose
    | Confirm
    | Cancel
    | TextTyped
    | Erase
    | PointerPressed
    | PointerReleased
    | PointerMoved
    | PauseToggled
    | CloseRequested
)
