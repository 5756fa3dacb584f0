"""The human-like scripted participant: reaction times, held corrections through a real gate, taps, look-aways.

A tiny harness plays a game of decisions at 10 Hz: the participant is asked every
``dt`` seconds (as the app asks it every frame), its key actions go to a real
``FeedbackGate``, and each decision executes the gate's correction, else the
agent's own action. The oracle reads the harness' clock, so a test can see when
the participant looked.
"""

from collections import Counter

import numpy as np
import pytest

from common.vocabulary import FeedbackKind
from learner import PUNISHMENT, REWARD, UNSURE, Correction
from session import (
    FeedbackGate,
    HumanLikeParticipant,
    HumanLikeSettings,
    PressCorrection,
    ReleaseCorrection,
    SessionError,
    Tap,
    TeachingView,
    apply_key_actions,
)

ACTIONS = (0, 1, 2)
QUIET = {"look_away_probability": 0.0, "unsure_probability": 0.0, "mistake_rate": 0.0}
"""No look-aways, no "I don't know", no mistakes: the tests that look at one behaviour at a time."""


class Game:
    """What the oracle reads: the harness' time."""

    now = 0.0


class Oracle:
    """The expert's action from a rule of time; it notes the times it was asked (the participant's looks)."""

    def __init__(self, rule):
        self.rule = rule
        self.looks = []
        self.resets = 0

    def reset(self, env):
        self.resets += 1

    def act(self, env, observation):
        self.looks.append(env.now)
        return self.rule(env.now)

    def observe(self, executed_action):
        """Stateless."""


class GateKeys:
    """A gate behind the press methods of ``LiveSession`` (no time argument: the harness' clock)."""

    def __init__(self, gate, game):
        self.gate, self.game = gate, game

    def press_action(self, action):
        self.gate.press_action(action, self.game.now)

    def release_action(self, action):
        self.gate.release_action(action)

    def reward(self):
        self.gate.reward(self.game.now)

    def punish(self):
        self.gate.punish(self.game.now)

    def press_unsure(self):
        self.gate.press_unsure(self.game.now)

    def release_unsure(self):
        self.gate.release_unsure()


def drive(participant, seconds, *, dt=0.01, own_action=lambda t: 0, query=lambda t: False, game=None, decision_s=0.1):
    """Run the game for ``seconds``: (time, key action) pairs, (time, given) per decision, the game."""
    game = game or Game()
    gate = FeedbackGate()
    keys = GateKeys(gate, game)
    actions, decisions = [], []
    previous, step, next_decision = None, 0, 0.0
    for i in range(int(round(seconds / dt))):
        game.now = now = i * dt
        view = TeachingView(
            env=game, observation=None, episode=1, episode_step=step, previous_action=previous, query_shown=query(now)
        )
        done = participant.act(view, now)
        apply_key_actions(done, keys)
        actions += [(now, a) for a in done]
        if now + 1e-9 >= next_decision:
            given = gate.next_feedback(now)
            decisions.append((now, given))
            feedback = None if given is None else given.feedback
            previous = feedback.action if isinstance(feedback, Correction) else own_action(now)
            step += 1
            next_decision += decision_s
    return actions, decisions, game


def participant(oracle, seed=0, **settings):
    return HumanLikeParticipant(HumanLikeSettings(**settings), oracle, ACTIONS, np.random.default_rng(seed))


def stretches(actions):
    """(press time, release time, action) of every held correction."""
    held, out = {}, []
    for t, a in actions:
        if isinstance(a, PressCorrection):
            assert not held, f"a second key pressed at {t} while {held} is held"
            held[a.action] = t
        elif isinstance(a, ReleaseCorrection):
            out.append((held.pop(a.action), t, a.action))
    return out


# ---------------------------------------------------------------------- settings
def test_the_defaults_are_the_protocols_assumptions():
    s = HumanLikeSettings()
    assert (s.minimum_reaction_s, s.reaction_shape, s.reaction_scale) == (0.2, 2.0, 0.28)
    assert (s.correct_probability, s.query_correct_probability, s.punish_probability) == (0.6, 0.9, 0.1)
    assert (s.reward_probability, s.query_reward_probability) == (0.15, 0.5)
    assert (s.stretch_min_s, s.stretch_max_s, s.look_away_min_s, s.look_away_max_s) == (0.5, 2.5, 2.0, 6.0)
    assert (s.look_away_probability, s.unsure_probability, s.mistake_rate) == (0.02, 0.01, 0.2)
    assert s.mean_reaction_s == pytest.approx(0.76)


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        ("correct_probability", 1.5, r"correct_probability must lie in \[0, 1\], got 1.5"),
        ("query_reward_probability", -0.1, r"query_reward_probability must lie in \[0, 1\], got -0.1"),
        ("mistake_rate", True, r"mistake_rate must lie in \[0, 1\], got True"),
        ("reaction_scale", 0.0, "reaction_scale must be > 0, got 0.0"),
        ("minimum_reaction_s", -0.2, "minimum_reaction_s must be >= 0, got -0.2"),
        ("stretch_max_s", 0.3, r"stretch_max_s \(at least stretch_min_s\) must be >= 0.5, got 0.3"),
        ("look_away_max_s", 1.0, r"look_away_max_s \(at least look_away_min_s\) must be >= 2, got 1.0"),
    ],
)
def test_settings_errors_name_the_field_the_expected_range_and_the_value(field, value, message):
    with pytest.raises(SessionError, match=message):
        HumanLikeSettings(**{field: value})


def test_a_tap_is_an_evaluation_or_unsure():
    assert Tap(REWARD).kind == FeedbackKind.REWARD and Tap(UNSURE).kind == FeedbackKind.UNSURE
    with pytest.raises(SessionError, match=r"a tap is REWARD, PUNISHMENT or UNSURE, got Correction\(action=1\)"):
        Tap(Correction(1))


# ---------------------------------------------------------------------- timing
def test_a_look_is_acted_on_a_reaction_time_later_minimum_plus_gamma():
    """Each look the oracle changes its mind, so every look releases and presses: its gap is one reaction time."""
    calls = iter(range(10**9))
    oracle = Oracle(lambda t: 1 + next(calls) % 2)  # 1, 2, 1, 2 ... at successive looks
    person = participant(oracle, correct_probability=1.0, stretch_min_s=50.0, stretch_max_s=60.0, **QUIET)
    actions, _, _ = drive(person, 1200.0, dt=0.005)
    presses = [t for t, a in actions if isinstance(a, PressCorrection)]
    gaps = np.array(presses) - np.array(oracle.looks[: len(presses)])
    assert len(gaps) > 1200
    assert gaps.min() >= 0.2
    assert gaps.mean() == pytest.approx(0.2 + 2 * 0.28, abs=0.04)
    assert person.tally.mean_reaction_s == pytest.approx(gaps.mean(), rel=1e-3)
    assert np.allclose(oracle.looks[1 : len(presses)], presses[:-1])  # it looks again when it acts


# ---------------------------------------------------------------------- held corrections
def test_a_held_correction_repeats_at_every_decision_of_its_stretch_and_stops_at_the_release():
    oracle = Oracle(lambda t: 1)  # the agent's own action is 0: always wrong
    person = participant(oracle, correct_probability=1.0, **QUIET)
    actions, decisions, _ = drive(person, 60.0)
    held = stretches(actions)
    assert len(held) > 10
    for pressed, released, action in held:
        assert action == 1
        during = [given for t, given in decisions if pressed <= t < released]
        assert len(during) >= 4  # 0.5 s at 10 Hz
        assert during[0].feedback == Correction(1) and not during[0].repeat
        assert all(g.feedback == Correction(1) and g.repeat for g in during[1:])
        after = next(given for t, given in decisions if t >= released)
        assert after is None or not after.repeat  # no repeat after the release (only a new press)


def test_corrections_are_held_for_stretches_of_half_a_second_to_two_and_a_half():
    oracle = Oracle(lambda t: 1)
    person = participant(oracle, correct_probability=1.0, **QUIET)
    actions, _, _ = drive(person, 300.0)
    lengths = np.array([released - pressed for pressed, released, _ in stretches(actions)])
    assert len(lengths) > 50
    assert lengths.min() >= 0.5 and lengths.max() <= 2.5 + 0.01
    assert lengths.min() < 0.7 and lengths.max() > 2.3  # drawn over the whole range
    assert person.tally.held_seconds == pytest.approx(lengths.sum())
    assert person.tally.stretches == len(lengths) + (person.held_action is not None)  # the last may be held on


def test_a_held_key_is_released_early_when_the_oracle_changes_and_the_new_key_pressed():
    rule = lambda t: 1 if int(t) % 2 == 0 else 2  # noqa: E731 (the right key changes every second)
    oracle = Oracle(rule)
    person = participant(oracle, correct_probability=1.0, **QUIET)
    actions, _, _ = drive(person, 200.0)
    held = stretches(actions)
    early = [(p, r, a) for p, r, a in held if r - p < 0.5]
    assert len(early) > 10, "stretches are cut short by the change"
    presses = {t: a.action for t, a in actions if isinstance(a, PressCorrection)}
    assert all(released - pressed <= 2.5 + 0.01 for pressed, released, _ in held)
    for pressed, released, action in early:  # released a reaction after a look that saw the other key is right
        assert any(pressed <= t < released and rule(t) != action for t in oracle.looks)  # maybe as it pressed
        assert presses.get(released) == 3 - action  # and the new right key pressed at once, as a new decision


def test_no_decision_running_releases_a_held_key_and_no_look_is_made():
    oracle = Oracle(lambda t: 1)
    person = participant(oracle, correct_probability=1.0, **QUIET)
    game, now, done = Game(), 0.0, []
    while person.held_action is None:
        view = TeachingView(env=game, observation=None, episode=1, episode_step=0, previous_action=0, query_shown=False)
        done += person.act(view, now)
        now += 0.05
    looks = len(oracle.looks)
    assert done[-1] == PressCorrection(1)
    assert person.act(None, now) == (ReleaseCorrection(1),)
    assert person.held_action is None
    assert person.act(None, now + 10.0) == () and len(oracle.looks) == looks


# ---------------------------------------------------------------------- taps, the smiley, mistakes
def _feedback_rate(query_shown):
    """Key actions that give feedback (presses and taps) per look, the agent right half of the time."""
    oracle = Oracle(lambda t: 1)
    person = participant(oracle, seed=3)
    actions, _, _ = drive(person, 1500.0, dt=0.02, own_action=lambda t: int(t * 10) % 2, query=lambda t: query_shown)
    given = [a for _, a in actions if isinstance(a, PressCorrection | Tap)]
    return len(given) / person.tally.looks, Counter(type(a).__name__ for a in given)


def test_the_smiley_raises_the_feedback_rate():
    plain, plain_kinds = _feedback_rate(False)
    asked, asked_kinds = _feedback_rate(True)
    assert asked > 1.25 * plain
    assert asked_kinds["Tap"] > 1.5 * plain_kinds["Tap"]  # rewards especially: 0.5 against 0.15
    assert plain_kinds["PressCorrection"] > 0 and plain_kinds["Tap"] > 0


def test_mistakes_at_the_set_rate_wrong_keys_and_flipped_evaluations():
    wrong = Oracle(lambda t: 1)  # the agent's own action 0 is wrong: corrections
    person = participant(wrong, correct_probability=1.0, look_away_probability=0.0, unsure_probability=0.0)
    actions, _, _ = drive(person, 3000.0, dt=0.02)
    presses = [a.action for _, a in actions if isinstance(a, PressCorrection)]
    assert len(presses) > 1000
    # a wrong key is released at the next look and the right one pressed: mistakes among the presses
    assert np.mean([a != 1 for a in presses]) == pytest.approx(0.2, abs=0.035)
    assert set(presses) == {0, 1, 2}  # the wrong key is either other action
    assert person.tally.mistakes == sum(a != 1 for a in presses)

    right = Oracle(lambda t: 1)  # the agent's own action 1 is right: rewards, flipped to punishments
    person = participant(right, reward_probability=1.0, look_away_probability=0.0, unsure_probability=0.0)
    actions, _, _ = drive(person, 1000.0, dt=0.02, own_action=lambda t: 1)
    taps = [a.feedback for _, a in actions if isinstance(a, Tap)]
    assert len(taps) > 800 and set(taps) == {REWARD, PUNISHMENT}
    assert np.mean([f == PUNISHMENT for f in taps]) == pytest.approx(0.2, abs=0.035)
    assert person.tally.mistakes == taps.count(PUNISHMENT) == person.tally.taps[FeedbackKind.PUNISHMENT]


def test_the_smiley_is_sometimes_answered_with_i_dont_know():
    person = participant(Oracle(lambda t: 1), unsure_probability=0.2)
    actions, decisions, _ = drive(person, 300.0, query=lambda t: True)
    unsure = [a for _, a in actions if a == Tap(UNSURE)]
    assert len(unsure) == person.tally.taps[FeedbackKind.UNSURE] > 20
    assert sum(g is not None and g.feedback == UNSURE for _, g in decisions) == len(unsure)  # tapped: no repeats


# ---------------------------------------------------------------------- look-aways
def test_look_aways_release_every_key_and_leave_silences_of_two_to_six_seconds():
    """With a near-constant reaction (0.2 s, 0.21 s in steps of 0.01 s) the looks come at once, except after a look-away."""
    oracle = Oracle(lambda t: 1)
    person = participant(
        oracle, correct_probability=1.0, look_away_probability=0.01, reaction_shape=1.0, reaction_scale=1e-6
    )
    actions, _, _ = drive(person, 1200.0)
    looks = np.array(oracle.looks)
    silences = [(start, gap) for start, gap in zip(looks[:-1], np.diff(looks), strict=True) if gap > 1.0]
    assert len(silences) == person.tally.look_aways > 10
    released = 0
    for start, gap in silences:
        away = start + 0.21  # the look after the one at ``start`` looked away
        assert 2.0 + 0.21 - 1e-6 <= gap <= 6.0 + 0.21 + 0.011
        keys = [(t, a) for t, a in actions if isinstance(a, PressCorrection | ReleaseCorrection) and t <= away + 1e-6]
        assert not keys or isinstance(keys[-1][1], ReleaseCorrection), f"a key is held during the look-away at {away}"
        released += bool(keys) and keys[-1][0] == pytest.approx(away)
        assert not [a for t, a in actions if away + 1e-6 < t < start + gap - 1e-6]  # silence: no key action at all
    assert released > 5  # look-aways let go of a held key


# ---------------------------------------------------------------------- determinism, the oracle
def test_the_same_seed_gives_the_same_key_actions():
    def run(seed):
        person = participant(Oracle(lambda t: 1 if int(t) % 3 else 2), seed=seed)
        actions, _, _ = drive(person, 120.0, own_action=lambda t: int(t * 10) % 3, query=lambda t: int(t) % 4 == 0)
        return actions

    first = run(7)
    assert len(first) > 30
    assert run(7) == first
    assert run(8) != first


def test_the_oracle_is_reset_once_per_episode():
    oracle = Oracle(lambda t: 1)
    person = participant(oracle, **QUIET)
    game = Game()
    for episode, start in ((1, 0.0), (2, 30.0)):
        for i in range(200):
            view = TeachingView(game, None, episode, i, 0, False)
            person.act(view, start + 0.1 * i)
        person.act(None, start + 25.0)
    assert oracle.resets == 2 and len(oracle.looks) > 20
