"""Atari Skiing from RAM, as the authors' Skiing-ramDeterministic-v4, with a gate-aiming expert.

Settings and why:

- `ALE/Skiing-v5` with `obs_type="ram"` (128 uint8 bytes), frameskip 4, the
  minimal action set (0 NOOP, 1 RIGHT, 2 LEFT) and no sticky actions
  (`repeat_action_probability=0`), in simulated runs and for people alike: the
  authors used the deterministic variant, and sticky actions make steering lag.
- Keys as the authors: LEFT, RIGHT, SPACE = no-op (also "no key").
- People decide at 10 Hz (8-10 Hz leaves time to react; 15 Hz is real game
  speed at frameskip 4). The simulated clock is 0.1 s per decision.
- Episode cap 1,000 decisions (the authors' cap): 1.8 times the expert's
  course (about 550 decisions), and a skier that has turned sideways and
  stopped still ends. Effect on the return: the game charges its missed-gate
  penalty (500 per gate, i.e. 5 s) only when the course is finished, so a
  truncated episode's return is just its clock, at least about -6,670
  (1,000 x -6.67), and can look better than a finished bad run (straight down
  scores about -9,000). `info["gates_remaining"]` (unpassed gates: missed
  plus not yet reached) is added at every step so that an experiment can
  charge `500 * gates_remaining` to truncated episodes if it wants comparable
  returns; `info["truncation_penalty"]` is that charge, which the simulated-teacher
  experiments add to a truncated episode's return (the unpassed gates counted as
  missed).
- Simulated teacher: feedback on 20% of the steps during the first 30
  episodes (about 110 feedback per expert-length episode; Skiing needs more
  episodes than CartPole because gates are rare events).
- Inconsistency region (`RIGHT_SIDE`, Sect. 3.2.2): "the skier is on the right side of the
  slope", ram[25] (the skier's x) at or above the 75th percentile of the expert's visited
  states (`bench/inconsistency_regions.py`).

The expert (`SkiingOracle`) aims at the centre of the next gate, picks the
straightest heading whose sideways/downhill speed ratio still reaches that
centre before the gate arrives, and turns one heading step per decision
towards it. It reads only the current RAM, so it recovers from any state a
learner left it in (after 100 random decisions it misses about one gate more
than the ones already missed). RAM facts (OC_Atari and probing): ram[15] & 15
is the heading (7 and 8 straight down, 0 and 15 sideways; RIGHT increases
it), ram[25] the skier's x (sprite centre ram[25] + 5), objects' x at
ram[62:70], their type at ram[70:78] (2 = gate), their screen y at
178 - ram[86:94], a gate's centre at x + 19, ram[107] the gates remaining
(BCD). The skier's sprite spans screen rows 41-58.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym

from tasks.atari import ALE_FRAMESKIP, bcd, ram
from tasks.base import StateRegion, Task

NOOP, RIGHT, LEFT = 0, 1, 2

HEADING_RATIO = (0.0, 0.25, 0.29, 0.5, 0.76, 1.3, 2.0)
"""Steady sideways/downhill speed ratio at k heading steps off straight (measured, k = 0..6)."""
MAX_TURN = 5
"""Steepest heading offset the expert uses; 6 and 7 nearly stop the skier."""
GATE_TYPE = 2
GATE_HALF_SPAN = 19
"""A gate's centre is its object x + 19 (poles at x+1..x+5 and x+33..x+37)."""
SKIER_X_OFFSET = 5
SKIER_ROW = 40
"""Screen row (object-y units) where a gate is reached."""
PASSED_ROW = 30
"""Gates above this object y are behind the skier."""
AIM_TOLERANCE = 3
"""Pixels off the gate centre that count as on course (go straight)."""
GATE_PENALTY = 500
"""What the game adds to the clock per missed gate at the finish (centiseconds)."""


def _heading(ram_bytes: Any) -> int:
    return int(ram_bytes[15]) & 0x0F


def next_gate(ram_bytes: Any) -> tuple[int, int] | None:
    """(object y, centre x) of the nearest gate still ahead of the skier, or None."""
    gates = [
        (178 - int(ram_bytes[86 + i]), int(ram_bytes[62 + i]) + GATE_HALF_SPAN)
        for i in range(8)
        if int(ram_bytes[70 + i]) == GATE_TYPE
    ]
    ahead = [g for g in gates if g[0] >= PASSED_ROW]
    return min(ahead) if ahead else None


def desired_heading(ram_bytes: Any) -> int:
    """The heading (0..15) the expert wants: the straightest one that reaches the next gate."""
    heading = _heading(ram_bytes)
    straight = 8 if heading >= 8 else 7
    gate = next_gate(ram_bytes)
    if gate is None:
        return straight
    gate_y, gate_x = gate
    dx = gate_x - (int(ram_bytes[25]) + SKIER_X_OFFSET)
    if abs(dx) <= AIM_TOLERANCE:
        return heading if heading in (7, 8) else straight
    needed = abs(dx) / max(gate_y - SKIER_ROW, 1)
    turn = next((k for k in range(1, MAX_TURN + 1) if HEADING_RATIO[k] >= needed), MAX_TURN)
    return 8 + turn if dx > 0 else 7 - turn


def heading_steps_to_go(env: gym.Env, observation: Any) -> int:
    """The heading steps between the skier's heading and the one the expert wants (what a person sees of a turn)."""
    ram_bytes = ram(env).tolist()
    return abs(desired_heading(ram_bytes) - _heading(ram_bytes))


class SkiingOracle:
    """Rule-based Skiing expert over RAM; stateless, so it recovers from any state."""

    def reset(self, env: gym.Env) -> None:
        """Nothing to forget: the rule reads only the current RAM."""

    def act(self, env: gym.Env, observation: Any) -> int:
        ram_bytes = ram(env).tolist()  # Python ints: cheaper to read byte by byte
        heading, wanted = _heading(ram_bytes), desired_heading(ram_bytes)
        if heading < wanted:
            return RIGHT
        if heading > wanted:
            return LEFT
        return NOOP

    def observe(self, executed_action: int) -> None:
        """Nothing to remember: the rule is stateless."""


class GatesRemainingInfo(gym.Wrapper):
    """Adds `info["gates_remaining"]` (RAM byte 107, BCD) at reset and at every step."""

    def reset(self, **kwargs: Any) -> tuple[Any, dict[str, Any]]:
        observation, info = self.env.reset(**kwargs)
        info["gates_remaining"] = bcd(ram(self.env)[107])
        return observation, info

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        observation, reward, terminated, truncated, info = self.env.step(action)
        info["gates_remaining"] = bcd(ram(self.env)[107])
        info["truncation_penalty"] = MISSED_GATE_PENALTY * info["gates_remaining"]
        return observation, reward, terminated, truncated, info


MISSED_GATE_PENALTY = -500.0
"""What the game charges per missed gate at the finish (5 s on its clock)."""


def skier_x(env: gym.Env, observation: Any) -> float:
    """The skier's horizontal position on the screen (RAM byte 25; larger is further right)."""
    return float(ram(env)[25])


RIGHT_SIDE_THRESHOLD = 77
"""ram[25] at the 75th percentile of the expert's visited states; measured by
bench/inconsistency_regions.py (20 episodes, seeds 0-19, 11,020 states): 25.4% of them inside."""

RIGHT_SIDE = StateRegion(
    name="right_side",
    description="the skier is on the right side of the slope",
    feature=skier_x,
    threshold=RIGHT_SIDE_THRESHOLD,
    above=True,
    share=0.254,
)
"""Skiing's inconsistency region: the skier's x at or above RIGHT_SIDE_THRESHOLD."""

EVALUATION_MAX_STEPS = 4_500
"""The cap of a study's greedy evaluation episode: 5 minutes of game time, well past a slow skier (measured by
``bench/evaluation_rule.py``: the expert's course 551-562 decisions with 0-30 no-ops, a random policy
1,079-1,612, the expert with 80% random actions 764-1,144; only a skier turned sideways and stopped
reaches it)."""

SKIING = Task(
    name="skiing",
    env_id="ALE/Skiing-v5",
    env_kwargs={
        "obs_type": "ram",
        "frameskip": ALE_FRAMESKIP,
        "repeat_action_probability": 0.0,
        "full_action_space": False,
    },
    people_env_kwargs={"repeat_action_probability": 0.0},
    wrappers=(GatesRemainingInfo,),
    observation_kind="ram",
    action_names=("go straight", "turn right", "turn left"),
    key_map={"space": NOOP, "right": RIGHT, "left": LEFT},
    gamepad_map={
        "button_a": NOOP,
        "dpad_right": RIGHT,
        "dpad_left": LEFT,
        "axis0+": RIGHT,
        "axis0-": LEFT,
    },
    noop_action=NOOP,
    decision_rate_hz=10.0,
    max_episode_steps=1000,
    oracle_factory=SkiingOracle,
    feedback_rate=0.2,
    feedback_episodes=30,
    description="Ski down the slalom course through all 20 gates (between the flags) as fast as possible.",
    instructions=(
        "LEFT and RIGHT turn the skier one step; SPACE (or no key) keeps the heading. "
        "Pointing straight down is fastest; a missed gate costs 5 seconds, hitting a tree or flag "
        "makes the skier fall."
    ),
    inconsistency_region=RIGHT_SIDE,
    correction_remaining=heading_steps_to_go,
    evaluation_max_steps=EVALUATION_MAX_STEPS,
    evaluation_noop_max=30,
)
