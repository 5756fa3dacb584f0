"""Tests of the Enduro task: preprocessing, the screen parser and the steering expert."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.wrappers import AtariPreprocessing, FrameStackObservation

from tasks import get_task
from tasks.atari import StackedGreyFrames
from tasks.enduro import FIRE, LEFT_FIRE, RIGHT_FIRE, ROAD_COL0, ROAD_ROWS, EnduroOracle, RoadScene

GRASS = (0, 68, 0)
EDGE = (192, 192, 192)


def synthetic_screen(cars=(), player_x=80):
    """A straight road: edges at columns 40 and 120, cars as (screen x, screen y, w, h) boxes."""
    screen = np.zeros((210, 160, 3), np.uint8)
    screen[ROAD_ROWS[0] : ROAD_ROWS[1], ROAD_COL0:] = GRASS
    screen[ROAD_ROWS[0] : ROAD_ROWS[1], 40] = EDGE
    screen[ROAD_ROWS[0] : ROAD_ROWS[1], 120] = EDGE
    screen[139:150, player_x - 8 : player_x + 8] = EDGE  # the player's car
    for x, y, w, h in cars:
        screen[y : y + h, x : x + w] = (180, 50, 50)
    return screen


def test_road_scene_finds_edges_and_cars():
    scene = RoadScene(synthetic_screen(cars=[(60, 100, 8, 5)]))
    assert np.all(scene.left == 40 - ROAD_COL0) and np.all(scene.right == 120 - ROAD_COL0)
    boxes = sorted(scene.blobs, key=lambda b: b[1])
    assert boxes == [(60 - ROAD_COL0, 100 - ROAD_ROWS[0], 8, 5), (72 - ROAD_COL0, 139 - ROAD_ROWS[0], 16, 11)]


def test_road_scene_refuses_other_arrays():
    with pytest.raises(ValueError, match=r"expected an Atari RGB screen of shape \(210, 160, 3\)"):
        RoadScene(np.zeros((84, 84), np.uint8))


def test_expert_steers_away_from_a_car_ahead_and_keeps_accelerating(fake_atari):
    oracle = EnduroOracle()
    oracle.reset(None)
    assert oracle.act(fake_atari(screen=synthetic_screen()), None) == FIRE  # free road: straight on
    oracle.reset(None)
    car_ahead_left = synthetic_screen(cars=[(70, 125, 12, 8)])
    assert oracle.act(fake_atari(screen=car_ahead_left), None) == RIGHT_FIRE
    oracle.reset(None)
    car_ahead_right = synthetic_screen(cars=[(78, 125, 12, 8)])
    assert oracle.act(fake_atari(screen=car_ahead_right), None) == LEFT_FIRE


def test_expert_remembers_cars_of_the_previous_frame_until_reset(fake_atari):
    oracle = EnduroOracle()
    oracle.reset(None)
    oracle.act(fake_atari(screen=synthetic_screen(cars=[(70, 125, 12, 8)])), None)
    assert oracle.act(fake_atari(screen=synthetic_screen()), None) == RIGHT_FIRE  # the car flickered off
    oracle.reset(None)
    assert oracle.act(fake_atari(screen=synthetic_screen()), None) == FIRE


def test_oracle_must_be_reset_and_told_valid_actions(fake_atari):
    with pytest.raises(RuntimeError, match="before reset"):
        EnduroOracle().act(fake_atari(screen=synthetic_screen()), None)
    with pytest.raises(ValueError, match="expected an Enduro action in 0..8, got 9"):
        EnduroOracle().observe(9)


def test_observations_are_four_stacked_84x84_grey_frames():
    env = get_task("enduro").make_env(seed=0)
    obs, _ = env.reset()
    assert obs.shape == (4, 84, 84) and obs.dtype == np.uint8
    for _ in range(3):
        obs, *_ = env.step(FIRE)
    assert not np.array_equal(obs[0], obs[-1])  # oldest first, the newest has moved on
    assert obs.max() > 0


def test_expert_passes_cars_in_its_first_1000_decisions(rollout):
    result = rollout("enduro", seed=0, max_steps=1000)
    assert set(result.actions) <= {FIRE, RIGHT_FIRE, LEFT_FIRE}
    assert result.episode_return > 40


@pytest.mark.slow
def test_expert_scores_above_300(rollout):
    # About 16 s: two full races (each ends after day 2, 6,656 decisions).
    returns = [rollout("enduro", seed=seed).episode_return for seed in range(2)]
    assert np.mean(returns) > 300, returns


def test_stacked_grey_frames_match_gymnasiums_atari_preprocessing_and_frame_stack():
    # A short ALE episode cap (truncation), so that episode ends and resets are compared too.
    kwargs = dict(get_task("enduro").env_kwargs) | {"max_num_frames_per_episode": 120}
    ours = StackedGreyFrames(gym.make("ALE/Enduro-v5", **kwargs), 4, 84)
    theirs = FrameStackObservation(
        AtariPreprocessing(gym.make("ALE/Enduro-v5", **kwargs), noop_max=0, frame_skip=1, screen_size=84), 4
    )
    assert ours.observation_space == theirs.observation_space
    actions = np.random.default_rng(0).integers(0, 9, size=100)
    (obs, _), (expected, _) = ours.reset(seed=3), theirs.reset(seed=3)
    ends = 0
    for action in actions:
        assert np.array_equal(obs, expected)
        obs, reward, terminated, truncated, _ = ours.step(action)
        expected, expected_reward, *expected_end, _ = theirs.step(action)
        assert (reward, terminated, truncated) == (expected_reward, *expected_end)
        if terminated or truncated:
            assert np.array_equal(obs, expected)
            ends += 1
            (obs, _), (expected, _) = ours.reset(), theirs.reset()
    assert ends >= 2
