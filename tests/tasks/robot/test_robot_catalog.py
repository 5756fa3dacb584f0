"""The robot tasks in the registry: controls, oracles, gymnasium ids, lazy MuJoCo import."""

from __future__ import annotations

import pickle
import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest

import tasks.robot
from tasks import TASKS, Oracle, get_task
from tasks.robot import GYM_IDS, LINE_MOVES, PLANE_MOVES, ROBOT_TASKS, register_robot_tasks

NAMES = ("box_pushing", "goalkeeper", "pendulum_1d", "pendulum_2d")


def test_the_four_robot_tasks_are_registered() -> None:
    assert set(NAMES) <= set(TASKS)
    assert tuple(t.name for t in ROBOT_TASKS) == NAMES
    for task in ROBOT_TASKS:
        assert get_task(task.name) is task
        assert task.env_id in GYM_IDS and task.env_id in gym.registry


def test_registering_again_changes_nothing() -> None:
    before = dict(TASKS)
    register_robot_tasks()
    assert dict(TASKS) == before


@pytest.mark.parametrize("name", NAMES)
def test_task_builds_its_env_and_oracle(name: str) -> None:
    task = get_task(name)
    env = task.make_env(seed=11)
    oracle = task.make_oracle()
    assert isinstance(oracle, Oracle)
    observation, _ = env.reset()
    oracle.reset(env)
    action = oracle.act(env, observation)
    assert 0 <= action < task.n_actions
    assert task.observation_shape == observation.shape
    assert task.observation_dtype == np.float32
    assert task.noop_action == task.action_names.index("stay")
    assert task.decision_rate_hz == 10.0 and task.step_seconds == pytest.approx(0.1)
    assert pickle.loads(pickle.dumps(task)) == task
    env.close()


def test_task_env_seeds_once_at_the_first_reset() -> None:
    task = get_task("goalkeeper")
    first = task.make_env(seed=5).reset()[0]
    second = task.make_env(seed=5).reset()[0]
    np.testing.assert_array_equal(first, second)


def test_episode_caps_follow_the_configs() -> None:
    assert get_task("box_pushing").max_episode_steps == 1200  # the paper's 2 minutes at 10 Hz
    assert get_task("goalkeeper").max_episode_steps == 60
    assert get_task("pendulum_1d").max_episode_steps == 200
    assert get_task("pendulum_2d").max_episode_steps == 200


def test_key_and_gamepad_maps_reach_every_action() -> None:
    for task in ROBOT_TASKS:
        assert set(task.key_map.values()) == set(range(task.n_actions))
        assert set(task.gamepad_map.values()) == set(range(task.n_actions))
    plane = get_task("box_pushing")
    assert plane.action_names == PLANE_MOVES.names
    assert plane.key_map["q"] == PLANE_MOVES.index((-1, 1))
    assert plane.key_map["[3]"] == PLANE_MOVES.index((1, -1))
    assert plane.gamepad_map["axis1-"] == PLANE_MOVES.index((0, 1))  # stick up is negative
    line = get_task("goalkeeper")
    assert line.action_names == LINE_MOVES.names
    assert line.key_map["left"] == LINE_MOVES.index((-1,))
    assert line.key_map["space"] == LINE_MOVES.stay


def test_moves_are_distinct_and_stay_is_zero() -> None:
    for moves in (LINE_MOVES, PLANE_MOVES):
        assert len(set(moves.directions)) == len(moves.directions) == len(moves.names)
        assert moves.stay == 0
    assert len(PLANE_MOVES.names) == 9
    with pytest.raises(ValueError, match="direction"):
        PLANE_MOVES.index((2, 0))


def test_importing_the_package_does_not_import_mujoco() -> None:
    code = "import sys, tasks.robot, tasks; assert 'mujoco' not in sys.modules; print(len(tasks.TASKS))"
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=False)
    assert result.returncode == 0, result.stderr
    assert int(result.stdout) >= 4


def test_unknown_attribute_of_the_package_raises_attribute_error() -> None:
    with pytest.raises(AttributeError, match="NoSuchEnv"):
        _ = tasks.robot.NoSuchEnv
