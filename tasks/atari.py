"""Shared pieces of the Atari (ALE) tasks: environment registration and emulator reads.

Importing this module registers the `ALE/...` gymnasium ids (ale-py ships the
ROMs). Oracles read the emulator through `ram(env)` and `screen_rgb(env)`;
both return copies of the current state and never change the emulator.
"""

from __future__ import annotations

import ale_py
import gymnasium as gym
import numpy as np

gym.register_envs(ale_py)

ALE_FRAMESKIP = 4
"""Emulator frames per decision for every Atari task (as the v5 environments and the authors)."""
STICKY_ACTIONS = 0.25
"""`repeat_action_probability` of the v5 environments (Machado et al.), used in simulated runs."""


def ale_interface(env: gym.Env) -> ale_py.ALEInterface:
    """The emulator behind `env` (any stack of wrappers around an `AtariEnv`)."""
    base = env.unwrapped
    ale = getattr(base, "ale", None)
    if ale is None:
        raise TypeError(f"expected an ALE environment (with .unwrapped.ale), got {type(base).__name__}")
    return ale


def ram(env: gym.Env) -> np.ndarray:
    """The 128 bytes of console RAM (uint8) of the current state."""
    return ale_interface(env).getRAM()


def screen_rgb(env: gym.Env) -> np.ndarray:
    """The current screen as a (210, 160, 3) uint8 RGB array (the last emulated frame)."""
    return ale_interface(env).getScreenRGB()


def sticky_action_probability(env: gym.Env) -> float:
    """The emulator's `repeat_action_probability` (per frame)."""
    return float(ale_interface(env).getFloat("repeat_action_probability"))


def signed_byte(value: int) -> int:
    """A RAM byte read as two's-complement int8 (-128..127)."""
    value = int(value)
    return value - 256 if value > 127 else value


def bcd(value: int) -> int:
    """A RAM byte holding two binary-coded decimal digits, as an int (0x20 -> 20)."""
    value = int(value)
    return 10 * (value >> 4) + (value & 0x0F)
