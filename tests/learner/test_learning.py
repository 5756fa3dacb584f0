"""A perfect simulated teacher correcting 30% of steps teaches CartPole (200-step cap)."""

import gymnasium as gym
import numpy as np

from learner import Agent, Correction


def _expert(o) -> int:
    return int(0.1 * o[0] + 0.5 * o[1] + 10 * o[2] + 2 * o[3] > 0)


def test_corrections_teach_cartpole_within_30_episodes():
    env = gym.make("CartPole-v1", max_episode_steps=200)
    agent = Agent((4,), 2, "ICREATe", seed=0)
    rng = np.random.default_rng(0)
    obs, _ = env.reset(seed=0)
    now, returns = 0.0, []
    while len(returns) < 30 and not (len(returns) >= 3 and min(returns[-3:]) >= 195):
        episode_return, done = 0.0, False
        while not done:
            feedback = Correction(_expert(obs)) if rng.random() < 0.3 else None
            result = agent.step(obs, feedback, now)
            now += 0.1
            obs, reward, terminated, truncated, _ = env.step(result.action)
            episode_return += reward
            done = terminated or truncated
        agent.end_episode()
        returns.append(episode_return)
        obs, _ = env.reset()
    assert min(returns[-3:]) >= 195, returns
    assert len(returns) <= 30
