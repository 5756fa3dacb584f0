"""Known answers for Eq. (3) and the epistemic uncertainty G(s)."""

import numpy as np
import pytest

from learner.errors import SettingsError
from learner.uncertainty import ensemble_mean, ensemble_policy, epistemic_uncertainty, normalised_head_weights

HEADS = np.array([[0.9, 0.1], [0.2, 0.8], [0.3, 0.7]])


def test_uniform_mean_and_arg_max():
    np.testing.assert_allclose(ensemble_mean(HEADS), [1.4 / 3, 1.6 / 3])
    assert ensemble_policy(HEADS) == 1


def test_weighted_mean_changes_the_arg_max():
    weights = np.array([4.0, 1.0, 1.0])
    np.testing.assert_allclose(ensemble_mean(HEADS, weights), [(3.6 + 0.5) / 6, (0.4 + 1.5) / 6])
    assert ensemble_policy(HEADS, weights) == 0


def test_batched_policy():
    batch = np.stack([HEADS, HEADS[:, ::-1]])
    assert ensemble_policy(batch).tolist() == [1, 0]


def test_epistemic_uncertainty_known_values():
    agree = np.array([[0.25, 0.75]] * 5)
    assert epistemic_uncertainty(agree) == pytest.approx(0.0)
    split = np.array([[1.0, 0.0], [0.0, 1.0]])
    assert epistemic_uncertainty(split) == pytest.approx(0.5)
    # std over heads of action 0: std(0.9, 0.2, 0.3); same for action 1 by symmetry
    assert epistemic_uncertainty(HEADS) == pytest.approx(np.std([0.9, 0.2, 0.3]))


def test_bad_weights_are_refused():
    with pytest.raises(SettingsError, match="3 non-negative"):
        normalised_head_weights(np.array([1.0, -1.0, 1.0]), 3)
    with pytest.raises(SettingsError):
        normalised_head_weights(np.array([1.0, 1.0]), 3)
