"""Discrete end-effector moves: the action sets of the robot tasks (no MuJoCo import).

An action is a change of the end-effector position (paper Sect. 4.1.3): per
axis a sign in {-1, 0, +1} times the task's step size. One-axis tasks use
`LINE_MOVES` (3 actions), planar tasks `PLANE_MOVES` (the 9 combinations of
two axes, named as seen from above: x to the right, y up the screen).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Moves:
    """A discrete action set: action i moves the setpoint by step_size * directions[i]."""

    names: tuple[str, ...]
    """Human-readable name of each action (index = action)."""
    directions: tuple[tuple[int, ...], ...]
    """Per action, the sign (-1, 0, +1) of the move along each end-effector axis."""

    def __post_init__(self) -> None:
        if len(self.names) != len(self.directions):
            raise ValueError(
                f"expected one name per move, got {len(self.names)} names and {len(self.directions)} directions"
            )
        if len({len(d) for d in self.directions}) != 1:
            raise ValueError(f"expected moves of one dimension, got {self.directions}")

    @property
    def n_axes(self) -> int:
        """Number of end-effector axes a move acts on."""
        return len(self.directions[0])

    @property
    def array(self) -> np.ndarray:
        """The directions as a float array of shape (n_actions, n_axes)."""
        return np.asarray(self.directions, dtype=np.float64)

    @property
    def stay(self) -> int:
        """Index of the move that keeps the end effector where it is."""
        return self.index((0,) * self.n_axes)

    def index(self, direction: tuple[int, ...]) -> int:
        """The action whose per-axis signs are `direction`."""
        try:
            return self.directions.index(tuple(int(v) for v in direction))
        except ValueError:
            raise ValueError(f"expected a direction among {self.directions}, got {direction!r}") from None


LINE_MOVES = Moves(names=("stay", "left", "right"), directions=((0,), (-1,), (1,)))
"""Moves along world x: 0 stay, 1 left (-x), 2 right (+x)."""

PLANE_MOVES = Moves(
    names=(
        "stay",
        "left",
        "right",
        "down",
        "up",
        "left+down",
        "left+up",
        "right+down",
        "right+up",
    ),
    directions=((0, 0), (-1, 0), (1, 0), (0, -1), (0, 1), (-1, -1), (-1, 1), (1, -1), (1, 1)),
)
"""Moves in the horizontal plane as seen from above (x right, y up the screen)."""
