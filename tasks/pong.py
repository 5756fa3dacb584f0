"""Atari Pong from RAM with a ball-predicting, paddle-modelling expert.

Settings and why:

- `ALE/Pong-v5` with `obs_type="ram"` (128 uint8 bytes), frameskip 4, the
  minimal action set and sticky actions 0.25 in simulated runs (the v5
  default); for people no sticky actions (they make the paddle lag more).
- Minimal action set: 0 NOOP, 1 FIRE, 2 RIGHT = paddle up, 3 LEFT = paddle
  down, 4 RIGHTFIRE = up, 5 LEFTFIRE = down (FIRE does nothing useful; the
  ball is served automatically). Keys: UP, DOWN, SPACE = FIRE, no key = NOOP.
- People decide at 10 Hz (2/3 of real game speed, leaving time to react and
  give feedback); the simulated clock is 0.1 s per decision.
- Episode cap 27,000 decisions (the v5 environments' 108,000 frames). An
  expert game lasts about 6,000-13,000 decisions; without sticky actions a
  deterministic pair of players can rally for ever, and the cap ends that.
- Simulated teacher: feedback on 10% of the steps during the first 10
  episodes (several hundred feedback per game-length episode).

The expert (`PongOracle`) predicts where the ball reaches the player's paddle
(straight-line flight with reflections off the walls) and plans the paddle.
The paddle lags the joystick: the console reads a paddle (potentiometer) that
ALE moves 5.75 screen units per frame while a direction is held, and the game
moves the drawn paddle halfway towards it every other frame. The expert keeps
an estimate of that hidden position from the executed actions (so it is
stateful and must be told them through `observe`) and corrects it from the
drawn paddle. In the last three decisions before the hit it scores every
action sequence by the probability, over sticky-action delays, of a steep
return (hitting with the paddle's top or bottom edge, which the computer
opponent rarely returns) minus three times the probability of a miss; earlier
it moves towards the nearer edge aim; while the ball flies away it waits where
a mirror-like return would arrive.

`pong_decoded` (`PONG_DECODED`, an extra task of the reproduction protocol, change 6) is the
same game with another learner observation and expert: the six RAM bytes that describe the
play (`decoded_observation`: both paddles' y, the ball's x and y, its two velocities) and a
rule of one RAM frame (`PongMarkovOracle`), whose action is a function of that observation.
`PongOracle` is not: its action depends on the paddle's hidden position, which no single frame
shows, so a memoryless learner cannot imitate it exactly (docs/results.md, Table 3's Pong checks).

Inconsistency regions (Sect. 3.2.2): "the ball is close to the player's paddle", the ball's x
(ram[49]) at or above the 75th percentile of the expert's visited states with the ball in play
(`BALL_NEAR_PADDLE` for pong, `BALL_NEAR_PADDLE_DECODED` for pong_decoded's own expert;
`bench/inconsistency_regions.py`). While no ball is in play ram[49] holds a leftover value
(mostly 52, also 0, 143 or 205), so the feature is undefined there (NaN, never inside) rather
than thresholding those values with the ball's.

RAM facts (AtariARI and probing): ram[51] player paddle y, ram[50] opponent
paddle y, ram[49] ball x, ram[54] ball y (0 while no ball is in play),
ram[56] ball y velocity and ram[58] minus its x velocity (int8, per frame).
The ball reaches the player's paddle at x = 188; it is hit if
ball y - paddle y is in -2..15 (rows), and leaves steeply (|vy| = 2) for
-2..0 and 13..15. Walls reflect at y = 45 and 206.5; the paddle spans
y = 38..203.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from functools import lru_cache
from typing import Any

import gymnasium as gym
import numpy as np

from tasks.atari import ALE_FRAMESKIP, STICKY_ACTIONS, ram, signed_byte, sticky_action_probability
from tasks.base import StateRegion, Task, key_combo

NOOP, FIRE, UP, DOWN, UP_FIRE, DOWN_FIRE = range(6)
DIRECTION = {NOOP: 0, FIRE: 0, UP: -1, DOWN: 1, UP_FIRE: -1, DOWN_FIRE: 1}
"""Paddle direction of each action (-1 up, +1 down)."""
ACTION_OF_DIRECTION = {-1: UP, 0: NOOP, 1: DOWN}

TOP_WALL, BOTTOM_WALL = 45.0, 206.5
HIT_X = 188.0
OPPONENT_X = 68.0
PADDLE_MIN, PADDLE_MAX = 38.0, 203.0
PADDLE_SPEED = 5.75
"""Hidden paddle position change per frame with a direction held (23 per decision)."""
HIT_WINDOW = (-2.0, 15.0)
STEEP_WINDOWS = ((-2.0, 0.0), (13.0, 15.0))
STEEP_AIMS = (-1.0, 14.0)
"""ball y - paddle y that aim at the middle of the two steep windows."""
PADDLE_CENTRE = 6.5
HOME = 121.0
"""Paddle y to wait at when no ball is in play."""
OBSERVATION_GAIN = 4.0 / 3.0
"""The drawn paddle closes 3/4 of its gap per decision, so a residual r means 4r/3 hidden."""


def reflect(y: float) -> float:
    """Where a ball at unfolded height y is, after reflections off the top and bottom walls."""
    span = BOTTOM_WALL - TOP_WALL
    m = (y - TOP_WALL) % (2.0 * span)
    return TOP_WALL + (m if m <= span else 2.0 * span - m)


def frames_to_meet(ball_x: float, vx: float) -> float | None:
    """Frames until the ball reaches the player's paddle (x = HIT_X): directly while it comes towards it
    (vx > 0; a whole number), via the opponent's paddle while it moves away (vx < 0); None once it has
    passed the paddle or stands still."""
    if vx > 0 and ball_x <= HIT_X:
        return max(math.ceil((HIT_X - ball_x) / vx), 1)
    if vx < 0:
        return (ball_x - OPPONENT_X) / -vx + (HIT_X - OPPONENT_X) / -vx
    return None


def read_play(r: list[int]) -> tuple[float, float, float, int, int]:
    """(player paddle y, ball x, ball y, ball y velocity, ball x velocity) from the RAM bytes `r` (a list of
    ints: cheaper to read byte by byte than an array); the velocities are int8, x's stored negated."""
    return float(r[51]), float(r[49]), float(r[54]), signed_byte(r[56]), -signed_byte(r[58])


def paddle_after(drawn: float, hidden: float, directions: Any, frames: int) -> tuple[float, float]:
    """Drawn and hidden paddle y after `frames` frames; `directions[k]` is held in decision k."""
    for f in range(frames):
        k = f // ALE_FRAMESKIP
        direction = directions[k] if k < len(directions) else 0
        hidden = min(PADDLE_MAX, max(PADDLE_MIN, hidden + PADDLE_SPEED * direction))
        if f % 2 == 0:
            drawn = math.floor((drawn + hidden) / 2.0)
    return drawn, hidden


@lru_cache(maxsize=512)
def _plan_outcomes(
    n_steps: int, last_direction: int, frames: int, sticky: float
) -> tuple[tuple[tuple[int, ...], ...], np.ndarray, np.ndarray, np.ndarray]:
    """Every direction plan of `n_steps` decisions with every sticky delay of its changes.

    Returns (plans, plan index per outcome, outcome probability, per-frame directions).
    A change of direction is delayed by d frames with probability sticky^d (1 - sticky);
    delays of two or more frames are lumped into two.
    """
    q = sticky
    delays = ((0, 1.0 - q), (1, q * (1.0 - q)), (2, q * q)) if q > 0 else ((0, 1.0),)
    plans = tuple(itertools.product((-1, 0, 1), repeat=n_steps))
    n_decisions = -(-frames // ALE_FRAMESKIP)
    rows, index, weight = [], [], []
    for i, plan in enumerate(plans):
        steps = (list(plan) + [0] * n_decisions)[:n_decisions]
        before = [last_direction, *steps[:-1]]
        changes = [k for k in range(n_decisions) if steps[k] != before[k]]
        for outcome in itertools.product(delays, repeat=len(changes)):
            per_frame = np.repeat(np.asarray(steps, dtype=float), ALE_FRAMESKIP)[:frames]
            probability = 1.0
            for k, (delay, p) in zip(changes, outcome, strict=True):
                per_frame[ALE_FRAMESKIP * k : ALE_FRAMESKIP * k + delay] = before[k]
                probability *= p
            rows.append(per_frame)
            index.append(i)
            weight.append(probability)
    return plans, np.asarray(index), np.asarray(weight), np.vstack(rows)


class PongOracle:
    """Pong expert: predicts the ball, models the lagging paddle, aims for steep returns.

    lookahead_steps: decisions before the hit in which action sequences are searched.
    miss_weight: how much a miss counts against a steep return in that search.
    press_cost: small cost per press, so that equally good plans keep still.
    """

    def __init__(self, lookahead_steps: int = 3, miss_weight: float = 3.0, press_cost: float = 0.02) -> None:
        if not 1 <= lookahead_steps <= 4:
            raise ValueError(f"expected lookahead_steps in 1..4, got {lookahead_steps!r}")
        self.lookahead_steps = lookahead_steps
        self.miss_weight = miss_weight
        self.press_cost = press_cost
        self._sticky: float | None = None
        self._hidden: float | None = None
        self._drawn = 0.0
        self._last_direction = 0

    def reset(self, env: gym.Env) -> None:
        """Forget the paddle estimate and read the emulator's sticky-action probability."""
        frameskip = getattr(env.unwrapped, "_frameskip", ALE_FRAMESKIP)
        if frameskip != ALE_FRAMESKIP:
            raise ValueError(f"PongOracle models frameskip {ALE_FRAMESKIP}; the environment has {frameskip!r}")
        self._sticky = sticky_action_probability(env)
        self._hidden = None
        self._drawn = 0.0
        self._last_direction = 0

    def observe(self, executed_action: int) -> None:
        if executed_action not in DIRECTION:
            raise ValueError(f"expected a Pong action in 0..5, got {executed_action!r}")
        self._last_direction = DIRECTION[executed_action]

    def act(self, env: gym.Env, observation: Any) -> int:
        if self._sticky is None:
            raise RuntimeError("PongOracle.act called before reset(env)")
        paddle, ball_x, ball_y, vy, vx = read_play(ram(env).tolist())
        self._update_hidden(paddle)
        frames = frames_to_meet(ball_x, vx) if ball_y != 0 else None
        if frames is not None and vx > 0:
            y_hit = reflect(ball_y + vy * frames)
            n_steps = -(-frames // ALE_FRAMESKIP)
            if n_steps <= self.lookahead_steps:
                return self._best_plan_action(paddle, y_hit, frames, n_steps)
            target = min((y_hit - aim for aim in STEEP_AIMS), key=lambda t: abs(t - self._hidden))
        elif frames is not None:
            target = reflect(ball_y + vy * frames) - PADDLE_CENTRE
        else:
            target = HOME
        # One decision moves the hidden paddle 4 * 5.75 = 23: press only if that gets closer.
        half_move = 2.0 * PADDLE_SPEED
        if target < self._hidden - half_move:
            return UP
        if target > self._hidden + half_move:
            return DOWN
        return NOOP

    def _update_hidden(self, paddle: float) -> None:
        if self._hidden is None:
            self._hidden = paddle
        else:
            predicted, hidden = paddle_after(self._drawn, self._hidden, (self._last_direction,), 4)
            if PADDLE_MIN < paddle < PADDLE_MAX:  # at the ends the drawn paddle says nothing
                hidden += OBSERVATION_GAIN * (paddle - predicted)
            self._hidden = min(PADDLE_MAX, max(PADDLE_MIN, hidden))
        self._drawn = paddle

    def _best_plan_action(self, paddle: float, y_hit: float, frames: int, n_steps: int) -> int:
        plans, index, weight, per_frame = _plan_outcomes(n_steps, self._last_direction, frames, round(self._sticky, 6))
        drawn = np.full(len(weight), paddle)
        hidden = np.full(len(weight), self._hidden)
        for f in range(frames):
            hidden = np.clip(hidden + PADDLE_SPEED * per_frame[:, f], PADDLE_MIN, PADDLE_MAX)
            if f % 2 == 0:
                drawn = np.floor((drawn + hidden) / 2.0)
        offset = y_hit - drawn
        hit = (offset >= HIT_WINDOW[0]) & (offset <= HIT_WINDOW[1])
        steep = np.zeros_like(hit)
        for lo, hi in STEEP_WINDOWS:
            steep |= (offset >= lo) & (offset <= hi)
        value = np.bincount(index, weights=weight * (steep - self.miss_weight * ~hit), minlength=len(plans))
        value -= self.press_cost * np.array([sum(map(abs, plan)) for plan in plans])
        return ACTION_OF_DIRECTION[plans[int(np.argmax(value))][0]]


class PongMarkovOracle:
    """Pong expert of one RAM frame: the drawn paddle's centre towards the ball's predicted meeting point.

    It keeps no state: its action is a function of the bytes `decoded_observation` keeps.
    dead_band: how far (screen rows) the target may lie from the paddle before it presses.
    While no ball comes towards the paddle it waits at `HOME`.
    """

    def __init__(self, dead_band: float = 8.0) -> None:
        if not dead_band >= 0:
            raise ValueError(f"expected a dead_band of 0 or more screen rows, got {dead_band!r}")
        self.dead_band = dead_band

    def reset(self, env: gym.Env) -> None:
        """Nothing to forget: the rule has no state."""

    def observe(self, executed_action: int) -> None:
        """Nothing to remember (the rule has no state); the action is only checked."""
        if executed_action not in DIRECTION:
            raise ValueError(f"expected a Pong action in 0..5, got {executed_action!r}")

    def act(self, env: gym.Env, observation: Any) -> int:
        return markov_action(*read_play(ram(env).tolist()), self.dead_band)


def markov_action(paddle: float, ball_x: float, ball_y: float, vy: float, vx: float, dead_band: float) -> int:
    """`PongMarkovOracle`'s rule: UP, DOWN or NOOP to bring the drawn paddle's y (`paddle`) within
    `dead_band` of the y that puts the paddle's centre where the ball will meet it (with wall
    bounces), or of `HOME` when no ball is in play (ball_y 0) or it has passed the paddle."""
    frames = frames_to_meet(ball_x, vx) if ball_y != 0 else None
    target = HOME if frames is None else reflect(ball_y + vy * frames) - PADDLE_CENTRE
    if target < paddle - dead_band:
        return UP
    if target > paddle + dead_band:
        return DOWN
    return NOOP


DECODED_BYTES = (51, 50, 49, 54, 56, 58)
"""RAM addresses of `decoded_observation`: player paddle y, opponent paddle y, ball x, ball y, ball y
velocity, minus ball x velocity (the last two int8)."""
_DECODED_INDEX = np.array(DECODED_BYTES)
POSITION_CENTRE, POSITION_SCALE, VELOCITY_SCALE = 128.0, 64.0, 4.0


def decoded_observation(ram_bytes: np.ndarray) -> np.ndarray:
    """The six `DECODED_BYTES` of a RAM frame (128 uint8; or frames, shape (N, 128)) as float32 of about
    unit scale: the four positions as (byte - 128) / 64, the two velocities read as int8 and divided by 4."""
    frames = np.asarray(ram_bytes)
    if frames.shape[-1:] != (128,) or frames.ndim > 2 or frames.dtype != np.uint8:
        raise ValueError(f"expected 128 RAM bytes (uint8) or (N, 128) of them, got shape {frames.shape} of {frames.dtype}")
    chosen = frames[..., _DECODED_INDEX]
    positions = (chosen[..., :4].astype(np.float32) - POSITION_CENTRE) / POSITION_SCALE
    velocities = chosen[..., 4:].view(np.int8).astype(np.float32) / VELOCITY_SCALE
    return np.concatenate([positions, velocities], axis=-1)


class DecodedPongObservation(gym.ObservationWrapper):
    """Pong's RAM observations replaced by `decoded_observation` (float32, shape (6,))."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        low = np.array([-POSITION_CENTRE / POSITION_SCALE] * 4 + [-128 / VELOCITY_SCALE] * 2, np.float32)
        high = np.array([127 / POSITION_SCALE] * 4 + [127 / VELOCITY_SCALE] * 2, np.float32)
        self.observation_space = gym.spaces.Box(low, high, dtype=np.float32)

    def observation(self, observation: np.ndarray) -> np.ndarray:
        return decoded_observation(observation)


def ball_x_in_play(env: gym.Env, observation: Any) -> float:
    """The ball's x (RAM byte 49; the player's paddle is at 188, on the right), NaN while no ball is in play."""
    ram_bytes = ram(env)
    return float(ram_bytes[49]) if ram_bytes[54] != 0 else math.nan


BALL_NEAR_PADDLE_THRESHOLD = 157
"""ram[49] at the 75th percentile of PongOracle's visited states with the ball in play; measured by
bench/inconsistency_regions.py (the first 20,000 decisions from seeds 0, 1, ...; ball in play at 96.3% of
them): 25.3% of the in-play states and 24.4% of all states inside."""
BALL_NEAR_PADDLE_DECODED_THRESHOLD = 158
"""The same for pong_decoded's PongMarkovOracle (ball in play at 80.0% of its 20,000 decisions, as it misses
more): 24.8% of the in-play states and 19.9% of all states inside."""

BALL_NEAR_PADDLE = StateRegion(
    name="ball_near_paddle",
    description="the ball is close to the player's paddle",
    feature=ball_x_in_play,
    threshold=BALL_NEAR_PADDLE_THRESHOLD,
    above=True,
    share=0.244,
)
"""Pong's inconsistency region: the ball in play with x at or above BALL_NEAR_PADDLE_THRESHOLD."""
BALL_NEAR_PADDLE_DECODED = StateRegion(
    name="ball_near_paddle",
    description="the ball is close to the player's paddle",
    feature=ball_x_in_play,
    threshold=BALL_NEAR_PADDLE_DECODED_THRESHOLD,
    above=True,
    share=0.199,
)
"""pong_decoded's inconsistency region, measured with its own expert."""

PONG = Task(
    name="pong",
    env_id="ALE/Pong-v5",
    env_kwargs={
        "obs_type": "ram",
        "frameskip": ALE_FRAMESKIP,
        "repeat_action_probability": STICKY_ACTIONS,
        "full_action_space": False,
    },
    people_env_kwargs={"repeat_action_probability": 0.0},
    observation_kind="ram",
    action_names=("stay", "fire", "up", "down", "up+fire", "down+fire"),
    key_map={
        "up": UP,
        "down": DOWN,
        "space": FIRE,
        key_combo("space", "up"): UP_FIRE,
        key_combo("space", "down"): DOWN_FIRE,
    },
    gamepad_map={
        "dpad_up": UP,
        "dpad_down": DOWN,
        "axis1-": UP,
        "axis1+": DOWN,
        "button_a": FIRE,
    },
    noop_action=NOOP,
    decision_rate_hz=10.0,
    max_episode_steps=27_000,
    oracle_factory=PongOracle,
    feedback_rate=0.1,
    feedback_episodes=10,
    description="Play Pong against the computer (right paddle, green): first to 21 points wins.",
    instructions=(
        "UP and DOWN move your paddle; no key keeps it still. The paddle lags a little behind "
        "the keys. Hitting the ball with the paddle's edge sends it off at a steep angle."
    ),
    inconsistency_region=BALL_NEAR_PADDLE,
)

PONG_DECODED = dataclasses.replace(
    PONG,
    name="pong_decoded",
    observation_kind="state",
    wrappers=(DecodedPongObservation,),
    oracle_factory=PongMarkovOracle,
    inconsistency_region=BALL_NEAR_PADDLE_DECODED,
)
"""Pong with the six decoded RAM bytes as the learner's observation and `PongMarkovOracle` as the
expert (protocol change 6); everything else as `PONG`."""
