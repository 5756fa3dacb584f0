"""A(s) is high where the feedback contradicts itself and low elsewhere (Sect. 3.2.2, Eq. 6-7).

Half of a 2-D state space (x0 < 0) gets consistent corrections (the action is 1 iff x1 > 0); the
other half gets a random action each time, so labels there contradict each other. After a few
episode-end updates, the mistake predictor should say "mistake likely" on the contradictory half
(about 0.5 is the truth there) and "unlikely" on the consistent one, for both learner profiles.
"""

import numpy as np
import pytest

from learner import LEARNER_PROFILES, Agent, Correction, SettingsError, profile_settings


def _mean_aleatoric(profile: str, seed: int) -> tuple[float, float]:
    agent = Agent((2,), 2, "ICREATe V.1", seed=seed, **profile_settings(profile))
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


@pytest.mark.parametrize("profile", sorted(LEARNER_PROFILES))
def test_mistake_prediction_is_high_only_where_labels_contradict(profile):
    contradictory, consistent = _mean_aleatoric(profile, seed=0)
    assert contradictory > 0.3, (profile, contradictory)
    assert consistent < 0.15, (profile, consistent)


def test_profiles_are_overrides_of_the_defaults():
    assert profile_settings("regularised") == {}
    assert profile_settings("expressive") == {"weight_decay": 0.0}
    assert profile_settings("expressive", aleatoric_threshold=0.4) == {"weight_decay": 0.0, "aleatoric_threshold": 0.4}
    with pytest.raises(SettingsError, match="unknown learner profile 'tiny'.*regularised, expressive"):
        profile_settings("tiny")
