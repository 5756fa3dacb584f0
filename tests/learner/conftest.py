"""Fixtures of the learner tests: teaching an agent a state space whose one half has contradicting labels."""

import numpy as np
import pytest

from learner import Agent, Correction


def aleatoric_by_half(agent: Agent, seed: int) -> tuple[float, float]:
    """Teach ``agent`` (2-D states, 2 actions) 10 episodes of 100 corrections, then close it; its mean A(s) on
    300 probe states of the contradictory half (x0 >= 0: a random action each time) and of the consistent half
    (x0 < 0: the action is 1 iff x1 > 0)."""
    rng = np.random.default_rng(seed)
    try:
        for _ in range(10):
            for _ in range(100):
                s = rng.uniform(-1.0, 1.0, 2).astype(np.float32)
                label = int(s[1] > 0) if s[0] < 0 else int(rng.random() < 0.5)
                agent.step(s, [Correction(label)])
            agent.end_episode()
        probe = np.random.default_rng(1000 + seed).uniform(-1.0, 1.0, (300, 2)).astype(np.float32)
        a = np.array([agent.predict(x).aleatoric_uncertainty for x in probe])
    finally:
        agent.close()
    return float(a[probe[:, 0] >= 0].mean()), float(a[probe[:, 0] < 0].mean())


@pytest.fixture
def contradicting_halves():
    """The ``aleatoric_by_half`` helper (the suite imports test modules with importlib, so it is a fixture)."""
    return aleatoric_by_half
