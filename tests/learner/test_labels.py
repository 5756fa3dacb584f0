"""Known answers for Eq. (1), (2), (6) and (7)."""

import math

import numpy as np
import pytest
import torch

from learner.errors import FeedbackError
from learner.labels import (
    binary_cross_entropy,
    categorical_cross_entropy,
    feedback_labels,
    mistake_targets,
    one_cold_labels,
    one_hot_labels,
)


def test_one_hot_for_reward_or_demonstration():
    np.testing.assert_array_equal(one_hot_labels(np.array([2, 0]), 3), [[0, 0, 1], [1, 0, 0]])


def test_one_cold_is_normalised_distribution():
    labels = one_cold_labels(np.array([1]), 3)
    np.testing.assert_allclose(labels, [[0.5, 0.0, 0.5]])
    np.testing.assert_allclose(one_cold_labels(np.array([0, 3]), 4).sum(axis=1), 1.0)


def test_feedback_labels_choose_by_sign():
    labels = feedback_labels(np.array([0, 0]), np.array([1, -1]), 2)
    np.testing.assert_array_equal(labels, [[1, 0], [0, 1]])


def test_feedback_labels_reject_other_h():
    with pytest.raises(FeedbackError, match="h must be"):
        feedback_labels(np.array([0]), np.array([0]), 2)


def test_one_cold_needs_two_actions():
    with pytest.raises(FeedbackError):
        one_cold_labels(np.array([0]), 1)


def test_cross_entropy_known_value():
    probabilities = torch.tensor([[0.7, 0.2, 0.1]])
    labels = torch.tensor([[0.0, 0.5, 0.5]])
    expected = -(0.5 * math.log(0.2) + 0.5 * math.log(0.1))
    assert categorical_cross_entropy(probabilities.log(), labels).item() == pytest.approx(expected, rel=1e-6)


@pytest.mark.parametrize(
    ("action", "h", "policy_action", "mistake"),
    [
        (1, 1, 1, 0.0),  # rewarded / demonstrated action that the policy chooses: no mistake
        (1, 1, 0, 1.0),  # rewarded action the policy does not choose: mistake
        (1, -1, 1, 1.0),  # punished action the policy still chooses: mistake
        (1, -1, 0, 0.0),  # punished action the policy avoids: no mistake
    ],
)
def test_mistake_targets_eq6_all_cases(action, h, policy_action, mistake):
    m = mistake_targets(np.array([action]), np.array([h]), np.array([policy_action]))
    assert m.tolist() == [mistake]


def test_binary_cross_entropy_known_value():
    a = 0.8
    logit = torch.tensor([math.log(a / (1 - a)), math.log(a / (1 - a))])
    loss = binary_cross_entropy(logit, torch.tensor([1.0, 0.0]))
    assert loss.item() == pytest.approx(-(math.log(a) + math.log(1 - a)) / 2, rel=1e-6)
