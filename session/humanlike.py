"""A scripted participant that teaches the way people do: it holds corrections, taps evaluations, reacts late.

The tapping rules (``session.scripted.ScriptedTeacher``) give at most one piece of
feedback per look. People at the study's keyboard (paper Sect. 4.1.2) teach
otherwise: they hold a correction key down over a stretch of the slope (the
``session.gate.FeedbackGate`` repeats it at every decision, as in the authors'
interface), tap rewards and punishments, react late, look away, err, and answer the
smiley more often. ``HumanLikeParticipant`` is that person, as key actions:

- it looks at the game at a time t and decides from what it sees then (a
  ``TeachingView``); its key action happens at t + a reaction time, drawn as
  minimum + Gamma(shape, scale) s (TAMER's model of the human response delay, the
  paper's Eq. 8 in Sect. 3.3), so a late correction lands on a later decision; it looks again at
  the moment it acts (one reaction time after a look with no action);
- "the agent's action" is the correction it holds while it holds one (the agent
  executes it), else a_{t-1}. Where it differs from the oracle's action, it presses
  and holds the oracle's key (``correct_probability``, more with the smiley), else it
  may tap punishment; where they agree it may tap reward (more with the smiley);
- a held key is kept for Uniform(``stretch_min_s``, ``stretch_max_s``) s, and
  released early at a look where the oracle's action is no longer the held one (that
  look may press the new right key, as a new decision);
- it never judges an action it corrected itself (a held key, or the decision that
  executed it still on screen after the release);
- now and then it looks away (every held key released, no looks for a few seconds),
  says "I don't know" to the smiley, or errs: a correction holds another action's key,
  an evaluation is flipped (``mistake_rate``);
- given a region of the task (``region``, the task's ``tasks.StateRegion``) and a
  ``region_mistake_rate``, it errs at that rate instead at looks where the state it
  judges (the view's environment and observation at the look) lies in the region: a
  person "inconsistent in some situations" (Sect. 3.2.2), as the regional simulated
  teacher of ``session.simulated`` (Sect. 4.1.1). Without a ``region_mistake_rate`` it
  makes the same draws as ever.

``act(view, now)`` may be called at any rate (every frame of the app); ``view=None``
means no decision is running (between episodes): held keys are released. All draws
come from the one generator it is given, in a fixed order: the same seed gives the
same key actions. ``apply_key_actions`` plays them on anything with the press methods
of ``session.live.teaching.LiveSession``, so a benchmark can drive a live session without
pygame; the app's scripted participant turns them into key events instead.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from common.checks import require_at_least, require_fractions, require_positive
from common.vocabulary import FeedbackKind
from learner import PUNISHMENT, REWARD, UNSURE, Evaluation, Unsure
from session.errors import SessionError
from session.oracle import EpisodeOracle
from session.teacher import TeachingView
from tasks import Oracle, StateRegion

_CHANCES = (
    "correct_probability",
    "query_correct_probability",
    "punish_probability",
    "reward_probability",
    "query_reward_probability",
    "look_away_probability",
    "unsure_probability",
    "mistake_rate",
)


@dataclass(frozen=True)
class HumanLikeSettings:
    """How the human-like participant teaches (the fixed assumptions of the benchmark protocol; times in s)."""

    minimum_reaction_s: float = 0.2
    """No one reacts faster: a reaction time is this plus Gamma(``reaction_shape``, ``reaction_scale``) s."""
    reaction_shape: float = 2.0
    """Gamma shape of the reaction time (TAMER's Gamma(2, 0.28) s, the paper's Eq. 8)."""
    reaction_scale: float = 0.28
    """Gamma scale of the reaction time in seconds."""
    correct_probability: float = 0.6
    """Chance of pressing and holding a correction key at a look where the agent's action is not the oracle's."""
    query_correct_probability: float = 0.9
    """The same chance while the smiley (the agent's query) is shown."""
    punish_probability: float = 0.1
    """At such a look, if it does not correct: the chance of tapping punishment."""
    reward_probability: float = 0.15
    """Chance of tapping reward at a look where the agent's action is the oracle's."""
    query_reward_probability: float = 0.5
    """The same chance while the smiley is shown."""
    stretch_min_s: float = 0.5
    """Shortest stretch a correction key is held for (the stretch is drawn uniformly)."""
    stretch_max_s: float = 2.5
    """Longest stretch a correction key is held for."""
    look_away_probability: float = 0.02
    """Chance per look of looking away: every held key is released and there are no looks for a while."""
    look_away_min_s: float = 2.0
    """Shortest look-away (drawn uniformly)."""
    look_away_max_s: float = 6.0
    """Longest look-away."""
    unsure_probability: float = 0.01
    """Chance per look with the smiley shown of tapping "I don't know" instead of judging."""
    mistake_rate: float = 0.2
    """Share of wrong feedback: a correction holds another action's key, an evaluation is flipped."""
    region_mistake_rate: float | None = None
    """The share of wrong feedback at looks where the judged state lies in the participant's region
    (Sect. 3.2.2); None: ``mistake_rate`` everywhere (and no region is needed)."""

    def __post_init__(self) -> None:
        require_fractions(self, _CHANCES, error=SessionError)
        if self.region_mistake_rate is not None:
            require_fractions(self, ("region_mistake_rate",), error=SessionError)
        require_at_least(self.minimum_reaction_s, "minimum_reaction_s", 0.0, error=SessionError)
        require_positive(self.reaction_shape, "reaction_shape", error=SessionError)
        require_positive(self.reaction_scale, "reaction_scale", error=SessionError)
        require_positive(self.stretch_min_s, "stretch_min_s", error=SessionError)
        require_at_least(
            self.stretch_max_s, "stretch_max_s (at least stretch_min_s)", self.stretch_min_s, error=SessionError
        )
        require_positive(self.look_away_min_s, "look_away_min_s", error=SessionError)
        require_at_least(
            self.look_away_max_s, "look_away_max_s (at least look_away_min_s)", self.look_away_min_s, error=SessionError
        )

    @property
    def mean_reaction_s(self) -> float:
        """The mean reaction time: minimum + shape * scale."""
        return self.minimum_reaction_s + self.reaction_shape * self.reaction_scale


# ---------------------------------------------------------------------- key actions
@dataclass(frozen=True, slots=True)
class PressCorrection:
    """A correction key goes down (and stays down: the gate repeats the correction at every decision)."""

    action: int


@dataclass(frozen=True, slots=True)
class ReleaseCorrection:
    """A held correction key goes up."""

    action: int


@dataclass(frozen=True, slots=True)
class Tap:
    """A key pressed and released at once: reward, punishment or "I don't know"."""

    feedback: Evaluation | Unsure

    def __post_init__(self) -> None:
        if self.feedback not in (REWARD, PUNISHMENT, UNSURE):
            raise SessionError(f"a tap is REWARD, PUNISHMENT or UNSURE, got {self.feedback!r}")

    @property
    def kind(self) -> FeedbackKind:
        """The store's kind of what is tapped."""
        if self.feedback == UNSURE:
            return FeedbackKind.UNSURE
        return FeedbackKind.REWARD if self.feedback == REWARD else FeedbackKind.PUNISHMENT


KeyAction = PressCorrection | ReleaseCorrection | Tap


class KeyTarget(Protocol):
    """What key actions are played on: the press methods of ``session.live.teaching.LiveSession``."""

    def press_action(self, action: int) -> None: ...

    def release_action(self, action: int) -> None: ...

    def reward(self) -> None: ...

    def punish(self) -> None: ...

    def press_unsure(self) -> None: ...

    def release_unsure(self) -> None: ...


def apply_key_actions(actions: Iterable[KeyAction], target: KeyTarget) -> None:
    """Play ``actions`` on ``target`` in order ("I don't know" is tapped: pressed, then released)."""
    for action in actions:
        if isinstance(action, PressCorrection):
            target.press_action(action.action)
        elif isinstance(action, ReleaseCorrection):
            target.release_action(action.action)
        elif isinstance(action, Tap):
            if action.feedback == REWARD:
                target.reward()
            elif action.feedback == PUNISHMENT:
                target.punish()
            else:
                target.press_unsure()
                target.release_unsure()
        else:
            raise TypeError(f"expected a PressCorrection, ReleaseCorrection or Tap, got {action!r}")


# ---------------------------------------------------------------------- the participant
@dataclass
class HumanLikeTally:
    """What the participant did since it was made (key actions it performed, not ones dropped unperformed)."""

    looks: int = 0
    """Looks at the game (look-aways included)."""
    stretches: int = 0
    """Correction keys pressed (each held for a stretch)."""
    taps: Counter = field(default_factory=Counter)
    """Feedback kind ('reward', 'punishment', 'unsure') -> taps."""
    mistakes: int = 0
    """Wrong corrections pressed and flipped evaluations tapped."""
    look_aways: int = 0
    """Looks that turned into a look-away."""
    held_seconds: float = 0.0
    """Seconds correction keys were held, in total."""
    reactions: int = 0
    """Looks whose key actions were performed."""
    reaction_seconds: float = 0.0
    """Seconds from those looks to their key actions, in total."""
    judged_in_region: int = 0
    """Of the corrections pressed and evaluations tapped, those decided at a look at a state in its region."""
    mistakes_in_region: int = 0
    """Of those, wrong on purpose."""

    @property
    def judged(self) -> int:
        """Feedback that can be mistaken: corrections pressed and evaluations tapped."""
        return self.stretches + self.taps[FeedbackKind.REWARD] + self.taps[FeedbackKind.PUNISHMENT]

    @property
    def mean_reaction_s(self) -> float:
        """Mean seconds from a look to its key actions (0 before any)."""
        return self.reaction_seconds / self.reactions if self.reactions else 0.0


@dataclass(frozen=True, slots=True)
class _Planned:
    """A key action decided at a look, to be performed a reaction time later."""

    action: KeyAction
    mistaken: bool = False
    stretch_s: float = 0.0
    """For a press: how long the key will be held."""
    in_region: bool = False
    """Decided at a look at a state in the participant's region."""


class HumanLikeParticipant:
    """A person at the keyboard, simulated: ``act(view, now)`` gives its key actions at app or session time ``now``."""

    def __init__(
        self,
        settings: HumanLikeSettings,
        oracle: Oracle,
        actions: Sequence[int],
        rng: np.random.Generator,
        region: StateRegion | None = None,
    ) -> None:
        if settings.region_mistake_rate is not None and region is None:
            raise SessionError(
                f"region_mistake_rate {settings.region_mistake_rate!r} needs a region (the task's "
                "inconsistency_region), got None"
            )
        self.settings = settings
        self.region = region
        """Where it errs at ``region_mistake_rate`` (without one set, the region is only counted in the tally)."""
        self._in_region = False
        self.oracle = oracle
        """The task's oracle expert it teaches with."""
        self._expert = EpisodeOracle(oracle)
        self.actions = tuple(int(a) for a in actions)
        """The actions it has a key for, in the key map's order (it can correct only with these)."""
        if not self.actions:
            raise SessionError("expected at least one action with a key, got none")
        self.rng = rng
        self.tally = HumanLikeTally()
        self.begin_session()

    # ------------------------------------------------------------------ state
    def begin_session(self) -> None:
        """A new teaching screen: nothing held, nothing planned, the first look at the first call with a view.

        Release a held key first (``act(None, now)``): this only forgets it.
        """
        self._next_look: float | None = None
        self._planned: tuple[_Planned, ...] = ()
        self._planned_at = 0.0
        self._looked_at = 0.0
        self._held: int | None = None
        self._held_since = 0.0
        self._release_at = 0.0
        self._released_at_decision: tuple[int, int] | None = None

    @property
    def held_action(self) -> int | None:
        """The correction key it holds down, if any."""
        return self._held

    # ------------------------------------------------------------------ acting
    def act(self, view: TeachingView | None, now: float) -> tuple[KeyAction, ...]:
        """Its key actions at ``now`` (often none); ``view`` is the game now, None while no decision runs."""
        if view is None:  # between episodes, or the session stopped taking feedback: let go, look again later
            self._planned = ()
            self._next_look = None
            return self._release(now, None)
        out: list[KeyAction] = []
        if self._held is not None and now >= self._release_at:  # the stretch is over
            out += self._release(now, view)
            if not self._planned:
                self._next_look = now  # it acts, and looks again
        if self._planned and now >= self._planned_at:
            self.tally.reactions += 1
            self.tally.reaction_seconds += now - self._looked_at
            for planned in self._planned:
                out += self._perform(planned, now, view)
            self._planned = ()
        if self._next_look is None or now >= self._next_look:
            out += self._look(view, now)
        return tuple(out)

    def _perform(self, planned: _Planned, now: float, view: TeachingView) -> list[KeyAction]:
        action = planned.action
        if isinstance(action, ReleaseCorrection):
            return self._release(now, view) if self._held == action.action else []  # the stretch may have ended
        if isinstance(action, PressCorrection):
            out = self._release(now, view) if self._held is not None else []
            self._held, self._held_since, self._release_at = action.action, now, now + planned.stretch_s
            self.tally.stretches += 1
        else:
            out = []
            self.tally.taps[action.kind] += 1
        self.tally.mistakes += planned.mistaken
        self.tally.judged_in_region += planned.in_region
        self.tally.mistakes_in_region += planned.in_region and planned.mistaken
        return [*out, action]

    def _release(self, now: float, view: TeachingView | None) -> tuple[KeyAction, ...]:
        if self._held is None:
            return ()
        released, self._held = self._held, None
        self.tally.held_seconds += now - self._held_since
        self._released_at_decision = None if view is None else (view.episode, view.episode_step)
        return (ReleaseCorrection(released),)

    def _look(self, view: TeachingView, now: float) -> tuple[KeyAction, ...]:
        """One look: what it will do a reaction time from now (draws in a fixed order)."""
        s, rng = self.settings, self.rng
        agent = self._held if self._held is not None else view.previous_action
        if agent is None:  # the episode's first decision is still to come: nothing to see yet, look again next call
            return ()
        self.tally.looks += 1
        reaction = s.minimum_reaction_s + float(rng.gamma(s.reaction_shape, s.reaction_scale))
        if rng.random() < s.look_away_probability:
            self.tally.look_aways += 1
            self._next_look = now + float(rng.uniform(s.look_away_min_s, s.look_away_max_s))
            return self._release(now, view)
        self._next_look = now + reaction
        if view.query_shown and rng.random() < s.unsure_probability:
            self._plan(now, reaction, [_Planned(Tap(UNSURE))])
            return ()
        expert = self._expert.look(view)
        self._in_region = self._judges_in_region(view)
        own = self._held is not None or self._released_at_decision == (view.episode, view.episode_step)
        planned: list[_Planned] = []
        if expert != agent:
            if self._held is not None:
                planned.append(_Planned(ReleaseCorrection(self._held)))
            chance = s.query_correct_probability if view.query_shown else s.correct_probability
            if rng.random() < chance and expert in self.actions:
                planned.append(self._correction(expert))
            elif not own and rng.random() < s.punish_probability:
                planned.append(self._evaluation(good=False))
        elif not own:
            chance = s.query_reward_probability if view.query_shown else s.reward_probability
            if rng.random() < chance:
                planned.append(self._evaluation(good=True))
        self._plan(now, reaction, planned)
        return ()

    def _judges_in_region(self, view: TeachingView) -> bool:
        """Whether the state seen at this look lies in the region (False without one; it draws nothing)."""
        return self.region is not None and self.region.contains(view.env, view.observation)

    @property
    def _mistake_rate(self) -> float:
        """The share of wrong feedback at the current look: the region's rate in the region, else mistake_rate."""
        s = self.settings
        return s.region_mistake_rate if self._in_region and s.region_mistake_rate is not None else s.mistake_rate

    def _plan(self, now: float, reaction: float, planned: list[_Planned]) -> None:
        if planned:
            self._planned, self._planned_at, self._looked_at = tuple(planned), now + reaction, now

    def _correction(self, expert: int) -> _Planned:
        s, rng = self.settings, self.rng
        key, mistaken = expert, False
        if rng.random() < self._mistake_rate:
            others = [a for a in self.actions if a != expert]
            if others:
                key, mistaken = int(rng.choice(others)), True
        stretch_s = float(rng.uniform(s.stretch_min_s, s.stretch_max_s))
        return _Planned(PressCorrection(key), mistaken, stretch_s, self._in_region)

    def _evaluation(self, *, good: bool) -> _Planned:
        mistaken = bool(self.rng.random() < self._mistake_rate)
        return _Planned(Tap(REWARD if good != mistaken else PUNISHMENT), mistaken, in_region=self._in_region)
