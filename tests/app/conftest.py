"""Fixtures of the app tests: a headless pygame display, fonts, a scene context, a tiny line task, a store, a study run.

The root conftest selects SDL's dummy drivers. The suite imports test modules
with ``--import-mode=importlib``, so shared helpers are handed out as fixtures.

The line task is a gymnasium environment with injected dynamics (as
Gymnasium's ``GenericTestEnv``): a dot on a line of 9 cells moves left, right
or stays; an episode ends after ``episode_steps`` decisions; it renders a
small picture. Its oracle moves the dot towards the middle.
"""

from __future__ import annotations

import itertools
import json
import time
from dataclasses import replace

import gymnasium as gym
import numpy as np
import pygame
import pytest

from app.cli import main
from data import StudyLedger, StudyStore
from study_protocol import default_config
from tasks import Task

LINE_ID = "icreate-apptest/Line-v0"
STAY, RIGHT, LEFT = 0, 1, 2


class LineEnv(gym.Env):
    """A dot on a line of 9 cells; observation (position, steps) as float32."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(self, render_mode=None, episode_steps: int = 40):
        self.render_mode = render_mode
        self.episode_steps = episode_steps
        self.observation_space = gym.spaces.Box(-1.0, 100.0, (2,), np.float32)
        self.action_space = gym.spaces.Discrete(3)
        self.position = 4
        self.steps = 0

    def _obs(self):
        return np.array([self.position, self.steps], dtype=np.float32)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.position = int(self.np_random.integers(0, 9))
        self.steps = 0
        return self._obs(), {}

    def step(self, action):
        self.position = min(8, max(0, self.position + {STAY: 0, RIGHT: 1, LEFT: -1}[int(action)]))
        self.steps += 1
        reward = -abs(self.position - 4)
        return self._obs(), float(reward), False, self.steps >= self.episode_steps, {}

    def render(self):
        image = np.zeros((30, 90, 3), dtype=np.uint8)
        image[10:20, self.position * 10 : self.position * 10 + 10] = (255, 255, 255)
        return image


class LineOracle:
    """Moves the dot towards the middle cell."""

    def reset(self, env):
        """Nothing to forget."""

    def act(self, env, observation):
        position = int(observation[0])
        return RIGHT if position < 4 else (LEFT if position > 4 else STAY)

    def observe(self, executed_action):
        """Stateless."""


if LINE_ID not in gym.registry:
    gym.register(LINE_ID, entry_point=LineEnv)

LINE_TASK = Task(
    name="line",
    env_id=LINE_ID,
    observation_kind="state",
    action_names=("stay", "right", "left"),
    key_map={"space": STAY, "right": RIGHT, "left": LEFT},
    gamepad_map={
        "button_a": STAY,
        "dpad_right": RIGHT,
        "dpad_left": LEFT,
        "axis0+": RIGHT,
        "axis0-": LEFT,
        "dpad_up_left": LEFT,
    },
    noop_action=STAY,
    decision_rate_hz=10.0,
    max_episode_steps=50,
    oracle_factory=LineOracle,
    feedback_rate=0.3,
    feedback_episodes=5,
    description="Keep the dot in the middle.",
    instructions="LEFT and RIGHT move the dot.",
)

FAST_LEARNER = {"episode_update_steps": 20, "batch_size": 16}
"""Small episode updates, so tests do not wait for training."""


class FakeWallClock:
    """Unix time that advances a millisecond per reading."""

    def __init__(self) -> None:
        self._ticks = itertools.count()

    def __call__(self) -> float:
        return 1.7e9 + next(self._ticks) * 1e-3


@pytest.fixture
def line_task():
    return LINE_TASK


@pytest.fixture
def fast_learner():
    return dict(FAST_LEARNER)


@pytest.fixture
def wall_clock():
    return FakeWallClock()


@pytest.fixture
def display():
    """A headless 1280x720 display surface (pygame quit afterwards)."""
    pygame.display.init()
    pygame.font.init()
    surface = pygame.display.set_mode((1280, 720))
    yield surface
    pygame.quit()


@pytest.fixture
def fonts(display):
    from app.theme import FontBook

    return FontBook()


@pytest.fixture
def journal():
    """A journal that keeps the events it is given."""
    events: list[tuple[str, dict]] = []

    def log(kind, payload):
        events.append((kind, dict(payload)))

    log.events = events
    return log


@pytest.fixture
def ctx(display, fonts, journal, wall_clock):
    from app.scenes.base import SceneContext
    from app.settings import KeyBindings

    return SceneContext(size=(1280, 720), fonts=fonts, keys=KeyBindings(), wall_time=wall_clock, journal=journal)


@pytest.fixture
def line_store(tmp_path):
    """A study store whose configuration names cartpole (human participants need one); sessions carry their task."""
    config = replace(default_config(), name="apptest", task="cartpole")
    with StudyStore.create(tmp_path / "app.sqlite", config) as store:
        yield store


@pytest.fixture
def make_session(line_store, wall_clock, fast_learner):
    """Build a teaching session on the line task, recorded in ``line_store``."""
    from data import SessionRecord
    from session import StoreRecorder, TeachingPlan
    from session.live.teaching import LiveSession

    StudyLedger(line_store).add_participant("T1")

    def build(
        condition="EAQPR",
        *,
        minutes=0.5,
        episode_steps=None,
        evaluation_episodes=1,
        learner=None,
        stop_requested=None,
        **plan,
    ):
        task = LINE_TASK
        if episode_steps is not None:  # the cap and the line's own episode length
            task = replace(LINE_TASK, max_episode_steps=episode_steps, env_kwargs={"episode_steps": episode_steps})
        teaching = TeachingPlan(
            task=task,
            condition=condition,
            seed=3,
            decision_rate_hz=10.0,
            minutes=minutes,
            evaluation_episodes=evaluation_episodes,
            evaluation_max_steps=20,
            episode_pause_s=0.2,
            learner_settings=FAST_LEARNER | (learner or {}),
            **plan,
        )
        session_id = line_store.start_session(
            SessionRecord("T1", "teaching", "line", wall_clock(), condition=condition, seed=3)
        )
        recorder = StoreRecorder(line_store, session_id, "T1", wall_clock)
        session = LiveSession(
            teaching, recorder, **({} if stop_requested is None else {"stop_requested": stop_requested})
        )
        session.start()
        return session

    return build


@pytest.fixture
def run_until():
    """Advance a session by ``dt`` until ``done(session)``, giving background training real time to finish."""

    def run(session, done, *, dt=0.1, timeout_s=60.0):
        deadline = time.monotonic() + timeout_s
        while not done(session):
            if time.monotonic() > deadline:
                raise AssertionError(f"not done after {timeout_s} s (state {session.state}, time {session.time})")
            if session.training_active:
                time.sleep(0.002)
            session.advance(dt)
        return session

    return run


def study_twice(directory, config, first, second, *, update_steps, evaluation_max_steps):
    """``icreate study`` headless with the scripted participant (6x time, one evaluation episode), run twice.

    The first run registers P001 from the study file ``config`` (its text) with the
    ``first`` arguments (a frame limit cuts it); the second resumes P001 with the
    ``second`` ones. The store path, both runs' script logs, and P001's progress and
    phase history in between.
    """
    store, config_file = directory / "study.sqlite", directory / "study.toml"
    config_file.write_text(config, encoding="utf-8")
    logs = directory / "first.json", directory / "second.json"

    def study(log, *extra):
        headless = ["study", "--store", str(store), "--headless", "--script", "--time-scale", "6"]
        learning = ["--learner", f"episode_update_steps={update_steps}", "--evaluation-episodes", "1"]
        limits = ["--evaluation-max-steps", str(evaluation_max_steps), "--script-log", str(log)]
        return main([*headless, *learning, *limits, *extra])

    assert study(logs[0], "--config", str(config_file), "--participant", "P001", *first) == 0
    with StudyStore.open(store, read_only=True) as reader:
        between = StudyLedger(reader).progress("P001")
        history_before = reader.phase_history("P001")
    assert study(logs[1], "--resume", "P001", *second) == 0
    return store, [json.loads(path.read_text()) for path in logs], between, history_before


@pytest.fixture(scope="session")
def run_study_twice():
    """The ``study_twice`` helper: a study interrupted, then resumed, through the command line."""
    return study_twice
