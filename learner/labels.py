"""Training targets of the policy and of the mistake model.

* Eq. (1): one-hot labels for h = +1 and one-cold labels for h = -1, normalised so
  that a one-cold label is a probability distribution (the authors' code used the
  unnormalised 1 - onehot, whose cross-entropy is not a proper CCE).
* Eq. (2): the categorical cross-entropy between those labels and a head's softmax.
* Eq. (6): the mistake targets m = M(s, a, h) of the aleatoric model A(s).
* Eq. (7): the binary cross-entropy of A(s) against m.
"""

from __future__ import annotations

import numpy as np
import torch

from learner.errors import FeedbackError


def one_hot_labels(actions: np.ndarray, n_actions: int) -> np.ndarray:
    """Eq. (1) for h = +1: l_i = 1{a_i = a}."""
    actions = np.asarray(actions, dtype=np.int64)
    labels = np.zeros((actions.shape[0], n_actions), dtype=np.float32)
    labels[np.arange(actions.shape[0]), actions] = 1.0
    return labels


def one_cold_labels(actions: np.ndarray, n_actions: int) -> np.ndarray:
    """Eq. (1) for h = -1: l_i = 1{a_i != a}, divided by C - 1 so the label sums to one."""
    if n_actions < 2:
        raise FeedbackError(f"one-cold labels need at least 2 actions, got {n_actions}")
    return (1.0 - one_hot_labels(actions, n_actions)) / (n_actions - 1)


def feedback_labels(actions: np.ndarray, h: np.ndarray, n_actions: int) -> np.ndarray:
    """Eq. (1): the label vector L(a_i, a, h) of every triple (s, a, h), row by row."""
    h = np.asarray(h)
    if not np.isin(h, (-1, 1)).all():
        raise FeedbackError(f"h must be +1 or -1 in every triple, got values {np.unique(h).tolist()}")
    positive = h[:, None] > 0
    return np.where(positive, one_hot_labels(actions, n_actions), one_cold_labels(actions, n_actions))


def categorical_cross_entropy(log_probabilities: torch.Tensor, labels: torch.Tensor) -> torch.Tensor:
    """Eq. (2): CCE = -sum_i L(a_i, a, h) log pi(a_i | s), averaged over the batch."""
    return -(labels * log_probabilities).sum(dim=-1).mean()


def mistake_targets(actions: np.ndarray, h: np.ndarray, policy_actions: np.ndarray) -> np.ndarray:
    """Eq. (6): m = 1{a != pi(s)} if h = +1, and m = 1{a = pi(s)} if h = -1.

    A rewarded or demonstrated action that the policy does not choose is a mistake;
    a punished action that the policy still chooses is a mistake.
    """
    actions = np.asarray(actions)
    policy_actions = np.asarray(policy_actions)
    h = np.asarray(h)
    differs = actions != policy_actions
    return np.where(h > 0, differs, ~differs).astype(np.float32)


def binary_cross_entropy(mistake_logits: torch.Tensor, targets: torch.Tensor) -> torch.Tensor:
    """Eq. (7): BCE = -m log A(s) - (1 - m) log(1 - A(s)), with A = sigmoid(logit), batch mean."""
    return torch.nn.functional.binary_cross_entropy_with_logits(mistake_logits, targets)
