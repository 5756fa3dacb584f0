"""The input layer: keys, mouse and gamepad become intents through the task's maps and the bindings."""

import pygame
import pytest

from app.errors import BindingError
from app.input import InputLayer, hat_controls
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
    Navigate,
    PauseToggled,
    PointerPressed,
    PunishPressed,
    RewardPressed,
    TextTyped,
    UnsurePressed,
    UnsureReleased,
)
from app.settings import GamepadBindings, KeyBindings

CONTROL, FORM, TEXT = InputContext.CONTROL, InputContext.FORM, InputContext.TEXT


def key(kind, name, mod=0, text=""):
    return pygame.event.Event(kind, key=pygame.key.key_code(name), mod=mod, unicode=text, scancode=0)


@pytest.fixture
def layer(display, line_task):
    return InputLayer(line_task.key_map, line_task.gamepad_map, KeyBindings(), GamepadBindings())


def test_action_keys_correct_while_teaching_and_navigate_in_forms(layer):
    assert layer.translate(key(pygame.KEYDOWN, "left"), CONTROL) == (ActionPressed(2, "key:left"),)
    assert layer.translate(key(pygame.KEYUP, "left"), CONTROL) == (ActionReleased(2, "key:left"),)
    assert layer.translate(key(pygame.KEYDOWN, "left"), FORM) == (Navigate(-1, 0),)
    assert layer.translate(key(pygame.KEYDOWN, "down"), FORM) == (Navigate(0, 1),)
    assert layer.translate(key(pygame.KEYUP, "left"), FORM) == ()


def test_feedback_keys_are_the_authors_r_and_f_plus_hold_and_unsure(layer):
    assert layer.translate(key(pygame.KEYDOWN, "r"), CONTROL) == (RewardPressed(),)
    assert layer.translate(key(pygame.KEYDOWN, "f"), CONTROL) == (PunishPressed(),)
    assert layer.translate(key(pygame.KEYDOWN, "h"), CONTROL) == (HoldToggled(),)
    assert layer.translate(key(pygame.KEYDOWN, "u"), CONTROL) == (UnsurePressed(),)
    assert layer.translate(key(pygame.KEYUP, "u"), CONTROL) == (UnsureReleased(),)
    assert layer.translate(key(pygame.KEYUP, "r"), CONTROL) == ()


def test_escape_is_cancel_and_ctrl_p_pauses_in_every_context(layer):
    for context in (CONTROL, FORM, TEXT):
        assert layer.translate(key(pygame.KEYDOWN, "escape"), context) == (Cancel(),)
        assert layer.translate(key(pygame.KEYDOWN, "p", mod=pygame.KMOD_LCTRL), context) == (PauseToggled(),)
    assert layer.translate(key(pygame.KEYDOWN, "p", text="p"), TEXT) == (TextTyped("p"),)
    assert layer.translate(pygame.event.Event(pygame.QUIT), FORM) == (CloseRequested(),)


def test_forms_take_digits_tab_and_enter_and_text_fields_take_text(layer):
    assert layer.translate(key(pygame.KEYDOWN, "3"), FORM) == (Choose(3),)
    assert layer.translate(key(pygame.KEYDOWN, "[5]"), FORM) == (Choose(5),)
    assert layer.translate(key(pygame.KEYDOWN, "tab", mod=pygame.KMOD_LSHIFT), FORM) == (FocusNext(True),)
    assert layer.translate(key(pygame.KEYDOWN, "return"), FORM) == (Confirm(),)
    assert layer.translate(key(pygame.KEYDOWN, "space"), FORM) == (Confirm(),)
    assert layer.translate(key(pygame.KEYDOWN, "a", text="A"), TEXT) == (TextTyped("A"),)
    assert layer.translate(key(pygame.KEYDOWN, "backspace"), TEXT) == (Erase(),)
    click = pygame.event.Event(pygame.MOUSEBUTTONDOWN, pos=(10, 20), button=1)
    assert layer.translate(click, FORM) == (PointerPressed((10, 20)),)
    assert layer.translate(pygame.event.Event(pygame.MOUSEBUTTONDOWN, pos=(1, 1), button=3), FORM) == ()


def test_gamepad_buttons_hat_and_axes_follow_the_task_map(layer):
    button = pygame.event.Event(pygame.JOYBUTTONDOWN, instance_id=0, button=0)  # button_a: stay
    assert layer.translate(button, CONTROL) == (ActionPressed(0, "gamepad:button_a"),)
    rb = pygame.event.Event(pygame.JOYBUTTONDOWN, instance_id=0, button=5)  # button_rb: reward
    assert layer.translate(rb, CONTROL) == (RewardPressed(),)
    hat = pygame.event.Event(pygame.JOYHATMOTION, instance_id=0, hat=0, value=(1, 0))
    assert layer.translate(hat, CONTROL) == (ActionPressed(1, "gamepad:dpad_right"),)
    centre = pygame.event.Event(pygame.JOYHATMOTION, instance_id=0, hat=0, value=(0, 0))
    assert layer.translate(centre, CONTROL) == (ActionReleased(1, "gamepad:dpad_right"),)
    small = pygame.event.Event(pygame.JOYAXISMOTION, instance_id=0, axis=0, value=-0.3)
    assert layer.translate(small, CONTROL) == ()
    full = pygame.event.Event(pygame.JOYAXISMOTION, instance_id=0, axis=0, value=-0.9)
    assert layer.translate(full, CONTROL) == (ActionPressed(2, "gamepad:axis0-"),)
    back = pygame.event.Event(pygame.JOYAXISMOTION, instance_id=0, axis=0, value=0.1)
    assert layer.translate(back, CONTROL) == (ActionReleased(2, "gamepad:axis0-"),)
    assert layer.translate(hat, FORM) == (Navigate(1, 0),)


def test_a_mapped_diagonal_is_one_control_and_an_unmapped_one_is_two():
    assert hat_controls((-1, 1), {"dpad_up_left": 2}) == {"dpad_up_left"}
    assert hat_controls((1, -1), {}) == {"dpad_down", "dpad_right"}
    assert hat_controls((0, 0), {}) == frozenset()


def test_bindings_that_clash_or_do_not_exist_fail_at_start_up(display, line_task):
    with pytest.raises(BindingError, match="reward key 'left' is also an action key of task 'line'"):
        KeyBindings(reward="left").check_against("line", line_task.key_map)
    with pytest.raises(BindingError, match="expected distinct feedback keys, got 'r' for both reward and punish"):
        KeyBindings(punish="r").check_against("line", line_task.key_map)
    with pytest.raises(BindingError, match="expected a pygame key name such as 'left', 'space' or 'r', got 'rr'"):
        InputLayer(line_task.key_map, {}, KeyBindings(reward="rr"), GamepadBindings())
    with pytest.raises(BindingError, match="gamepad reward control 'button_a' is also an action control"):
        GamepadBindings(reward="button_a").check_against("line", line_task.gamepad_map)
