"""The closed-loop participant (``session.participant``): late reactions, holds released when the turn is done,
taps, evaluations of the agent's own actions only, the smiley, fatigue, slips in the region, determinism."""

from dataclasses import dataclass, replace

import numpy as np
import pytest

from learner import PUNISHMENT, REWARD
from session import PressCorrection, ReleaseCorrection, Tap
from session.errors import SessionError
from session.participant import (
    EXPERT_STYLE,
    POPULATION,
    ClosedLoopParticipant,
    ParticipantStyle,
    draw_style,
    tally_as_dict,
)
from session.teacher import TeachingView
from tasks import StateRegion


class Game:
    """A fake game: the expert wants ``wanted`` until the turn has ``left`` steps to go; ``region`` marks states."""

    def __init__(self) -> None:
        self.wanted = 1
        self.left = 5
        self.region = False


class Expert:
    def reset(self, env) -> None:
        pass

    def act(self, env, observation) -> int:
        return env.wanted

    def observe(self, action) -> None:
        pass


def remaining(env, observation):
    return env.left


def in_region(env, observation) -> float:
    return 1.0 if env.region else 0.0


REGION = StateRegion("test", "marked states", in_region, 0.5, True, 0.5)


@dataclass
class Clock:
    step: int = 0


def view(game, clock, previous=0, query=False):
    return TeachingView(game, np.zeros(2), 1, clock.step, previous, query)


QUIET = replace(
    EXPERT_STYLE,
    name="test",
    minimum_reaction_s=0.3,
    reaction_scale=1e-9,  # reaction time 0.3 s, fixed
    look_interval_s=0.1,
    monitor_interval_s=0.1,
    release_fraction=0.5,
    anticipation=1,
    abort_probability=0.0,
)


def run(participant, game, seconds, *, previous=0, query=False, on_tick=None, dt=0.05):
    """Call ``act`` every ``dt`` for ``seconds``; returns [(time, action)]."""
    out, clock, now = [], Clock(), 0.0
    while now < seconds - 1e-9:
        if on_tick is not None:
            on_tick(now, game)
        for action in participant.act(view(game, clock, previous, query), now):
            out.append((round(now, 3), action))
        now += dt
        clock.step += 1
    return out


def test_a_correction_comes_one_reaction_time_after_the_look_that_decided_it():
    participant = ClosedLoopParticipant(QUIET, Expert(), (0, 1, 2), np.random.default_rng(0), remaining=remaining)
    actions = run(participant, Game(), 1.0)
    first_press = next(t for t, a in actions if isinstance(a, PressCorrection))
    assert first_press == pytest.approx(0.3)  # looked at 0.0 (the agent's 0 is not the expert's 1), acted 0.3 s later
    assert isinstance(actions[0][1], PressCorrection) and actions[0][1].action == 1


def test_a_held_key_is_let_go_once_the_turn_is_nearly_done_half_a_reaction_later():
    def turn(now, game):
        game.left = max(0, 5 - round(now / 0.1))  # one step every 0.1 s
    participant = ClosedLoopParticipant(QUIET, Expert(), (0, 1, 2), np.random.default_rng(0), remaining=remaining)
    actions = run(participant, Game(), 2.0, previous=1, on_tick=turn)
    # previous=1 is the expert's key: no correction needed, so it does not press; force a press first
    assert not any(isinstance(a, PressCorrection) for _, a in actions)
    participant = ClosedLoopParticipant(QUIET, Expert(), (0, 1, 2), np.random.default_rng(0), remaining=remaining)
    actions = run(participant, Game(), 2.0, previous=0, on_tick=turn)
    press = next(t for t, a in actions if isinstance(a, PressCorrection))
    release = next(t for t, a in actions if isinstance(a, ReleaseCorrection))
    assert press == pytest.approx(0.3)
    # left <= 1 from t = 0.4; the monitor looks every 0.1 s after the press (0.4 is its first look) -> release at
    # 0.4 + 0.5 * 0.3
    assert release == pytest.approx(0.55, abs=0.051)
    assert participant.tally.held_seconds >= release - press - 1e-9  # (the agent still errs: it presses again later)


def test_a_tapper_presses_and_releases_the_correction_at_once():
    style = replace(QUIET, hold=False)
    participant = ClosedLoopParticipant(style, Expert(), (0, 1, 2), np.random.default_rng(0), remaining=remaining)
    actions = run(participant, Game(), 0.4)
    at = [t for t, a in actions if isinstance(a, PressCorrection)]
    assert at and [a for t, a in actions if t == at[0]] == [PressCorrection(1), ReleaseCorrection(1)]
    assert participant.held_action is None


def test_it_rewards_the_agents_own_right_action_and_never_one_it_corrected():
    style = replace(QUIET, reward_probability=1.0, correct_probability=1.0)
    participant = ClosedLoopParticipant(style, Expert(), (0, 1, 2), np.random.default_rng(0), remaining=remaining)
    actions = run(participant, Game(), 0.6, previous=1)  # the agent does what the expert wants
    taps = [a for _, a in actions if isinstance(a, Tap)]
    assert taps and all(t.feedback == REWARD for t in taps)
    style = replace(QUIET, punish_probability=1.0, correct_probability=0.0)
    participant = ClosedLoopParticipant(style, Expert(), (0, 1, 2), np.random.default_rng(0), remaining=remaining)
    assert all(a.feedback == PUNISHMENT for _, a in run(participant, Game(), 0.6, previous=0) if isinstance(a, Tap))


def test_a_due_correction_the_game_no_longer_wants_is_held_back():
    def change(now, game):
        game.wanted = 1 if now < 0.2 else 0  # the expert changes its mind before the press is due (0.3 s)
    style = replace(QUIET, abort_probability=1.0)
    participant = ClosedLoopParticipant(style, Expert(), (0, 1, 2), np.random.default_rng(0), remaining=remaining)
    actions = run(participant, Game(), 0.5, previous=2, on_tick=change)
    assert not any(isinstance(a, PressCorrection) and a.action == 1 for _, a in actions)
    assert participant.tally.aborted >= 1


def test_fatigue_lowers_its_chances_and_slows_it_over_the_session():
    style = replace(QUIET, fatigue=0.5, session_s=10.0)
    participant = ClosedLoopParticipant(style, Expert(), (0, 1, 2), np.random.default_rng(0), remaining=remaining)
    participant.act(view(Game(), Clock()), 0.0)  # the session's clock starts
    assert participant._chance(1.0, 0.0) == pytest.approx(1.0)
    assert participant._chance(1.0, 10.0) == pytest.approx(0.5)
    assert participant._reaction(10.0) == pytest.approx(0.3 * 1.5)


def test_slips_are_more_frequent_in_the_region():
    style = replace(QUIET, mistake_rate=0.0, region_mistake_rate=1.0, hold=False)
    game = Game()
    participant = ClosedLoopParticipant(
        style, Expert(), (0, 1, 2), np.random.default_rng(0), region=REGION, remaining=remaining
    )
    outside = [a.action for _, a in run(participant, game, 1.0) if isinstance(a, PressCorrection)]
    game.region = True
    participant.begin_session()
    inside = [a.action for _, a in run(participant, game, 1.0) if isinstance(a, PressCorrection)]
    assert outside and set(outside) == {1}
    assert inside and 1 not in inside and participant.tally.mistakes == len(inside)
    with pytest.raises(SessionError, match="errs more in a region, but no region was given"):
        ClosedLoopParticipant(style, Expert(), (0, 1, 2), np.random.default_rng(0))


def test_the_same_seed_gives_the_same_key_actions():
    style = draw_style(np.random.default_rng(5))
    runs = [
        run(ClosedLoopParticipant(replace(style, region_mistake_rate=None), Expert(), (0, 1, 2),
                                  np.random.default_rng(9), remaining=remaining), Game(), 5.0)
        for _ in range(2)
    ]
    assert runs[0] == runs[1] and runs[0]


def test_the_population_draws_every_family_within_its_ranges():
    rng = np.random.default_rng(0)
    drawn = [draw_style(rng) for _ in range(400)]
    assert {s.name for s in drawn} == {f.name for f in POPULATION}
    for family in POPULATION:
        own = [s for s in drawn if s.name == family.name]
        for name, (low, high) in family.ranges.items():
            values = [getattr(s, name) for s in own]
            assert min(values) >= low - 0.5 and max(values) <= high + 0.5, (family.name, name)
        for name, value in family.fixed.items():
            assert all(getattr(s, name) == value for s in own)
    assert EXPERT_STYLE.mistake_rate == 0.0 and EXPERT_STYLE.correct_probability == 1.0


def test_a_bad_style_is_refused_with_the_field_named():
    with pytest.raises(SessionError, match="correct_probability"):
        ParticipantStyle("x", correct_probability=1.5)
    with pytest.raises(SessionError, match="anticipation must be an int >= 0"):
        ParticipantStyle("x", anticipation=-1)


def test_the_tally_is_plain_data():
    participant = ClosedLoopParticipant(QUIET, Expert(), (0, 1, 2), np.random.default_rng(0), remaining=remaining)
    run(participant, Game(), 1.0)
    data = tally_as_dict(participant.tally)
    assert data["presses"] == 1 and isinstance(data["taps"], dict) and data["mean_reaction_s"] > 0
