"""CartPole with the paper's 200-step cap and a linear-rule expert (paper Sect. 4.1).

Settings and why:

- `CartPole-v1` capped at 200 steps, as the paper's CartPole-v0; the
  observation is the 4-float state (x, x_dot, theta, theta_dot), float32.
- People decide at 10 Hz: the authors' code waited 0.1 s between steps.
- Simulated teacher defaults: feedback on 30% of the steps during the first 40
  episodes. The paper gives no rate; with 30% a throwaway prototype learner
  reached 200 within 20-50 episodes despite 40% wrong feedback, and 40
  episodes covers most of that range.
- Expert: push right iff 0.1 x + 0.5 x_dot + 10 theta + 2 theta_dot > 0; it
  balances every seed to the cap (200 of 200).
- Inconsistency region (`FAST_POLE`, Sect. 3.2.2): "the pole swings fast", |theta_dot| at or
  above the 75th percentile of the expert's visited states (`bench/inconsistency_regions.py`).
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from tasks.base import StateRegion, Task

PUSH_LEFT, PUSH_RIGHT = 0, 1
RULE_WEIGHTS = np.array([0.1, 0.5, 10.0, 2.0])
"""Weights on (x, x_dot, theta, theta_dot) of the expert's linear rule."""


class CartPoleOracle:
    """Stateless linear expert: push right iff RULE_WEIGHTS . state > 0."""

    def reset(self, env: gym.Env) -> None:
        """Nothing to forget: the rule reads only the current state."""

    def act(self, env: gym.Env, observation: Any) -> int:
        state = np.asarray(observation, dtype=np.float64)
        if state.shape != (4,):
            raise ValueError(f"expected a CartPole state of shape (4,), got shape {state.shape}")
        return PUSH_RIGHT if float(RULE_WEIGHTS @ state) > 0.0 else PUSH_LEFT

    def observe(self, executed_action: int) -> None:
        """Nothing to remember: the rule is stateless."""


def pole_angular_speed(env: gym.Env, observation: Any) -> float:
    """|theta_dot|, the pole's angular speed in rad/s (state index 3): how fast a person sees it swing."""
    return abs(float(observation[3]))


FAST_POLE_THRESHOLD = 0.2898
"""|theta_dot| (rad/s) at the 75th percentile of the expert's visited states; measured by
bench/inconsistency_regions.py (20 episodes, seeds 0-19, 4,000 states): 25.0% of them inside."""

FAST_POLE = StateRegion(
    name="fast_pole",
    description="the pole swings fast",
    feature=pole_angular_speed,
    threshold=FAST_POLE_THRESHOLD,
    above=True,
    share=0.250,
)
"""CartPole's inconsistency region: the pole's angular speed at or above FAST_POLE_THRESHOLD."""

CARTPOLE = Task(
    name="cartpole",
    env_id="CartPole-v1",
    observation_kind="state",
    action_names=("push left", "push right"),
    key_map={"left": PUSH_LEFT, "right": PUSH_RIGHT},
    gamepad_map={
        "dpad_left": PUSH_LEFT,
        "dpad_right": PUSH_RIGHT,
        "axis0-": PUSH_LEFT,
        "axis0+": PUSH_RIGHT,
    },
    noop_action=None,
    decision_rate_hz=10.0,
    max_episode_steps=200,
    oracle_factory=CartPoleOracle,
    feedback_rate=0.3,
    feedback_episodes=40,
    description="Keep the pole on the cart upright for as long as possible (200 steps at most).",
    instructions=(
        "LEFT and RIGHT show the cart which way to push. The cart always pushes one way or "
        "the other: there is no 'do nothing'. The episode ends when the pole falls too far, "
        "the cart leaves the track, or after 200 steps (20 seconds)."
    ),
    inconsistency_region=FAST_POLE,
)
