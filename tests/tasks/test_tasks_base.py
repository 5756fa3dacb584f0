"""Tests of `tasks.base`: Task validation and derived values, seeding, FrozenMapping, key_combo."""

import pickle

import gymnasium as gym
import numpy as np
import pytest

from tasks import Oracle, Task, TaskDefinitionError
from tasks.base import FrozenMapping, SeedOnFirstReset, key_combo

FAKE_ID = "tasks-test/Counter-v0"


class CounterEnv(gym.Env):
    """A tiny fake environment: the observation is a random start plus the number of steps."""

    observation_space = gym.spaces.Box(-np.inf, np.inf, (1,), np.float32)
    action_space = gym.spaces.Discrete(2)

    def __init__(self, render_mode=None, start_scale=1.0):
        self.render_mode = render_mode
        self.start_scale = start_scale
        self.value = 0.0

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.value = float(self.np_random.uniform(0, self.start_scale))
        return np.array([self.value], np.float32), {}

    def step(self, action):
        self.value += 1.0
        return np.array([self.value], np.float32), float(action), False, False, {}


if FAKE_ID not in gym.registry:
    gym.register(id=FAKE_ID, entry_point=CounterEnv)


@pytest.fixture
def make_task(always_one):
    """``make_task(**overrides)``: the counter task, with ``overrides`` of its fields."""

    def make(**overrides):
        settings = dict(
            name="counter",
            env_id=FAKE_ID,
            observation_kind="state",
            action_names=("zero", "one"),
            key_map={"left": 0, "right": 1},
            gamepad_map={"dpad_left": 0},
            noop_action=None,
            decision_rate_hz=8.0,
            max_episode_steps=5,
            oracle_factory=always_one,
            feedback_rate=0.5,
            feedback_episodes=3,
            description="count",
            instructions="press",
        )
        settings.update(overrides)
        return Task(**settings)

    return make


def test_step_seconds_defaults_to_the_decision_period_and_can_be_set(make_task):
    assert make_task().step_seconds == pytest.approx(1 / 8)
    assert make_task(step_seconds=0.05).step_seconds == 0.05


def test_mappings_are_frozen_hashable_and_picklable(make_task):
    task = make_task(env_kwargs=(("start_scale", 2.0),))
    assert isinstance(task.key_map, FrozenMapping)
    assert dict(task.env_kwargs) == {"start_scale": 2.0}
    with pytest.raises(TypeError):
        task.key_map["up"] = 1
    with pytest.raises(AttributeError):
        task.name = "other"
    assert hash(task) == hash(make_task(env_kwargs={"start_scale": 2.0}))
    assert pickle.loads(pickle.dumps(task)) == task


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        ({"key_map": {"up": 2}}, "key_map['up'] must be an action index in 0..1, got 2"),
        ({"gamepad_map": {"button_a": -1}}, "gamepad_map['button_a']"),
        ({"noop_action": 5}, "expected noop_action None or in 0..1, got 5"),
        ({"observation_kind": "image"}, "expected observation_kind in"),
        ({"decision_rate_hz": 0.0}, "expected a positive decision_rate_hz, got 0.0"),
        ({"max_episode_steps": 0}, "expected a positive integer max_episode_steps, got 0"),
        ({"feedback_rate": 1.5}, "expected feedback_rate in [0, 1], got 1.5"),
        ({"feedback_episodes": -1}, "expected a non-negative integer feedback_episodes"),
        ({"oracle_factory": 3}, "expected a callable oracle_factory"),
        ({"action_names": ()}, "expected a non-empty tuple of action names"),
    ],
)
def test_inconsistent_settings_are_refused_with_what_was_expected(overrides, message, make_task):
    with pytest.raises(TaskDefinitionError) as caught:
        make_task(**overrides)
    assert message in str(caught.value)


def test_make_env_applies_kwargs_cap_and_checks_the_action_space(make_task):
    task = make_task(env_kwargs={"start_scale": 0.0}, people_env_kwargs={"start_scale": 100.0})
    env = task.make_env(seed=0)
    obs, _ = env.reset()
    assert obs[0] == 0.0
    steps = 0
    truncated = False
    while not truncated:
        obs, _, _, truncated, _ = env.step(0)
        steps += 1
    assert steps == task.max_episode_steps
    people_obs, _ = task.make_env(seed=0, for_people=True).reset()
    assert people_obs[0] > 0.0
    with pytest.raises(TaskDefinitionError, match=r"expected the action space Discrete\(3\)"):
        make_task(action_names=("a", "b", "c")).make_env()


def test_environment_is_seeded_once_at_its_first_reset(make_task):
    first = [make_task().make_env(seed=7).reset()[0][0] for _ in range(2)]
    assert first[0] == first[1]
    env = make_task().make_env(seed=7)
    a, _ = env.reset()
    b, _ = env.reset()
    assert a[0] != b[0]  # the second reset continues the seeded stream
    c, _ = env.reset(seed=7)
    assert c[0] == a[0]  # an explicit seed is passed through


def test_seed_on_first_reset_seeds_the_action_space():
    env = SeedOnFirstReset(CounterEnv(), seed=3)
    env.reset()
    draws = [env.action_space.sample() for _ in range(20)]
    env2 = SeedOnFirstReset(CounterEnv(), seed=3)
    env2.reset()
    assert draws == [env2.action_space.sample() for _ in range(20)]


def test_observation_shape_dtype_and_oracle(make_task):
    task = make_task()
    assert task.observation_shape == (1,)
    assert task.observation_dtype == np.float32
    assert task.n_actions == 2
    first, second = task.make_oracle(), task.make_oracle()
    assert first is not second
    assert isinstance(first, Oracle)


def test_key_combo_sorts_and_checks_names():
    assert key_combo("up", "left") == "left+up" == key_combo("left", "up")
    with pytest.raises(ValueError, match="without '\\+'"):
        key_combo("left+up")
    with pytest.raises(ValueError):
        key_combo()


def test_frozen_mapping_equality_and_repr():
    mapping = FrozenMapping({"a": 1, "b": [1, 2]})
    assert mapping == {"a": 1, "b": [1, 2]}
    assert hash(mapping) == hash(FrozenMapping((("b", [1, 2]), ("a", 1))))
    assert "FrozenMapping" in repr(mapping)
