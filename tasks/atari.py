"""Shared pieces of the Atari (ALE) tasks: environment registration and emulator reads.

Importing this module registers the `ALE/...` gymnasium ids (ale-py ships the
ROMs). Oracles read the emulator through `ram(env)` and `screen_rgb(env)`;
both return copies of the current state and never change the emulator.
`StackedGreyFrames` turns grey screens into the learner's stack of small frames.
"""

from __future__ import annotations

from typing import Any

import ale_py
import cv2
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


class StackedGreyFrames(gym.Wrapper):
    """The last `stack` grey screens, each resized to `size` x `size`: (stack, size, size) uint8, oldest first.

    The same observations as gymnasium's `AtariPreprocessing(frame_skip=1, noop_max=0,
    grayscale_obs=True)` followed by `FrameStackObservation(stack)`, in a fraction of their
    time: each frame is resized with OpenCV's area interpolation, the reset frame fills the
    stack, and a step that ends the episode repeats the previous frame (as that wrapper does).
    Expects an environment with grey observations (`obs_type="grayscale"`, (210, 160) uint8).
    """

    def __init__(self, env: gym.Env, stack: int, size: int) -> None:
        super().__init__(env)
        space = env.observation_space
        if not (isinstance(space, gym.spaces.Box) and space.shape == (210, 160) and space.dtype == np.uint8):
            raise TypeError(f"expected grey Atari screens of shape (210, 160) uint8, got {space}")
        self._size = size
        self._frames: tuple[np.ndarray, ...] = (np.zeros((size, size), np.uint8),) * stack
        self.observation_space = gym.spaces.Box(0, 255, (stack, size, size), np.uint8)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict]:
        screen, info = self.env.reset(seed=seed, options=options)
        self._frames = (self._resized(screen),) * len(self._frames)
        return np.stack(self._frames), info

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        screen, reward, terminated, truncated, info = self.env.step(action)
        frame = self._frames[-1] if terminated or truncated else self._resized(screen)
        self._frames = (*self._frames[1:], frame)  # frames are never changed, so callers get fresh stacks
        return np.stack(self._frames), reward, terminated, truncated, info

    def _resized(self, screen: np.ndarray) -> np.ndarray:
        return cv2.resize(screen, (self._size, self._size), interpolation=cv2.INTER_AREA)
