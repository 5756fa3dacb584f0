"""What a task is: an environment, its learner-side observation format, its controls and expert.

A `Task` bundles everything the rest of the project needs to know about one
environment of the paper's experiments (Celemin & Kober, Sect. 4): the
gymnasium id and options, the kind of observation the learner sees, the
action names, the key and gamepad maps a person teaches with, the decision
rate for people and the simulated clock per decision for simulated teachers,
the episode cap, the simulated teacher's defaults and a factory for the
oracle expert on which the simulated teacher is built (Sect. 4.1.1).

`Oracle` is the protocol every expert follows. Experts are rule-based: they
read the observation, the emulator's RAM (`env.unwrapped.ale.getRAM()`) or the
RGB screen (`env.unwrapped.ale.getScreenRGB()`); none uses learned weights.

Seeding follows Gymnasium's rule: `Task.make_env(seed=s)` returns an
environment that seeds itself (and its action space) with `s` at its first
reset and never again, unless a caller passes an explicit seed to `reset`.

`StateRegion` is a part of a task's state space named by one scalar a person
sees (the pole swings fast, the skier is on the right): a `Task`'s
`inconsistency_region` is where a regional simulated teacher errs more often
(Sect. 3.2.2: a person is inconsistent in some situations; `session.simulated`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any, Literal, Protocol, runtime_checkable

import gymnasium as gym
import numpy as np
from gymnasium.wrappers import TimeLimit

from tasks.errors import TaskDefinitionError

ObservationKind = Literal["state", "ram", "pixels"]
OBSERVATION_KINDS: tuple[str, ...] = ("state", "ram", "pixels")


class FrozenMapping(Mapping[str, Any]):
    """A read-only, hashable and picklable mapping (a `MappingProxyType` is not picklable).

    Built from a mapping or an iterable of (key, value) pairs; keeps insertion order.
    """

    __slots__ = ("_items",)

    def __init__(self, items: Mapping[str, Any] | Iterable[tuple[str, Any]] = ()) -> None:
        pairs = dict(items.items() if isinstance(items, Mapping) else items)
        object.__setattr__(self, "_items", pairs)

    def __getitem__(self, key: str) -> Any:
        return self._items[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self._items)

    def __len__(self) -> int:
        return len(self._items)

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError(f"FrozenMapping is read-only; cannot set {name!r}")

    def __hash__(self) -> int:
        return hash(tuple(sorted((k, _hashable(v)) for k, v in self._items.items())))

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Mapping) and dict(self._items) == dict(other.items())

    def __repr__(self) -> str:
        return f"FrozenMapping({self._items!r})"

    def __reduce__(self) -> tuple[Any, ...]:
        return (FrozenMapping, (tuple(self._items.items()),))


def _hashable(value: Any) -> Any:
    """A hashable stand-in for a mapping value (lists and dicts in env options are fine)."""
    try:
        hash(value)
    except TypeError:
        return repr(value)
    return value


@runtime_checkable
class Oracle(Protocol):
    """A rule-based expert policy, the basis of a simulated teacher (paper Sect. 4.1.1).

    Call order per episode: `env.reset()`, `reset(env)`, then for every step
    `act(env, observation)`, `env.step(a)` with whatever action `a` was actually
    executed (the expert's, the learner's or a person's), `observe(a)`.
    """

    def reset(self, env: gym.Env) -> None:
        """Forget the previous episode; called after each `env.reset()`."""
        ...

    def act(self, env: gym.Env, observation: Any) -> int:
        """The expert's action for the current state of `env` (whose last observation is given).

        May read `env.unwrapped` (for ALE: `ale.getRAM()`, `ale.getScreenRGB()`);
        must not step or otherwise change the environment.
        """
        ...

    def observe(self, executed_action: int) -> None:
        """Be told which action was executed after the last `act`, for stateful experts."""
        ...


EnvWrapper = Callable[[gym.Env], gym.Env]


def _is_number(value: object) -> bool:
    """An int or float, not a bool."""
    return isinstance(value, int | float) and not isinstance(value, bool)


@dataclass(frozen=True)
class StateRegion:
    """A region of a task's state space where a teacher is inconsistent (paper Sect. 3.2.2).

    "A person is inconsistent in some situations": the region is where one scalar that a person
    sees lies beyond a threshold, ``feature(env, s) >= threshold`` (``above``) or ``<= threshold``.
    A regional simulated teacher (``session.simulated``, Sect. 4.1.1) errs there at another rate
    than elsewhere, so that an aleatoric query (A(s) > th_a) can be checked against it. Each task's
    threshold is fixed by ``bench/inconsistency_regions.py`` at the quantile that puts ``share``
    (25%) of the states its oracle visits inside.
    """

    name: str
    """Short identifier, e.g. "fast_pole" (for results and tables)."""
    description: str
    """What a person on screen would see, one sentence, e.g. "the pole swings fast"."""
    feature: Callable[[gym.Env, np.ndarray], float]
    """The scalar: a module-level (picklable) function of the environment and the learner's
    observation; it may read the unwrapped environment (RAM, simulator state) but must not change
    it. NaN where the scalar is undefined (Pong's ball out of play): never inside."""
    threshold: float
    """The boundary value of the feature (inside includes it)."""
    above: bool
    """True: the region is feature >= threshold; False: feature <= threshold."""
    share: float
    """The share of the oracle's visited states inside the region, measured when the threshold was fixed."""

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name or self.name.split() != [self.name]:
            raise TaskDefinitionError(f"expected a short region name without spaces, got {self.name!r}")
        where = f"region {self.name!r}"
        if not isinstance(self.description, str) or not self.description.strip():
            raise TaskDefinitionError(f"{where}: expected a one-sentence description, got {self.description!r}")
        if not callable(self.feature) or "<" in getattr(self.feature, "__qualname__", ""):
            raise TaskDefinitionError(
                f"{where}: expected a module-level (picklable) function as the feature, got {self.feature!r}"
            )
        if not _is_number(self.threshold) or not math.isfinite(self.threshold):
            raise TaskDefinitionError(f"{where}: expected a finite number as the threshold, got {self.threshold!r}")
        if not isinstance(self.above, bool):
            raise TaskDefinitionError(f"{where}: expected above to be True or False, got {self.above!r}")
        if not _is_number(self.share) or not 0.0 <= self.share <= 1.0:
            raise TaskDefinitionError(f"{where}: expected a share between 0 and 1, got {self.share!r}")

    def contains(self, env: gym.Env, observation: np.ndarray) -> bool:
        """Whether the state (``env`` with its latest ``observation``) lies in the region."""
        value = float(self.feature(env, observation))
        return value >= self.threshold if self.above else value <= self.threshold


def key_combo(*controls: str) -> str:
    """The key/gamepad-map name of controls held together: sorted, joined by "+" ("left+up").

    An app looks up the combination of all held controls first, then single controls.
    """
    if not controls or not all(isinstance(c, str) and c and "+" not in c for c in controls):
        raise ValueError(f"expected one or more control names without '+', got {controls!r}")
    return "+".join(sorted(controls))


class SeedOnFirstReset(gym.Wrapper):
    """Seeds the environment and its action space once, at the first reset (Gymnasium's rule).

    A later `reset(seed=...)` with an explicit seed is passed through unchanged.
    """

    def __init__(self, env: gym.Env, seed: int | None) -> None:
        super().__init__(env)
        self._pending_seed = seed

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[Any, dict[str, Any]]:
        if seed is None and self._pending_seed is not None:
            seed = self._pending_seed
        if seed is not None:
            self.env.action_space.seed(seed)
        self._pending_seed = None
        return self.env.reset(seed=seed, options=options)


@dataclass(frozen=True)
class Task:
    """One environment of the experiments with its controls, expert and teacher defaults.

    Mapping fields accept a dict or a tuple of pairs and are stored as a
    `FrozenMapping`. `step_seconds=None` means `1 / decision_rate_hz`; it is
    resolved when the task is built, so `task.step_seconds` is always a float.
    """

    name: str
    """Registry name, lowercase (e.g. "cartpole")."""
    env_id: str
    """Gymnasium id passed to `gymnasium.make` (e.g. "CartPole-v1", "ALE/Skiing-v5")."""
    observation_kind: ObservationKind
    """What the learner sees: "state" (low-dimensional floats), "ram" (ALE bytes) or "pixels"."""
    action_names: tuple[str, ...]
    """Human-readable action names; the index is the environment's action."""
    key_map: Mapping[str, int]
    """Key name (pygame-style lowercase: "left", "up", "space") or held combination
    (`key_combo("left", "up")` == "left+up") -> action."""
    gamepad_map: Mapping[str, int]
    """Gamepad control ("dpad_left", "button_a", "axis0-", "axis1+", ...) or combination -> action.
    Axis names: axis0 is horizontal (- left), axis1 vertical (- up)."""
    noop_action: int | None
    """The action a person's "no key pressed" means, or None if there is none."""
    decision_rate_hz: float
    """Decisions per second when a person teaches (the app's tick rate)."""
    max_episode_steps: int
    """Episode cap in decisions (truncation), applied by a `TimeLimit` outside `wrappers`."""
    oracle_factory: Callable[[], Oracle]
    """Builds a new expert; must be picklable (a module-level class or function)."""
    feedback_rate: float
    """Simulated teacher default: fraction of steps that receive feedback (0..1)."""
    feedback_episodes: int
    """Simulated teacher default: number of episodes during which the teacher gives feedback."""
    description: str
    """One or two sentences for participants: what the task is."""
    instructions: str
    """What the keys do and what good behaviour looks like, for participants."""
    env_kwargs: Mapping[str, Any] = field(default_factory=FrozenMapping)
    """Keyword options for `gymnasium.make` in simulated runs."""
    people_env_kwargs: Mapping[str, Any] = field(default_factory=FrozenMapping)
    """Options overriding `env_kwargs` when a person teaches (e.g. no sticky actions)."""
    wrappers: tuple[EnvWrapper, ...] = ()
    """Applied in order after `gymnasium.make`, turning raw observations into the learner format."""
    step_seconds: float | None = None
    """Simulated clock per decision for simulated teachers; None means 1 / decision_rate_hz."""
    inconsistency_region: StateRegion | None = None
    """Where a regional simulated teacher is inconsistent (`StateRegion`; Sect. 3.2.2); None: nowhere named."""
    evaluation_max_steps: int | None = None
    """The cap of a greedy evaluation episode in decisions (None: `max_episode_steps`): set well past a slow
    learner's time, so that an evaluated episode ends with the task, not at a cap (Skiing's course)."""
    evaluation_noop_max: int = 0
    """A greedy evaluation episode starts with 0..this many `noop_action` decisions (drawn uniformly per
    episode; the ALE's no-op starts, Machado et al. 2018), so that episodes of a deterministic game and
    policy differ; 0: none."""
    correction_remaining: Callable[[gym.Env, Any], int | None] | None = None
    """How many steps of the expert's current correction are left at a state, as a person sees it on screen
    (Skiing: heading steps to the heading the expert wants), so that a simulated person can let go of a key
    before the turn is overdone (`session.participant`); None: the task shows no such thing. A module-level
    function (picklable)."""

    def __post_init__(self) -> None:
        for name in ("key_map", "gamepad_map", "env_kwargs", "people_env_kwargs"):
            object.__setattr__(self, name, FrozenMapping(getattr(self, name)))
        object.__setattr__(self, "action_names", tuple(self.action_names))
        object.__setattr__(self, "wrappers", tuple(self.wrappers))
        if self.step_seconds is None and self.decision_rate_hz > 0:
            object.__setattr__(self, "step_seconds", 1.0 / self.decision_rate_hz)
        self._validate()

    def _validate(self) -> None:
        where = f"task {self.name!r}"
        if not self.name or self.name != self.name.strip():
            raise TaskDefinitionError(f"expected a non-empty task name, got {self.name!r}")
        if self.observation_kind not in OBSERVATION_KINDS:
            raise TaskDefinitionError(
                f"{where}: expected observation_kind in {OBSERVATION_KINDS}, got {self.observation_kind!r}"
            )
        if not self.action_names or not all(isinstance(a, str) for a in self.action_names):
            raise TaskDefinitionError(f"{where}: expected a non-empty tuple of action names, got {self.action_names!r}")
        n = len(self.action_names)
        for map_name in ("key_map", "gamepad_map"):
            for control, action in getattr(self, map_name).items():
                if not isinstance(action, int) or not 0 <= action < n:
                    raise TaskDefinitionError(
                        f"{where}: {map_name}[{control!r}] must be an action index in 0..{n - 1}, got {action!r}"
                    )
        if self.noop_action is not None and not 0 <= self.noop_action < n:
            raise TaskDefinitionError(f"{where}: expected noop_action None or in 0..{n - 1}, got {self.noop_action!r}")
        if not (math.isfinite(self.decision_rate_hz) and self.decision_rate_hz > 0):
            raise TaskDefinitionError(f"{where}: expected a positive decision_rate_hz, got {self.decision_rate_hz!r}")
        if not (math.isfinite(self.step_seconds) and self.step_seconds > 0):
            raise TaskDefinitionError(f"{where}: expected a positive step_seconds, got {self.step_seconds!r}")
        if not isinstance(self.max_episode_steps, int) or self.max_episode_steps <= 0:
            raise TaskDefinitionError(
                f"{where}: expected a positive integer max_episode_steps, got {self.max_episode_steps!r}"
            )
        if not 0.0 <= self.feedback_rate <= 1.0:
            raise TaskDefinitionError(f"{where}: expected feedback_rate in [0, 1], got {self.feedback_rate!r}")
        if not isinstance(self.feedback_episodes, int) or self.feedback_episodes < 0:
            raise TaskDefinitionError(
                f"{where}: expected a non-negative integer feedback_episodes, got {self.feedback_episodes!r}"
            )
        if not callable(self.oracle_factory):
            raise TaskDefinitionError(f"{where}: expected a callable oracle_factory, got {self.oracle_factory!r}")
        if self.evaluation_max_steps is not None and (
            not isinstance(self.evaluation_max_steps, int) or self.evaluation_max_steps <= 0
        ):
            raise TaskDefinitionError(
                f"{where}: expected None or a positive integer evaluation_max_steps, got {self.evaluation_max_steps!r}"
            )
        if not isinstance(self.evaluation_noop_max, int) or self.evaluation_noop_max < 0:
            raise TaskDefinitionError(
                f"{where}: expected a non-negative integer evaluation_noop_max, got {self.evaluation_noop_max!r}"
            )
        if self.evaluation_noop_max and self.noop_action is None:
            raise TaskDefinitionError(f"{where}: no-op starts (evaluation_noop_max) need a noop_action, got None")
        if self.inconsistency_region is not None and not isinstance(self.inconsistency_region, StateRegion):
            raise TaskDefinitionError(
                f"{where}: expected a StateRegion or None as inconsistency_region, got {self.inconsistency_region!r}"
            )

    @property
    def evaluation_cap(self) -> int:
        """The cap of a greedy evaluation episode: `evaluation_max_steps`, else `max_episode_steps`."""
        return self.evaluation_max_steps or self.max_episode_steps

    @property
    def n_actions(self) -> int:
        """Number of discrete actions (the length of `action_names`)."""
        return len(self.action_names)

    def make_env(
        self,
        *,
        seed: int | None = None,
        render_mode: str | None = None,
        for_people: bool = False,
        max_episode_steps: int | None = None,
    ) -> gym.Env:
        """A new environment whose observations are in the learner's format.

        seed: applied once, at the first reset (None: unseeded).
        render_mode: passed to `gymnasium.make` ("rgb_array", "human" or None).
        for_people: apply `people_env_kwargs` (e.g. no sticky actions) on top of `env_kwargs`.
        max_episode_steps: the episode cap in decisions (None: the task's `max_episode_steps`; an
            evaluation uses `evaluation_cap`).
        """
        kwargs = dict(self.env_kwargs)
        if for_people:
            kwargs.update(self.people_env_kwargs)
        env = gym.make(self.env_id, render_mode=render_mode, **kwargs)
        for wrap in self.wrappers:
            env = wrap(env)
        # The cap counts decisions, so it goes outside wrappers that skip frames.
        env = TimeLimit(env, max_episode_steps=max_episode_steps or self.max_episode_steps)
        if env.action_space != gym.spaces.Discrete(self.n_actions):
            env.close()
            raise TaskDefinitionError(
                f"task {self.name!r}: expected the action space Discrete({self.n_actions}) "
                f"for actions {self.action_names}, got {env.action_space}"
            )
        return SeedOnFirstReset(env, seed)

    def make_oracle(self) -> Oracle:
        """A new expert for this task (call `reset(env)` after each `env.reset()`)."""
        return self.oracle_factory()

    @cached_property
    def observation_space(self) -> gym.spaces.Box:
        """The learner's observation space (found once by building the environment)."""
        env = self.make_env()
        try:
            return env.observation_space
        finally:
            env.close()

    @property
    def observation_shape(self) -> tuple[int, ...]:
        """Shape of one learner observation, e.g. (4,), (128,) or (4, 84, 84)."""
        return tuple(self.observation_space.shape)

    @property
    def observation_dtype(self) -> np.dtype:
        """Dtype of one learner observation (float32 for states, uint8 for RAM and pixels)."""
        return np.dtype(self.observation_space.dtype)


def unfinished_episode_penalty(terminated: bool, info: Mapping[str, Any]) -> float:
    """What an episode that ended without terminating (step cap, or a caller's own cap) is charged.

    Environments report it as ``info["truncation_penalty"]`` (Skiing: 500 per unpassed gate,
    as the game charges missed gates at the finish); 0 when they report none or the episode
    terminated on its own.
    """
    return 0.0 if terminated else float(info.get("truncation_penalty", 0.0))
