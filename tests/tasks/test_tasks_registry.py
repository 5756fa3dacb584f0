"""Tests of `tasks.registry` and the built-in tasks' settings: names, shapes, maps, sticky actions."""

import ast
import dataclasses
from pathlib import Path

import numpy as np
import pytest

from tasks import TASKS, DuplicateTaskError, Oracle, Task, UnknownTaskError, get_task, register_task
from tasks.atari import ale_interface, sticky_action_probability

BUILT_IN = ("cartpole", "skiing", "pong", "enduro", "pong_decoded")
EXPECTED_OBSERVATIONS = {
    "cartpole": ("state", (4,), np.float32),
    "skiing": ("ram", (128,), np.uint8),
    "pong": ("ram", (128,), np.uint8),
    "enduro": ("pixels", (4, 84, 84), np.uint8),
    "pong_decoded": ("state", (6,), np.float32),
}
ALE_MEANINGS = {
    "skiing": ["NOOP", "RIGHT", "LEFT"],
    "pong": ["NOOP", "FIRE", "RIGHT", "LEFT", "RIGHTFIRE", "LEFTFIRE"],
    "pong_decoded": ["NOOP", "FIRE", "RIGHT", "LEFT", "RIGHTFIRE", "LEFTFIRE"],
    "enduro": ["NOOP", "FIRE", "RIGHT", "LEFT", "DOWN", "DOWNRIGHT", "DOWNLEFT", "RIGHTFIRE", "LEFTFIRE"],
}


def test_built_in_tasks_are_registered():
    for name in BUILT_IN:
        assert TASKS[name] is get_task(name)
        assert TASKS[name].name == name


def test_unknown_name_lists_the_valid_names():
    with pytest.raises(UnknownTaskError) as caught:
        get_task("cart-pole")
    message = str(caught.value)
    assert "'cart-pole'" in message
    for name in BUILT_IN:
        assert name in message
    assert isinstance(caught.value, ValueError)


def test_registry_is_a_leaf_and_the_catalogue_keeps_its_order():
    """`tasks.registry` imports no task module (none can import it back); `tasks` registers them in order."""
    import tasks.registry

    tree = ast.parse(Path(tasks.registry.__file__).read_text())
    imported = {node.module for node in ast.walk(tree) if isinstance(node, ast.ImportFrom)}
    imported |= {alias.name for node in ast.walk(tree) if isinstance(node, ast.Import) for alias in node.names}
    assert {name for name in imported if name.startswith("tasks")} == {"tasks.base", "tasks.errors"}
    robot = ("box_pushing", "goalkeeper", "pendulum_1d", "pendulum_2d")
    assert tuple(TASKS) == BUILT_IN + robot


def test_registry_view_is_read_only():
    with pytest.raises(TypeError):
        TASKS["x"] = TASKS["cartpole"]


def test_duplicate_registration_is_refused_and_new_names_are_added():
    with pytest.raises(DuplicateTaskError, match="'cartpole' is already registered"):
        register_task(TASKS["cartpole"])
    with pytest.raises(TypeError, match="expected a tasks.Task"):
        register_task("cartpole")
    extra = dataclasses.replace(TASKS["cartpole"], name="cartpole_registry_test")
    try:
        assert register_task(extra) is extra
        assert get_task("cartpole_registry_test") is extra
    finally:
        # keep the shared registry as other tests expect it
        from tasks import registry

        del registry._TASKS["cartpole_registry_test"]


@pytest.mark.parametrize("name", BUILT_IN)
def test_observation_kind_shape_and_dtype(name):
    task = get_task(name)
    kind, shape, dtype = EXPECTED_OBSERVATIONS[name]
    assert task.observation_kind == kind
    assert task.observation_shape == shape
    assert task.observation_dtype == dtype
    for for_people in (False, True):
        env = task.make_env(seed=0, for_people=for_people)
        obs, _ = env.reset()
        assert obs.shape == shape and obs.dtype == dtype
        obs, *_ = env.step(task.noop_action if task.noop_action is not None else 0)
        assert obs.shape == shape and obs.dtype == dtype
        env.close()


@pytest.mark.parametrize("name", BUILT_IN)
def test_controls_and_teacher_defaults_are_consistent(name):
    task = get_task(name)
    assert isinstance(task, Task)
    assert isinstance(task.make_oracle(), Oracle)
    assert set(task.key_map.values()) <= set(range(task.n_actions))
    assert set(task.gamepad_map.values()) <= set(range(task.n_actions))
    assert 0 < task.feedback_rate <= 1 and task.feedback_episodes > 0
    assert task.step_seconds == pytest.approx(1 / task.decision_rate_hz)
    assert task.description and task.instructions
    if name in ALE_MEANINGS:
        env = task.make_env()
        assert env.unwrapped.get_action_meanings() == ALE_MEANINGS[name]
        env.close()


def test_paper_settings():
    assert get_task("cartpole").max_episode_steps == 200
    assert get_task("cartpole").decision_rate_hz == 10.0
    skiing = get_task("skiing")
    assert dict(skiing.key_map) == {"space": 0, "right": 1, "left": 2}
    assert skiing.noop_action == 0


@pytest.mark.parametrize(("name", "simulated"), [("skiing", 0.0), ("pong", 0.25), ("enduro", 0.25), ("pong_decoded", 0.25)])
def test_people_get_no_sticky_actions(name, simulated):
    task = get_task(name)
    for for_people, expected in ((False, simulated), (True, 0.0)):
        env = task.make_env(seed=1, for_people=for_people)
        env.reset()
        assert sticky_action_probability(env) == expected
        assert ale_interface(env).getInt("frame_skip") == 1  # gymnasium's AtariEnv skips frames
        assert env.unwrapped._frameskip == 4
        env.close()


def test_skiing_reports_gates_remaining():
    env = get_task("skiing").make_env(seed=0)
    _, info = env.reset()
    assert info["gates_remaining"] == 20
    *_, info = env.step(0)
    assert info["gates_remaining"] == 20
    assert info["truncation_penalty"] == -500.0 * 20  # every unpassed gate counted as missed


def test_unfinished_episode_penalty():
    from tasks import unfinished_episode_penalty

    assert unfinished_episode_penalty(False, {"truncation_penalty": -1500.0}) == -1500.0
    assert unfinished_episode_penalty(True, {"truncation_penalty": -1500.0}) == 0.0  # finished: the game charged it
    assert unfinished_episode_penalty(False, {}) == 0.0
