"""Shared test setup: headless SDL drivers, a single torch thread, an oracle that always answers 1."""

import os

import pytest

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
os.environ.setdefault("OMP_NUM_THREADS", "1")


class AlwaysOne:
    """An oracle that answers action 1 in every state (the expert of tests that need a fixed answer)."""

    def reset(self, env):
        pass

    def act(self, env, observation):
        return 1

    def observe(self, executed_action):
        pass


@pytest.fixture
def always_one():
    """The `AlwaysOne` oracle class (the suite imports test modules with importlib, so it is a fixture)."""
    return AlwaysOne
