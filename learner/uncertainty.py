"""The policy of the ensemble and its epistemic uncertainty (Sect. 3.2.1).

* Eq. (3): pi(s) = arg max_a sum_k w_k pi_{E,k}(a | s), with optional weights w_k.
* G(s): the paper calls it "the variance of the ensemble". Because every head ends
  in a softmax and is trained with cross-entropy, raw logits are shift-invariant
  and their spread means nothing (the flaw of the authors' code); the
  disagreement is therefore computed on probabilities:

      G(s) = (1 / C) * sum_a  std_k( pi_{E,k}(a | s) )

  the mean over the C actions of the population standard deviation across the
  K heads of each action's probability. G is 0 when all heads agree and at most
  0.5 (two groups of heads that put all mass on different actions).
"""

from __future__ import annotations

import numpy as np

from learner.errors import SettingsError


def normalised_head_weights(weights: np.ndarray | None, n_heads: int) -> np.ndarray:
    """The w_k of Eq. (3), normalised to sum to one (uniform when ``weights`` is None)."""
    if weights is None:
        return np.full(n_heads, 1.0 / n_heads)
    weights = np.asarray(weights, dtype=np.float64)
    if weights.shape != (n_heads,) or (weights < 0).any() or weights.sum() <= 0:
        raise SettingsError(
            f"head weights must be {n_heads} non-negative numbers with a positive sum, got {weights.tolist()}"
        )
    return weights / weights.sum()


def ensemble_mean(head_probabilities: np.ndarray, weights: np.ndarray | None = None) -> np.ndarray:
    """The weighted mean of Eq. (3) over heads; ``head_probabilities`` is (..., K, C)."""
    w = normalised_head_weights(weights, head_probabilities.shape[-2])
    return np.einsum("...kc,k->...c", head_probabilities, w)


def ensemble_policy(head_probabilities: np.ndarray, weights: np.ndarray | None = None) -> np.ndarray:
    """Eq. (3): the arg max of the (weighted) ensemble mean; ties go to the lowest action."""
    return np.argmax(ensemble_mean(head_probabilities, weights), axis=-1)


def epistemic_uncertainty(head_probabilities: np.ndarray) -> np.ndarray:
    """G(s): mean over actions of the std across heads of the action probabilities."""
    return head_probabilities.std(axis=-2).mean(axis=-1)
