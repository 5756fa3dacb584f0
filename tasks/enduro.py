"""Atari Enduro from pixels (four stacked 84x84 grey frames) with a screen-reading expert.

Settings and why:

- `ALE/Enduro-v5` with frameskip 4, the minimal action set and sticky
  actions 0.25 in simulated runs (the v5 default), none for people.
- Learner observation (the paper: "screen images ... the last four frames"):
  `tasks.atari.StackedGreyFrames(4, 84)` on the frameskip-4 environment, the
  observations of gymnasium's `AtariPreprocessing(frame_skip=1, noop_max=0,
  screen_size=84, grayscale_obs=True)` then `FrameStackObservation(4)` at a
  fraction of their cost: a uint8 array of shape (4, 84, 84), oldest frame
  first, channels first, values 0..255 (not scaled). Each frame is the last
  emulated frame of its decision, resized with OpenCV's area interpolation;
  there is no max-pooling over skipped frames (the native frameskip is about
  twice as fast as skipping in Python), and no random no-ops at reset (sticky
  actions already vary the episodes). The environment is created with
  `obs_type="grayscale"`: the wrapper resizes the environment's own grey screens.
- Actions (minimal set): 0 NOOP, 1 FIRE = accelerate, 2 RIGHT, 3 LEFT,
  4 DOWN = brake, 5 DOWNRIGHT, 6 DOWNLEFT, 7 RIGHTFIRE, 8 LEFTFIRE. Keys: UP
  accelerates, DOWN brakes, LEFT/RIGHT steer; held together, UP+LEFT,
  UP+RIGHT, DOWN+LEFT, DOWN+RIGHT give the combined actions.
- People decide at 10 Hz (2/3 of real game speed); the simulated clock is
  0.1 s per decision. Episode cap 27,000 decisions (the v5 environments'
  108,000 frames); the game itself ends a day (3,328 decisions) when its
  quota of passed cars is not met.
- Simulated teacher: feedback on 10% of the steps during the first 80
  episodes (the paper's learners converge within 45-120 episodes, Table 4).

Inconsistency region (`FAST_CAR`, Sect. 3.2.2): "the car drives fast", the speed (RAM byte 22,
0 at a standstill) at or above the 75th percentile of the expert's visited states
(`bench/inconsistency_regions.py`). The speed is not saturated: the expert accelerates all
the time but hits cars often enough (the speed drops to 6 and builds up again) that it is at
its maximum (120) in about 0.2% of its decisions, and a person sees it as how fast the road
and the other cars move.

The expert (`EnduroOracle`) always accelerates and steers from the RGB
screen: per row of the road area the background is the row's most common
colour, the outermost other pixels are the road edges, and the remaining
pixels form blobs (cars). The player's car is the wide blob in the rows
139-150 nearest to where it was. Every other car, from this decision and the
previous one (cars flicker), is projected onto the player's row by its
relative position between the road edges at its own row, weighted by
1 / (1 + rows ahead / 12); the expert steers to the position (in 1-pixel
steps across the road) with the least weighted overlap, plus a small cost
for moving.
"""

from __future__ import annotations

from typing import Any

import cv2
import gymnasium as gym
import numpy as np

from tasks.atari import ALE_FRAMESKIP, STICKY_ACTIONS, StackedGreyFrames, ram, screen_rgb
from tasks.base import StateRegion, Task, key_combo

NOOP, FIRE, RIGHT, LEFT, DOWN, DOWN_RIGHT, DOWN_LEFT, RIGHT_FIRE, LEFT_FIRE = range(9)

ROAD_ROWS = (52, 155)
"""Screen rows of the road area (horizon to dashboard)."""
ROAD_COL0 = 8
"""First screen column of the playfield (columns 0-7 are the black border)."""
PLAYER_ROWS = (139, 150)
"""Screen rows the player's car occupies."""
FRAME_STACK = 4
SCREEN_SIZE = 84


class RoadScene:
    """The road edges per row and the blobs (cars) found in one RGB screen.

    Coordinates are relative to the road area: row 0 is screen row 52, column 0
    is screen column 8. `left`/`right` are NaN where a row shows no edges.
    `blobs` are (x, y, width, height) boxes.
    """

    __slots__ = ("blobs", "left", "right")

    def __init__(self, rgb: np.ndarray) -> None:
        if rgb.shape != (210, 160, 3):
            raise ValueError(f"expected an Atari RGB screen of shape (210, 160, 3), got {rgb.shape}")
        packed = packed_colours(rgb[ROAD_ROWS[0] : ROAD_ROWS[1], ROAD_COL0:])
        width = packed.shape[1]
        # The background covers most of every row, so the row's median colour is the background.
        background = np.partition(packed, width // 2, axis=1)[:, width // 2]
        mask = packed != background[:, None]
        has_edges = np.count_nonzero(mask, axis=1) >= 2
        first = np.argmax(mask, axis=1)
        last = width - 1 - np.argmax(mask[:, ::-1], axis=1)
        self.left = np.where(has_edges, first, np.nan)
        self.right = np.where(has_edges, last, np.nan)
        self.blobs = car_boxes(without_edges(mask & has_edges[:, None], first, last))


def packed_colours(rgb: np.ndarray) -> np.ndarray:
    """Each pixel's colour as one uint32, ordered as R << 16 | G << 8 | B (plus a constant alpha byte)."""
    # BGRA bytes read as a little-endian uint32 are (255 << 24) | R << 16 | G << 8 | B: one fast OpenCV pass.
    return cv2.cvtColor(rgb, cv2.COLOR_RGB2BGRA).view(np.uint32)[..., 0]


def without_edges(mask: np.ndarray, first: np.ndarray, last: np.ndarray) -> np.ndarray:
    """`mask` (changed in place) without the two outermost pixels at each end of every row."""
    rows = np.arange(mask.shape[0])
    last_col = mask.shape[1] - 1
    for cols in (first, np.minimum(first + 1, last_col), last, np.maximum(last - 1, 0)):
        mask[rows, cols] = False
    return mask


def car_boxes(cars: np.ndarray) -> list[tuple[int, int, int, int]]:
    """(x, y, width, height) of every 8-connected blob of at least two pixels, in OpenCV's label order."""
    occupied = np.flatnonzero(cars.any(axis=1))
    if len(occupied) == 0:
        return []
    # Labelling only the rows with blobs is faster; an even first row keeps OpenCV's 2x2-block label order.
    top = int(occupied[0]) & ~1
    n, _, stats, _ = cv2.connectedComponentsWithStats(cars[top : occupied[-1] + 1].view(np.uint8), connectivity=8)
    boxes = stats[1:n]
    boxes = boxes[boxes[:, 4] >= 2, :4]
    boxes[:, 1] += top
    return [tuple(box) for box in boxes.tolist()]


class EnduroOracle:
    """Enduro expert over the RGB screen: accelerate always, steer to the freest spot."""

    def __init__(
        self,
        margin: float = 7.0,
        look_ahead_rows: int = 70,
        proximity_rows: float = 12.0,
        move_cost: float = 0.05,
        tolerance: float = 2.0,
    ) -> None:
        self.margin = margin
        self.look_ahead_rows = look_ahead_rows
        self.proximity_rows = proximity_rows
        self.move_cost = move_cost
        self.tolerance = tolerance
        self._ready = False
        self._player_x: float | None = None
        self._previous_cars: list[tuple[int, int, int, int]] = []

    def reset(self, env: gym.Env) -> None:
        """Forget the player's position and the cars of the previous decision."""
        self._ready = True
        self._player_x = None
        self._previous_cars = []

    def observe(self, executed_action: int) -> None:
        """Nothing to remember: the car's position is read from the screen."""
        if not 0 <= int(executed_action) < 9:
            raise ValueError(f"expected an Enduro action in 0..8, got {executed_action!r}")

    def act(self, env: gym.Env, observation: Any) -> int:
        if not self._ready:
            raise RuntimeError("EnduroOracle.act called before reset(env)")
        scene = RoadScene(screen_rgb(env))
        rows = np.arange(len(scene.left))
        seen = ~np.isnan(scene.left) & (scene.right - scene.left > 4)
        if seen.sum() < 5:
            return FIRE
        left = np.interp(rows, rows[seen], scene.left[seen])
        right = np.interp(rows, rows[seen], scene.right[seen])
        top, bottom = PLAYER_ROWS[0] - ROAD_ROWS[0], PLAYER_ROWS[1] - ROAD_ROWS[0]
        player_row = (top + bottom) // 2
        left, right = left.tolist(), right.tolist()  # Python floats: faster to index one by one
        player, cars = self._find_player(scene.blobs, top, bottom, left[player_row], right[player_row])
        half_width = (player[2] / 2.0 if player else 8.0) + self.margin
        intervals = self._car_intervals(cars + self._previous_cars, left, right, player_row)
        self._previous_cars = cars
        lo, hi = left[player_row] + half_width, right[player_row] - half_width
        if hi <= lo or self._player_x is None:
            return FIRE
        centres = np.arange(lo, hi + 0.5, 1.0)
        cost = self.move_cost * np.abs(centres - self._player_x)
        for overlap in weighted_overlaps(centres, half_width, intervals):  # car by car: the same rounding
            cost += overlap
        goal = centres[int(np.argmin(cost))]
        if goal > self._player_x + self.tolerance:
            return RIGHT_FIRE
        if goal < self._player_x - self.tolerance:
            return LEFT_FIRE
        return FIRE

    def _car_intervals(
        self, cars: list[tuple[int, int, int, int]], left: list[float], right: list[float], player_row: int
    ) -> list[tuple[float, float, float]]:
        """Each car near enough, projected onto the player's row: (x0, x1, weight) there."""
        road_left, road_width = left[player_row], right[player_row] - left[player_row]
        last_row = len(left) - 1
        intervals = []
        for x, y, w, h in cars:
            row = min(y + h - 1, last_row)
            ahead = player_row - row
            width_there = right[row] - left[row]
            if not -8 <= ahead <= self.look_ahead_rows or width_there < 2:
                continue
            u0, u1 = (x - left[row]) / width_there, (x + w - left[row]) / width_there
            weight = 1.0 / (1.0 + max(ahead, 0) / self.proximity_rows)
            intervals.append((road_left + u0 * road_width, road_left + u1 * road_width, weight))
        return intervals

    def _find_player(
        self, blobs: list[tuple[int, int, int, int]], top: int, bottom: int, left: float, right: float
    ) -> tuple[tuple[int, int, int, int] | None, list[tuple[int, int, int, int]]]:
        """The player's blob (wide, in the player's rows, nearest its last x) and the others."""
        candidates = [b for b in blobs if b[1] <= bottom and b[1] + b[3] - 1 >= top and b[2] >= 8]
        if not candidates:
            return None, blobs
        last_x = self._player_x if self._player_x is not None else (left + right) / 2.0
        player = min(candidates, key=lambda b: abs(b[0] + b[2] / 2.0 - last_x))
        centre = player[0] + player[2] / 2.0
        if self._player_x is None or abs(centre - self._player_x) < 12:
            self._player_x = centre
        return player, [b for b in blobs if b is not player]


def weighted_overlaps(
    centres: np.ndarray, half_width: float, intervals: list[tuple[float, float, float]]
) -> np.ndarray:
    """Per car interval (x0, x1, weight), its weighted overlap with the player's car at each centre."""
    if not intervals:
        return np.empty((0, len(centres)))
    x0, x1, weight = (np.array(column)[:, None] for column in zip(*intervals, strict=True))
    overlap = np.minimum(centres + half_width, x1) - np.maximum(centres - half_width, x0)
    return weight * np.clip(overlap, 0.0, None)


def preprocess(env: gym.Env) -> gym.Env:
    """Grey 84x84 frames of the frameskip-4 environment, the last four stacked: (4, 84, 84) uint8."""
    return StackedGreyFrames(env, FRAME_STACK, SCREEN_SIZE)


def car_speed(env: gym.Env, observation: Any) -> float:
    """The player's car's speed (RAM byte 22: 0 at a standstill, 120 at most)."""
    return float(ram(env)[22])


FAST_CAR_THRESHOLD = 68
"""ram[22] at the 75th percentile of the expert's visited states; measured by
bench/inconsistency_regions.py (the first 20,000 decisions from seeds 0, 1, ...; speeds 0-120, median 53):
24.6% of them inside."""

FAST_CAR = StateRegion(
    name="fast_car",
    description="the car drives fast",
    feature=car_speed,
    threshold=FAST_CAR_THRESHOLD,
    above=True,
    share=0.246,
)
"""Enduro's inconsistency region: the car's speed at or above FAST_CAR_THRESHOLD."""

ENDURO = Task(
    name="enduro",
    env_id="ALE/Enduro-v5",
    env_kwargs={
        "obs_type": "grayscale",
        "frameskip": ALE_FRAMESKIP,
        "repeat_action_probability": STICKY_ACTIONS,
        "full_action_space": False,
    },
    people_env_kwargs={"repeat_action_probability": 0.0},
    wrappers=(preprocess,),
    observation_kind="pixels",
    action_names=(
        "coast",
        "accelerate",
        "right",
        "left",
        "brake",
        "brake+right",
        "brake+left",
        "accelerate+right",
        "accelerate+left",
    ),
    key_map={
        "up": FIRE,
        "down": DOWN,
        "right": RIGHT,
        "left": LEFT,
        key_combo("up", "right"): RIGHT_FIRE,
        key_combo("up", "left"): LEFT_FIRE,
        key_combo("down", "right"): DOWN_RIGHT,
        key_combo("down", "left"): DOWN_LEFT,
    },
    gamepad_map={
        "button_a": FIRE,
        "button_b": DOWN,
        "dpad_up": FIRE,
        "dpad_down": DOWN,
        "dpad_right": RIGHT,
        "dpad_left": LEFT,
        "axis0+": RIGHT,
        "axis0-": LEFT,
        key_combo("button_a", "dpad_right"): RIGHT_FIRE,
        key_combo("button_a", "dpad_left"): LEFT_FIRE,
        key_combo("button_b", "dpad_right"): DOWN_RIGHT,
        key_combo("button_b", "dpad_left"): DOWN_LEFT,
    },
    noop_action=NOOP,
    decision_rate_hz=10.0,
    max_episode_steps=27_000,
    oracle_factory=EnduroOracle,
    feedback_rate=0.1,
    feedback_episodes=80,
    description="Drive the endurance race: pass as many cars as you can without hitting them.",
    instructions=(
        "UP accelerates, DOWN brakes, LEFT and RIGHT steer (hold UP with LEFT or RIGHT to steer "
        "at speed). Each car you pass scores +1, each car that passes you -1; hitting a car slows "
        "you down."
    ),
    inconsistency_region=FAST_CAR,
)
