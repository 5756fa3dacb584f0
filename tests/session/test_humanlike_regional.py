"""The human-like participant inconsistent in one region of the state space (Sect. 3.2.2).

The game's clock is its state: a fake region holds the even seconds. The agent's action is always
wrong (0 against the oracle's 1), so every pressed correction other than 1 is a mistake; the
participant looks at the game at every call and its key actions go nowhere (only what it decided
matters here).
"""

import numpy as np
import pytest

from session import HumanLikeParticipant, HumanLikeSettings, PressCorrection, SessionError, TeachingView

ACTIONS = (0, 1, 2)
QUIET = {"look_away_probability": 0.0, "unsure_probability": 0.0, "correct_probability": 1.0}


class Game:
    now = 0.0


class EvenSeconds:
    """A fake region: the looks during even seconds of the game."""

    def contains(self, env, observation):
        return int(env.now) % 2 == 0


def drive(person, seconds, *, dt=0.02, own_action=lambda t: 0):
    """Every key action as (time, action) over ``seconds`` of a game of 10 decisions per second."""
    game, out, step = Game(), [], 0
    for i in range(int(round(seconds / dt))):
        game.now = now = i * dt
        step = int(now * 10)
        view = TeachingView(game, None, 1, step, None if step == 0 else own_action(now), False)
        out += [(now, a) for a in person.act(view, now)]
    return out


EVEN_SECONDS = EvenSeconds()


@pytest.fixture
def person(always_one):
    """``person(seed, region, **settings)``: a quiet human-like participant whose expert always answers 1."""

    def make(seed=0, region=EVEN_SECONDS, **settings):
        settings = HumanLikeSettings(**(QUIET | settings))
        return HumanLikeParticipant(settings, always_one(), ACTIONS, np.random.default_rng(seed), region=region)

    return make


def test_mistakes_at_the_region_rate_at_looks_in_the_region_and_the_usual_rate_elsewhere(person):
    teacher = person(mistake_rate=0.0, region_mistake_rate=0.5)
    actions = drive(teacher, 3000.0)
    tally = teacher.tally
    assert tally.judged_in_region > 500 and tally.stretches - tally.judged_in_region > 500
    assert tally.mistakes_in_region / tally.judged_in_region == pytest.approx(0.5, abs=0.05)
    assert tally.mistakes == tally.mistakes_in_region  # none outside
    wrong = sum(a.action != 1 for _, a in actions if isinstance(a, PressCorrection))
    assert wrong == tally.mistakes


def test_evaluations_decided_in_the_region_are_flipped_at_its_rate(person):
    teacher = person(mistake_rate=0.0, region_mistake_rate=1.0, reward_probability=1.0)
    drive(teacher, 500.0, own_action=lambda t: 1)  # the agent is right: rewards, flipped only in the region
    tally = teacher.tally
    assert tally.judged_in_region > 100 and tally.mistakes == tally.mistakes_in_region == tally.judged_in_region


def test_without_a_region_rate_the_draws_are_todays(person):
    def actions(**kwargs):
        return drive(person(seed=4, **kwargs), 300.0, own_action=lambda t: int(t * 10) % 3)

    today = actions(region=None)
    assert len(today) > 100
    assert actions() == today  # a region without a region_mistake_rate changes nothing
    assert actions(region_mistake_rate=0.2) == today  # the same rate as mistake_rate: the same draws
    assert actions(region_mistake_rate=0.9) != today


def test_a_region_rate_needs_a_region_and_is_a_fraction(person):
    with pytest.raises(SessionError, match="region_mistake_rate 0.5 needs a region"):
        person(region=None, region_mistake_rate=0.5)
    with pytest.raises(SessionError, match=r"region_mistake_rate must lie in \[0, 1\], got 1.5"):
        HumanLikeSettings(region_mistake_rate=1.5)
