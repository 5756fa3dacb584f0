"""A(s) is high where the feedback contradicts itself and low elsewhere (Sect. 3.2.2, Eq. 6-7).

Half of a 2-D state space (x0 < 0) gets consistent corrections (the action is 1 iff x1 > 0); the
other half gets a random action each time, so labels there contradict each other. After a few
episode-end updates, the mistake predictor should say "mistake likely" on the contradictory half
(about 0.5 is the truth there) and "unlikely" on the consistent one, for both learner profiles.
"""

import pytest

from learner import LEARNER_PROFILES, Agent, SettingsError, profile_settings


@pytest.mark.parametrize("profile", sorted(LEARNER_PROFILES))
def test_mistake_prediction_is_high_only_where_labels_contradict(profile, contradicting_halves):
    agent = Agent((2,), 2, "ICREATe V.1", seed=0, **profile_settings(profile))
    contradictory, consistent = contradicting_halves(agent, seed=0)
    assert contradictory > 0.3, (profile, contradictory)
    assert consistent < 0.15, (profile, consistent)


def test_profiles_are_overrides_of_the_defaults():
    assert profile_settings("regularised") == {}
    assert profile_settings("expressive") == {"weight_decay": 0.0}
    assert profile_settings("expressive", aleatoric_threshold=0.4) == {"weight_decay": 0.0, "aleatoric_threshold": 0.4}
    with pytest.raises(SettingsError, match="unknown learner profile 'tiny'.*regularised, expressive"):
        profile_settings("tiny")
