"""A simulated participant that teaches in closed loop, as a person at the study's keyboard does.

``HumanLikeParticipant`` (``session.humanlike``) holds a correction for a drawn stretch of time,
open loop; on Skiing a held key turns the skier one heading step about every other decision, so
its holds overshoot the turn and most of its corrections label the overshoot. A person watches
the skier while steering. ``ClosedLoopParticipant`` does:

- **looks** at the game every ``look_interval_s`` (and every ``monitor_interval_s`` while a key is
  down) and sees what the screen shows: the agent's last action, the expert's intention for the
  state (``intention``: the task's oracle, a person's idea of the right move) and, where the task
  says it (``Task.correction_remaining``: Skiing's heading steps still to turn), how much of the
  current correction is left;
- **reacts late**: what it decides at a look happens one reaction time later, minimum +
  Gamma(shape, scale) s (TAMER's model of the human response delay, the paper's Eq. 8 and
  Sect. 3.3), so a correction or an evaluation lands on a later decision than the one it judged;
- **holds** a correction (style ``hold``) until it sees the turn done (the intention is no longer
  the held key, or at most ``anticipation`` steps are left) and **releases** one reaction time
  later (``release_fraction`` of a reaction time: letting go is a simpler response than choosing
  a key), or **taps** it (one decision);
- **rewards and punishes** the agent's own last action (never one it corrected itself), at its
  style's rates, more often rewards than punishments where the style says so;
- **notices the smiley** at a look with ``notice_probability`` and, one reaction time later, is
  more engaged while it is shown (``query_engagement``);
- **tires**: its engagement falls linearly by ``fatigue`` over ``session_s`` and its reaction time
  grows by ``fatigue`` of itself;
- **errs**: a slip at ``mistake_rate`` (a wrong key, a flipped evaluation), at
  ``region_mistake_rate`` where the state it judges lies in the task's inconsistency region
  (Sect. 3.2.2: a person is inconsistent in some situations);
- **looks away** now and then (every key released, no looks for a while).

A ``ParticipantStyle`` holds those numbers; ``draw_style`` draws one from the ``POPULATION`` of
styles (holders, tappers, sparse and eager teachers), each a range per number, from a seed.
``EXPERT_STYLE`` is the capacity check's participant: the same interface limits (its reaction
time, one feedback per decision) with no slips, no evaluations and every error of the agent corrected.

``act(view, now)`` returns key actions (``session.humanlike``'s ``PressCorrection``,
``ReleaseCorrection``, ``Tap``) to play on the live session (``apply_key_actions``) or to turn into
key events (the app's ``--script``); it may be called every frame and costs nothing between its
looks. Every draw comes from the one generator it is given, in a fixed order.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

from common.checks import require_at_least, require_fractions, require_positive
from learner import PUNISHMENT, REWARD
from session.errors import SessionError
from session.humanlike import KeyAction, PressCorrection, ReleaseCorrection, Tap
from session.oracle import EpisodeOracle
from session.teacher import TeachingView
from tasks import Oracle, StateRegion

_FRACTIONS = (
    "correct_probability",
    "reward_probability",
    "punish_probability",
    "notice_probability",
    "fatigue",
    "mistake_rate",
    "look_away_probability",
    "release_fraction",
    "abort_probability",
)


@dataclass(frozen=True)
class ParticipantStyle:
    """How one simulated participant teaches (times in seconds; probabilities per look)."""

    name: str
    """The style's family: holder, tapper, sparse, eager (``POPULATION``) or expert."""
    minimum_reaction_s: float = 0.2
    """No reaction is faster: a reaction time is this plus Gamma(``reaction_shape``, ``reaction_scale``)."""
    reaction_shape: float = 2.0
    reaction_scale: float = 0.28
    look_interval_s: float = 0.3
    """Time between looks while no key is down."""
    monitor_interval_s: float = 0.1
    """Time between looks while a correction key is down (a person watches the turn it steers)."""
    hold: bool = True
    """Hold a correction until the turn is done (else tap it: one decision)."""
    anticipation: int = 1
    """Release when at most this many steps of the correction are left (``Task.correction_remaining``)."""
    release_fraction: float = 0.6
    """A release follows its look by this share of a reaction time."""
    abort_probability: float = 0.7
    """When a planned correction is due and the game now wants another key, the chance that it holds back (a
    planned response can be stopped until shortly before it is made: the stop-signal paradigm)."""
    correct_probability: float = 0.6
    """At a look where the agent's action is not the intention: the chance of correcting it."""
    reward_probability: float = 0.1
    """At a look where the agent's own last action is the intention: the chance of tapping reward."""
    punish_probability: float = 0.1
    """At a look where it is not and it does not correct: the chance of tapping punishment."""
    notice_probability: float = 0.7
    """At a look while the smiley is shown: the chance of noticing it (one reaction time later it counts)."""
    query_engagement: float = 1.5
    """While a noticed smiley is shown, the chances of correcting and rewarding are multiplied by this (capped at 1)."""
    fatigue: float = 0.2
    """Over ``session_s`` the chances fall linearly to (1 - fatigue) of themselves, the reaction time grows by it."""
    session_s: float = 600.0
    """The session's length, over which it tires."""
    mistake_rate: float = 0.05
    """Slips: a wrong key, a flipped evaluation."""
    region_mistake_rate: float | None = None
    """Its mistake rate where the judged state lies in the task's inconsistency region (None: ``mistake_rate``)."""
    look_away_probability: float = 0.01
    """Chance per look of looking away (keys released, no looks) for Uniform(2, 6) s."""

    def __post_init__(self) -> None:
        require_fractions(self, _FRACTIONS, error=SessionError)
        if self.region_mistake_rate is not None:
            require_fractions(self, ("region_mistake_rate",), error=SessionError)
        require_at_least(self.minimum_reaction_s, "minimum_reaction_s", 0.0, error=SessionError)
        for name in ("reaction_shape", "reaction_scale", "look_interval_s", "monitor_interval_s", "session_s"):
            require_positive(getattr(self, name), name, error=SessionError)
        require_at_least(self.query_engagement, "query_engagement", 1.0, error=SessionError)
        if not isinstance(self.anticipation, int) or self.anticipation < 0:
            raise SessionError(f"anticipation must be an int >= 0, got {self.anticipation!r}")

    @property
    def mean_reaction_s(self) -> float:
        """minimum + shape * scale, before fatigue."""
        return self.minimum_reaction_s + self.reaction_shape * self.reaction_scale

    def as_dict(self) -> dict[str, Any]:
        return {f.name: getattr(self, f.name) for f in fields(self)}


Range = tuple[float, float]


@dataclass(frozen=True)
class StyleFamily:
    """A family of styles: fixed choices and a range per drawn number (drawn uniformly)."""

    name: str
    fixed: Mapping[str, object]
    ranges: Mapping[str, Range]

    def draw(self, rng: np.random.Generator) -> ParticipantStyle:
        """One style of the family (the numbers drawn in ``ranges``' order; integers rounded)."""
        values: dict[str, object] = dict(self.fixed)
        for name, (low, high) in self.ranges.items():
            value = float(rng.uniform(low, high))
            values[name] = int(round(value)) if name == "anticipation" else value
        return ParticipantStyle(self.name, **values)


_PERSON = {
    "minimum_reaction_s": (0.15, 0.25),
    "reaction_scale": (0.2, 0.35),
    "notice_probability": (0.5, 0.95),
    "fatigue": (0.0, 0.4),
    "mistake_rate": (0.02, 0.12),
    "look_away_probability": (0.0, 0.02),
    "region_mistake_rate": (0.3, 0.6),
    "release_fraction": (0.3, 0.6),
}
"""What every family shares (ranges): simple visual reaction times of 0.2-0.3 s with a tail (TAMER's
Gamma(2, 0.28 s) fit), attention that may not catch the smiley, fatigue, slips, and a region of the task
where it is inconsistent (Sect. 3.2.2)."""

POPULATION: tuple[StyleFamily, ...] = (
    StyleFamily(
        "holder",
        {"hold": True},
        _PERSON | {"look_interval_s": (0.2, 0.4), "anticipation": (2, 5), "correct_probability": (0.5, 0.8),
               "abort_probability": (0.5, 0.9),
                   "reward_probability": (0.02, 0.1), "punish_probability": (0.02, 0.1)},
    ),
    StyleFamily(
        "tapper",
        {"hold": False},
        _PERSON | {"look_interval_s": (0.15, 0.3), "correct_probability": (0.5, 0.8), "abort_probability": (0.5, 0.9),
                   "reward_probability": (0.05, 0.2), "punish_probability": (0.05, 0.2)},
    ),
    StyleFamily(
        "sparse",
        {"hold": True},
        _PERSON | {"look_interval_s": (0.5, 1.0), "anticipation": (0, 2), "correct_probability": (0.2, 0.4),
               "abort_probability": (0.0, 0.4),
                   "reward_probability": (0.0, 0.05), "punish_probability": (0.0, 0.05)},
    ),
    StyleFamily(
        "eager",
        {"hold": True},
        _PERSON | {"look_interval_s": (0.15, 0.3), "anticipation": (2, 5), "correct_probability": (0.7, 0.95),
               "abort_probability": (0.5, 0.9),
                   "reward_probability": (0.2, 0.5), "punish_probability": (0.1, 0.3),
                   "query_engagement": (1.2, 2.0)},
    ),
)
"""The simulated population (the protocol gives the sources of each range)."""

EXPERT_STYLE = ParticipantStyle(
    "expert",
    look_interval_s=1 / 15,
    monitor_interval_s=1 / 15,
    hold=True,
    anticipation=3,
    release_fraction=0.3,
    abort_probability=1.0,
    correct_probability=1.0,
    reward_probability=0.0,
    punish_probability=0.0,
    notice_probability=1.0,
    query_engagement=1.0,
    fatigue=0.0,
    mistake_rate=0.0,
    look_away_probability=0.0,
)
"""The capacity check: a person's reaction time and one feedback per decision, no slips, every error corrected."""


def draw_style(rng: np.random.Generator) -> ParticipantStyle:
    """A participant of ``POPULATION``: a family drawn uniformly, then its numbers (``StyleFamily.draw``)."""
    family = POPULATION[int(rng.integers(len(POPULATION)))]
    return family.draw(rng)


@dataclass
class ParticipantTally:
    """What the participant did (performed key actions only)."""

    looks: int = 0
    presses: int = 0
    """Correction keys pressed (held or tapped)."""
    taps: Counter = field(default_factory=Counter)
    """'reward' / 'punishment' -> taps."""
    mistakes: int = 0
    noticed_queries: int = 0
    aborted: int = 0
    """Planned corrections held back because the game had changed by the time they were due."""
    look_aways: int = 0
    held_seconds: float = 0.0
    reactions: int = 0
    reaction_seconds: float = 0.0

    @property
    def mean_reaction_s(self) -> float:
        return self.reaction_seconds / self.reactions if self.reactions else 0.0


@dataclass(frozen=True, slots=True)
class _Pending:
    """A key action decided at a look, due at ``at``."""

    at: float
    action: KeyAction
    looked_at: float
    mistaken: bool = False


_EPSILON = 1e-6
"""Seconds: a time due within this of ``now`` counts as due (sums of frame times are not exact)."""

Remaining = Callable[[Any, Any], int | None]
"""How many steps of the current correction are left at (env, observation) (``Task.correction_remaining``)."""


class ClosedLoopParticipant:
    """A person at the keyboard who watches the agent (module docstring); ``act(view, now)`` gives key actions."""

    def __init__(
        self,
        style: ParticipantStyle,
        oracle: Oracle,
        actions: Sequence[int],
        rng: np.random.Generator,
        *,
        region: StateRegion | None = None,
        remaining: Remaining | None = None,
    ) -> None:
        if style.region_mistake_rate is not None and region is None:
            raise SessionError(f"style {style.name!r} errs more in a region, but no region was given")
        self.style = style
        self.region = region
        self.remaining = remaining
        self._expert = EpisodeOracle(oracle)
        self.actions = tuple(int(a) for a in actions)
        if not self.actions:
            raise SessionError("expected at least one action with a key, got none")
        self.rng = rng
        self.tally = ParticipantTally()
        self.begin_session()

    # ------------------------------------------------------------------ state
    def begin_session(self) -> None:
        """A new teaching screen: nothing held or pending; its clock of fatigue starts at the first call."""
        self._started: float | None = None
        self._next_look: float | None = None
        self._pending: list[_Pending] = []
        self._held: int | None = None
        self._held_since = 0.0
        self._releasing = False
        self._corrected_at: tuple[int, int] | None = None
        self._engaged_until_query_ends = False
        self._noticing_at: float | None = None

    @property
    def held_action(self) -> int | None:
        return self._held

    def _tiredness(self, now: float) -> float:
        """0 at the session's start, ``fatigue`` at its end."""
        elapsed = 0.0 if self._started is None else now - self._started
        return self.style.fatigue * min(1.0, max(0.0, elapsed / self.style.session_s))

    def _reaction(self, now: float) -> float:
        s = self.style
        return (s.minimum_reaction_s + float(self.rng.gamma(s.reaction_shape, s.reaction_scale))) * (
            1.0 + self._tiredness(now)
        )

    # ------------------------------------------------------------------ acting
    def act(self, view: TeachingView | None, now: float) -> tuple[KeyAction, ...]:
        """Its key actions at ``now`` (usually none); ``view`` is the game now, None while no decision runs."""
        if self._started is None:
            self._started = now
        if view is None:  # between episodes: let go of everything, look again once the game runs
            self._pending.clear()
            self._next_look = None
            self._engaged_until_query_ends = False
            return self._release(now)
        out: list[KeyAction] = []
        if self._pending and now + _EPSILON >= self._pending[0].at:
            out += self._perform_due(now, view)
        if self._noticing_at is not None and now + _EPSILON >= self._noticing_at:
            self._noticing_at = None
            self._engaged_until_query_ends = view.query_shown
        if not view.query_shown:
            self._engaged_until_query_ends = False
        if self._next_look is None or now + _EPSILON >= self._next_look:
            out += self._look(view, now)
        return tuple(out)

    def _perform_due(self, now: float, view: TeachingView) -> list[KeyAction]:
        out: list[KeyAction] = []
        while self._pending and now + _EPSILON >= self._pending[0].at:
            pending = self._pending.pop(0)
            action = pending.action
            self.tally.reactions += 1
            self.tally.reaction_seconds += now - pending.looked_at
            if isinstance(action, ReleaseCorrection):
                if self._held == action.action:
                    out += self._release(now)
                continue
            if isinstance(action, PressCorrection):
                if not pending.mistaken and self._expert.action(view.env, view.observation, self._episode(view)) != (
                    action.action
                ) and self.rng.random() < self.style.abort_probability:
                    self.tally.aborted += 1
                    continue
                out += self._release(now) if self._held is not None else ()
                out.append(action)
                self.tally.presses += 1
                self._corrected_at = (view.episode, view.episode_step)
                if self.style.hold:
                    self._held, self._held_since = action.action, now
                else:  # a tap of the correction key: it is taken by the next decision
                    out.append(ReleaseCorrection(action.action))
            else:
                out.append(action)
                self.tally.taps[action.kind] += 1
            self.tally.mistakes += pending.mistaken
        return out

    def _release(self, now: float) -> tuple[KeyAction, ...]:
        self._releasing = False
        if self._held is None:
            return ()
        released, self._held = self._held, None
        self.tally.held_seconds += now - self._held_since
        return (ReleaseCorrection(released),)

    def _chance(self, base: float, now: float) -> float:
        engaged = self.style.query_engagement if self._engaged_until_query_ends else 1.0
        return min(1.0, base * engaged) * (1.0 - self._tiredness(now))

    def _look(self, view: TeachingView, now: float) -> list[KeyAction]:
        """One look: what it sees now, and what it will do a reaction time later (draws in a fixed order)."""
        s, rng = self.style, self.rng
        if view.previous_action is None and self._held is None:  # nothing to judge yet
            self._next_look = now + s.look_interval_s
            return []
        self.tally.looks += 1
        if rng.random() < s.look_away_probability:
            self.tally.look_aways += 1
            self._pending.clear()
            self._next_look = now + float(rng.uniform(2.0, 6.0))
            return list(self._release(now))
        unnoticed = view.query_shown and not self._engaged_until_query_ends and self._noticing_at is None
        if unnoticed and rng.random() < s.notice_probability:
            self.tally.noticed_queries += 1
            self._noticing_at = now + self._reaction(now)
        intention = self._expert.look(view)
        if self._held is not None:
            self._next_look = now + s.monitor_interval_s
            if not self._releasing and self._turn_done(view, intention):
                self._releasing = True
                self._schedule(now + s.release_fraction * self._reaction(now), ReleaseCorrection(self._held), now)
            return []
        self._next_look = now + s.look_interval_s
        if self._pending:  # it has already decided what to do; it waits to see it done
            return []
        agent = view.previous_action
        own = self._corrected_at is not None and self._corrected_at[0] == view.episode
        own = own and view.episode_step - self._corrected_at[1] <= 1
        if agent != intention:
            if rng.random() < self._chance(s.correct_probability, now) and intention in self.actions:
                key, mistaken = self._maybe_wrong_key(intention, view)
                self._schedule(now + self._reaction(now), PressCorrection(key), now, mistaken)
            elif not own and rng.random() < self._chance(s.punish_probability, now):
                self._evaluate(good=False, view=view, now=now)
        elif not own and rng.random() < self._chance(s.reward_probability, now):
            self._evaluate(good=True, view=view, now=now)
        return []

    @staticmethod
    def _episode(view: TeachingView) -> tuple[int, int]:
        """The episode's name for ``EpisodeOracle`` (as ``EpisodeOracle.look`` names it)."""
        return (id(view.env), view.episode)

    def _turn_done(self, view: TeachingView, intention: int) -> bool:
        """The held key is no longer the intention, or at most ``anticipation`` steps of it are left."""
        if intention != self._held:
            return True
        if self.remaining is None:
            return False
        left = self.remaining(view.env, view.observation)
        return left is not None and left <= self.style.anticipation

    def _mistake_rate(self, view: TeachingView) -> float:
        s = self.style
        regional = s.region_mistake_rate is not None and self.region is not None
        if regional and self.region.contains(view.env, view.observation):
            return s.region_mistake_rate
        return s.mistake_rate

    def _maybe_wrong_key(self, intention: int, view: TeachingView) -> tuple[int, bool]:
        if self.rng.random() < self._mistake_rate(view):
            others = [a for a in self.actions if a != intention]
            if others:
                return int(self.rng.choice(others)), True
        return intention, False

    def _evaluate(self, *, good: bool, view: TeachingView, now: float) -> None:
        mistaken = bool(self.rng.random() < self._mistake_rate(view))
        self._schedule(now + self._reaction(now), Tap(REWARD if good != mistaken else PUNISHMENT), now, mistaken)

    def _schedule(self, at: float, action: KeyAction, looked_at: float, mistaken: bool = False) -> None:
        self._pending.append(_Pending(at, action, looked_at, mistaken))
        self._pending.sort(key=lambda p: p.at)


def tally_as_dict(tally: ParticipantTally) -> dict[str, Any]:
    """The tally as JSON-ready data."""
    out: dict[str, Any] = {}
    for f in fields(tally):
        value = getattr(tally, f.name)
        out[f.name] = {str(k): v for k, v in value.items()} if isinstance(value, Counter) else value
    out["mean_reaction_s"] = tally.mean_reaction_s
    return out
