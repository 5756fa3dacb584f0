"""The experience buffer D of Algorithm 3: aggregated triples (s, a, h).

Append-only and growable. A ``DatasetView`` is a snapshot (the arrays and the size
at that moment) that a background update can read while the main loop keeps
appending: appends only write past the snapshot's size, and a reallocation leaves
the snapshot's arrays untouched.

Optionally every triple carries a fixed **bootstrap mask**, one bit per ensemble head,
drawn once when the triple is aggregated (Osband et al. 2016, "Deep Exploration via
Bootstrapped DQN"): head k trains only on the triples whose bit k is set, so every
triple has heads that never trained on it (its out-of-bag heads), whose predictions
at its state are honest, out-of-sample ones (Breiman 1996).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

import numpy as np


class SampleSource(IntEnum):
    """Where a triple came from."""

    CORRECTION = 0
    """(s_t, a_h, +1) from a corrective demonstration (Sect. 3.1.1)."""
    EVALUATION = 1
    """(s_{t-1}, a_{t-1}, h) from a reward or punishment (Sect. 3.1.2)."""
    PASSIVE = 2
    """(s_t, a_t, +1) from passive rewarding (Sect. 3.3)."""


@dataclass(frozen=True)
class DatasetView:
    """A consistent snapshot of the first ``size`` triples."""

    observations: np.ndarray
    actions: np.ndarray
    h: np.ndarray
    size: int
    source: np.ndarray | None = None
    """``SampleSource`` of every triple (int8), or None for a view built without it."""
    masks: np.ndarray | None = None
    """(capacity, K) bools: head k trains on triple i iff ``masks[i, k]``; None when D has no masks."""

    def __reduce__(self):
        """Pickled (for a trainer process) as its first ``size`` triples only, not D's whole capacity."""
        n = self.size

        def first(array: np.ndarray | None) -> np.ndarray | None:
            return None if array is None else array[:n]

        return DatasetView, (
            first(self.observations),
            first(self.actions),
            first(self.h),
            n,
            first(self.source),
            first(self.masks),
        )


class FeedbackDataset:
    """D: observations, actions, h, the source of every aggregated triple and, optionally, its bootstrap mask."""

    def __init__(
        self, obs_shape: tuple[int, ...], obs_dtype: np.dtype, capacity: int = 1024, mask_heads: int | None = None
    ) -> None:
        self.obs_shape = tuple(obs_shape)
        self.obs_dtype = np.dtype(obs_dtype)
        self.mask_heads = mask_heads
        """K when the triples carry bootstrap masks, else None."""
        self._observations = np.zeros((capacity, *self.obs_shape), dtype=self.obs_dtype)
        self._actions = np.zeros(capacity, dtype=np.int64)
        self._h = np.zeros(capacity, dtype=np.int8)
        self._source = np.zeros(capacity, dtype=np.int8)
        self._masks = None if mask_heads is None else np.zeros((capacity, mask_heads), dtype=bool)
        self._size = 0

    def __len__(self) -> int:
        return self._size

    def _grow(self) -> None:
        capacity = 2 * self._observations.shape[0]
        for name in ("_observations", "_actions", "_h", "_source", "_masks"):
            old = getattr(self, name)
            if old is None:
                continue
            new = np.zeros((capacity, *old.shape[1:]), dtype=old.dtype)
            new[: self._size] = old[: self._size]
            setattr(self, name, new)

    def aggregate(
        self, observation: np.ndarray, action: int, h: int, source: SampleSource, mask: np.ndarray | None = None
    ) -> None:
        """Add one triple (s, a, h); ``mask`` (K bools) is required exactly when D carries masks."""
        if (mask is None) != (self._masks is None):
            expected = "no mask" if self._masks is None else f"a mask of {self.mask_heads} bools"
            raise ValueError(f"this data set expects {expected} per triple, got {mask!r}")
        if self._size == self._observations.shape[0]:
            self._grow()
        i = self._size
        self._observations[i] = observation
        self._actions[i] = action
        self._h[i] = h
        self._source[i] = source
        if self._masks is not None:
            self._masks[i] = mask
        self._size = i + 1

    def view(self) -> DatasetView:
        """A snapshot for training."""
        return DatasetView(self._observations, self._actions, self._h, self._size, self._source, self._masks)

    def count(self, source: SampleSource) -> int:
        """How many triples came from ``source``."""
        return int((self._source[: self._size] == source).sum())

    def state_dict(self) -> dict:
        """The stored triples (and masks, None when D has none), for saving a session."""
        n = self._size
        return {
            "obs_shape": self.obs_shape,
            "obs_dtype": self.obs_dtype.str,
            "observations": self._observations[:n].copy(),
            "actions": self._actions[:n].copy(),
            "h": self._h[:n].copy(),
            "source": self._source[:n].copy(),
            "masks": None if self._masks is None else self._masks[:n].copy(),
        }

    @classmethod
    def from_state_dict(cls, state: dict) -> FeedbackDataset:
        """Rebuild a dataset saved with ``state_dict`` (a state without "masks" has none)."""
        n = len(state["actions"])
        masks = state.get("masks")
        heads = None if masks is None else int(np.asarray(masks).shape[1])
        dataset = cls(tuple(state["obs_shape"]), np.dtype(state["obs_dtype"]), capacity=max(1024, n), mask_heads=heads)
        dataset._observations[:n] = state["observations"]
        dataset._actions[:n] = state["actions"]
        dataset._h[:n] = state["h"]
        dataset._source[:n] = state["source"]
        if masks is not None:
            dataset._masks[:n] = masks
        dataset._size = n
        return dataset


def head_bags(masks: np.ndarray, size: int) -> list[np.ndarray]:
    """Per head, the indices of the first ``size`` triples it trains on (all of them when its bag is empty).

    An empty bag happens only while D is tiny (with K heads and p = 0.5 the chance that one head has none
    of the first n triples is about K / 2^n); that head then trains on all of D rather than not at all.
    """
    bags = []
    for k in range(masks.shape[1]):
        bag = np.flatnonzero(masks[:size, k])
        bags.append(bag if bag.size else np.arange(size))
    return bags


def draw_mask(rng: np.random.Generator, heads: int, probability: float) -> np.ndarray:
    """One triple's bootstrap mask: head k includes it with ``probability``, independently (Bernoulli masks)."""
    return rng.random(heads) < probability
