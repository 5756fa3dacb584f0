"""The input layer: pygame keyboard, mouse and joystick events -> project intents (``app.intents``).

Keys are named as pygame names them (lowercase: "left", "space", "r", "[4]");
the task's ``key_map`` and ``gamepad_map`` name the keys and controls of its
actions, ``KeyBindings`` and ``GamepadBindings`` those of rewards, punishments,
hold and "I don't know". Names are resolved to key codes once, here, so an
unknown key name fails at start-up with the name in the message.

Gamepads go through pygame's joystick support: buttons are named by
``GamepadBindings.button_names``, the hat as ``dpad_left`` ... (diagonals as
``dpad_up_left`` when the task maps them), axes as ``axis<i>-`` / ``axis<i>+``
beyond the dead zone. Devices are opened when they are plugged in.
"""

from __future__ import annotations

from collections.abc import Mapping

import pygame

from app.errors import BindingError
from app.intents import (
    ActionPressed,
    ActionReleased,
    Cancel,
    Choose,
    CloseRequested,
    Confirm,
    Erase,
    FocusNext,
    HoldToggled,
    InputContext,
    Intent,
    Navigate,
    PauseToggled,
    PointerMoved,
    PointerPressed,
    PointerReleased,
    PunishPressed,
    RewardPressed,
    TextTyped,
    UnsurePressed,
    UnsureReleased,
)
from app.settings import GamepadBindings, KeyBindings

_NAVIGATION = {"left": (-1, 0), "right": (1, 0), "up": (0, -1), "down": (0, 1)}
_DIGITS = {**{str(n): n for n in range(1, 10)}, **{f"[{n}]": n for n in range(1, 10)}}
_CONFIRM = ("return", "enter", "space")
_HAT_DIRECTIONS = {(-1, 0): "left", (1, 0): "right", (0, 1): "up", (0, -1): "down"}


def key_code(name: str, role: str) -> int:
    """The pygame key code of key ``name``; ``BindingError`` names the role and the bad name."""
    try:
        return pygame.key.key_code(name)
    except ValueError:
        raise BindingError(f"{role}: expected a pygame key name such as 'left', 'space' or 'r', got {name!r}") from None


def hat_controls(value: tuple[int, int], mapped: Mapping[str, int]) -> frozenset[str]:
    """The dpad controls a hat position presses: a mapped diagonal as one control, else its two directions."""
    x, y = value
    if x and y:
        vertical, horizontal = _HAT_DIRECTIONS[(0, y)], _HAT_DIRECTIONS[(x, 0)]
        diagonal = f"dpad_{vertical}_{horizontal}"
        if diagonal in mapped:
            return frozenset({diagonal})
        return frozenset({f"dpad_{vertical}", f"dpad_{horizontal}"})
    if (x, y) in _HAT_DIRECTIONS:
        return frozenset({f"dpad_{_HAT_DIRECTIONS[(x, y)]}"})
    return frozenset()


class InputLayer:
    """Translates pygame events into intents for the current scene's input context."""

    def __init__(
        self,
        key_map: Mapping[str, int],
        gamepad_map: Mapping[str, int],
        keys: KeyBindings,
        gamepad: GamepadBindings,
    ) -> None:
        self.keys = keys
        self.gamepad = gamepad
        self._action_keys = {
            key_code(name, f"action key of action {action}"): (action, name) for name, action in key_map.items()
        }
        self._feedback_keys = {key_code(name, f"{role} key"): role for role, name in keys.feedback_keys().items()}
        clash = set(self._action_keys) & set(self._feedback_keys)
        if clash:
            names = sorted(pygame.key.name(code) for code in clash)
            raise BindingError(f"expected feedback keys apart from the action keys, got {', '.join(names)} in both")
        self._pause_key = key_code(keys.pause, "pause key")
        self._gamepad_actions = dict(gamepad_map)
        self._gamepad_feedback = {control: role for role, control in gamepad.feedback_controls().items()}
        self._hats: dict[tuple[int, int], frozenset[str]] = {}
        self._axes: dict[tuple[int, int], str | None] = {}
        self._joysticks: dict[int, object] = {}

    # ------------------------------------------------------------------ public
    def translate(self, event: pygame.event.Event, context: InputContext) -> tuple[Intent, ...]:
        """The intents one pygame event stands for in ``context`` (often none)."""
        kind = event.type
        if kind in (pygame.QUIT, getattr(pygame, "WINDOWCLOSE", -1)):
            return (CloseRequested(),) if kind == pygame.QUIT else ()
        if kind == pygame.KEYDOWN:
            return self._key_down(event, context)
        if kind == pygame.KEYUP:
            return self._key_up(event, context)
        if kind == pygame.MOUSEBUTTONDOWN and event.button == 1:
            return (PointerPressed(tuple(event.pos)),)
        if kind == pygame.MOUSEBUTTONUP and event.button == 1:
            return (PointerReleased(tuple(event.pos)),)
        if kind == pygame.MOUSEMOTION:
            return (PointerMoved(tuple(event.pos)),)
        if kind == pygame.JOYDEVICEADDED:
            self._open_joystick(event.device_index)
            return ()
        if kind == pygame.JOYDEVICEREMOVED:
            return self._joystick_removed(event.instance_id, context)
        if kind in (pygame.JOYBUTTONDOWN, pygame.JOYBUTTONUP):
            control = self.gamepad.button_name(event.button)
            return self._control(control, kind == pygame.JOYBUTTONDOWN, context)
        if kind == pygame.JOYHATMOTION:
            return self._hat(_instance(event), event.hat, tuple(event.value), context)
        if kind == pygame.JOYAXISMOTION:
            return self._axis(_instance(event), event.axis, float(event.value), context)
        return ()

    # ------------------------------------------------------------------ keyboard
    def _key_down(self, event: pygame.event.Event, context: InputContext) -> tuple[Intent, ...]:
        key = event.key
        mod = getattr(event, "mod", 0)
        if key == self._pause_key and mod & pygame.KMOD_CTRL:
            return (PauseToggled(),)
        name = pygame.key.name(key)
        if name == "escape":
            return (Cancel(),)
        if context is InputContext.CONTROL:
            if key in self._action_keys:
                action, key_name = self._action_keys[key]
                return (ActionPressed(action, f"key:{key_name}"),)
            role = self._feedback_keys.get(key)
            if role is not None:
                return (_FEEDBACK_DOWN[role],)
            if name in ("return", "enter"):
                return (Confirm(),)
            if name == "tab":  # the game screens' cards and dialogs (Start, End session?) take Tab too
                return (FocusNext(backward=bool(mod & pygame.KMOD_SHIFT)),)
            return ()
        if name == "tab":
            return (FocusNext(backward=bool(mod & pygame.KMOD_SHIFT)),)
        if name in ("return", "enter"):
            return (Confirm(),)
        if context is InputContext.TEXT:
            if name == "backspace":
                return (Erase(),)
            if name in ("up", "down"):
                return (Navigate(*_NAVIGATION[name]),)
            text = getattr(event, "unicode", "")
            if text and text.isprintable() and not mod & (pygame.KMOD_CTRL | pygame.KMOD_ALT):
                return (TextTyped(text),)
            return ()
        if name in _NAVIGATION:
            return (Navigate(*_NAVIGATION[name]),)
        if name in _DIGITS:
            return (Choose(_DIGITS[name]),)
        if name == "space":
            return (Confirm(),)
        return ()

    def _key_up(self, event: pygame.event.Event, context: InputContext) -> tuple[Intent, ...]:
        if context is not InputContext.CONTROL:
            return ()
        if event.key in self._action_keys:
            action, key_name = self._action_keys[event.key]
            return (ActionReleased(action, f"key:{key_name}"),)
        if self._feedback_keys.get(event.key) == "unsure":
            return (UnsureReleased(),)
        return ()

    # ------------------------------------------------------------------ gamepad
    def _open_joystick(self, device_index: int) -> None:
        joystick = pygame.joystick.Joystick(device_index)
        self._joysticks[joystick.get_instance_id()] = joystick  # keep a reference, or no events arrive

    def _joystick_removed(self, instance_id: int, context: InputContext) -> tuple[Intent, ...]:
        self._joysticks.pop(instance_id, None)
        released: list[Intent] = []
        for key in [k for k in self._hats if k[0] == instance_id]:
            for control in self._hats.pop(key):
                released += self._control(control, False, context)
        for key in [k for k in self._axes if k[0] == instance_id]:
            control = self._axes.pop(key)
            if control:
                released += self._control(control, False, context)
        return tuple(released)

    def _hat(self, joy: int, hat: int, value: tuple[int, int], context: InputContext) -> tuple[Intent, ...]:
        before = self._hats.get((joy, hat), frozenset())
        after = hat_controls(value, self._gamepad_actions)
        self._hats[(joy, hat)] = after
        intents: list[Intent] = []
        for control in sorted(before - after):
            intents += self._control(control, False, context)
        for control in sorted(after - before):
            intents += self._control(control, True, context)
        return tuple(intents)

    def _axis(self, joy: int, axis: int, value: float, context: InputContext) -> tuple[Intent, ...]:
        zone = self.gamepad.axis_dead_zone
        after = f"axis{axis}-" if value < -zone else (f"axis{axis}+" if value > zone else None)
        before = self._axes.get((joy, axis))
        if after == before:
            return ()
        self._axes[(joy, axis)] = after
        intents: list[Intent] = []
        if before:
            intents += self._control(before, False, context)
        if after:
            intents += self._control(after, True, context)
        return tuple(intents)

    def _control(self, control: str, down: bool, context: InputContext) -> tuple[Intent, ...]:
        if context is InputContext.CONTROL:
            if control in self._gamepad_actions:
                action = self._gamepad_actions[control]
                source = f"gamepad:{control}"
                return (ActionPressed(action, source) if down else ActionReleased(action, source),)
            role = self._gamepad_feedback.get(control)
            if role is None:
                return ()
            if down:
                return (_FEEDBACK_DOWN[role],)
            return (UnsureReleased(),) if role == "unsure" else ()
        if not down:
            return ()
        if control.startswith("dpad_") and control[5:] in _NAVIGATION:
            return (Navigate(*_NAVIGATION[control[5:]]),)
        if control == "button_a":
            return (Confirm(),)
        if control == "button_b":
            return (Cancel(),)
        return ()


_FEEDBACK_DOWN: dict[str, Intent] = {
    "reward": RewardPressed(),
    "punish": PunishPressed(),
    "hold": HoldToggled(),
    "unsure": UnsurePressed(),
}


def _instance(event: pygame.event.Event) -> int:
    return int(getattr(event, "instance_id", getattr(event, "joy", 0)))
