"""The experience buffer D of Algorithm 3: aggregated triples (s, a, h).

Append-only and growable. A ``DatasetView`` is a snapshot (the arrays and the size
at that moment) that a background update can read while the main loop keeps
appending: appends only write past the snapshot's size, and a reallocation leaves
the snapshot's arrays untouched.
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


class FeedbackDataset:
    """D: observations, actions, h and the source of every aggregated triple."""

    def __init__(self, obs_shape: tuple[int, ...], obs_dtype: np.dtype, capacity: int = 1024) -> None:
        self.obs_shape = tuple(obs_shape)
        self.obs_dtype = np.dtype(obs_dtype)
        self._observations = np.zeros((capacity, *self.obs_shape), dtype=self.obs_dtype)
        self._actions = np.zeros(capacity, dtype=np.int64)
        self._h = np.zeros(capacity, dtype=np.int8)
        self._source = np.zeros(capacity, dtype=np.int8)
        self._size = 0

    def __len__(self) -> int:
        return self._size

    def _grow(self) -> None:
        capacity = 2 * self._observations.shape[0]
        for name in ("_observations", "_actions", "_h", "_source"):
            old = getattr(self, name)
            new = np.zeros((capacity, *old.shape[1:]), dtype=old.dtype)
            new[: self._size] = old[: self._size]
            setattr(self, name, new)

    def aggregate(self, observation: np.ndarray, action: int, h: int, source: SampleSource) -> None:
        """Add one triple (s, a, h)."""
        if self._size == self._observations.shape[0]:
            self._grow()
        i = self._size
        self._observations[i] = observation
        self._actions[i] = action
        self._h[i] = h
        self._source[i] = source
        self._size = i + 1

    def view(self) -> DatasetView:
        """A snapshot for training."""
        n = self._size
        return DatasetView(self._observations, self._actions, self._h, n)

    def count(self, source: SampleSource) -> int:
        """How many triples came from ``source``."""
        return int((self._source[: self._size] == source).sum())

    def state_dict(self) -> dict:
        """The stored triples, for saving a session."""
        n = self._size
        return {
            "obs_shape": self.obs_shape,
            "obs_dtype": self.obs_dtype.str,
            "observations": self._observations[:n].copy(),
            "actions": self._actions[:n].copy(),
            "h": self._h[:n].copy(),
            "source": self._source[:n].copy(),
        }

    @classmethod
    def from_state_dict(cls, state: dict) -> FeedbackDataset:
        """Rebuild a dataset saved with ``state_dict``."""
        n = len(state["actions"])
        dataset = cls(tuple(state["obs_shape"]), np.dtype(state["obs_dtype"]), capacity=max(1024, n))
        dataset._observations[:n] = state["observations"]
        dataset._actions[:n] = state["actions"]
        dataset._h[:n] = state["h"]
        dataset._source[:n] = state["source"]
        dataset._size = n
        return dataset
