"""The agent: one pass of Algorithm 3 per ``step``, the episodic updates in ``end_episode``.

``result = agent.step(obs, feedback, now)``:

1. (lines 5-8) evaluate the ensemble at s_t: a_t = pi(s_t) (Eq. 3), u_e = G(s_t),
   u_a = A(s_t);
2. (lines 9-14) decide the query from th_e and th_a, as the condition allows;
3. hold / unsure signals update the passive-rewarding state (Sect. 3.3);
4. (lines 15-20) a correction replaces a_t by a_h and aggregates (s_t, a_h, +1);
5. (lines 21-25) an evaluation h aggregates (s_{t-1}, a_{t-1}, h), the previous
   step's state and executed action;
6. (lines 27-31) passive rewarding aggregates (s_t, a_t, +1) once silent queries
   have lasted longer than the grace period t_g (Eq. 8);
7. (lines 32-34) every b steps, unless the condition is episodic, a bounded update
   of pi.

The caller then executes ``result.action`` (line 26). ``end_episode()`` runs lines
36-37: a bounded update of pi, then of A. ``update()`` starts that same bounded
update in the middle of an episode without ending it (the session starts it on a
time interval, in the place of line 32's update every b steps). With
``background=True`` an update trains a copy of the networks in a worker thread
while ``step`` keeps deciding with the current weights; the trained weights are
swapped in at the start of the first ``step`` after the update finished
(per-step updates pause meanwhile). Updates never overlap.

The agent never reads the wall clock or touches files: ``now`` is the caller's
clock in seconds, and ``to_bytes`` / ``from_bytes`` leave storage to the caller.

A saved agent (``state_dict``, ``to_bytes``) is plain data only: tensors, numbers,
strings, None, lists, tuples and dicts. numpy arrays are stored as tensors with their
dtype, the numpy random state as its bit generator's state dict, the settings and
the condition as dicts of their fields. So ``from_bytes`` loads with
``torch.load(weights_only=True)``, which builds nothing else: a file carrying code (a
pickle with a malicious ``__reduce__``) is refused before anything in it runs.
"""

from __future__ import annotations

import copy
import io
import pickle
import re
import threading
from collections import deque
from collections.abc import Iterable
from concurrent.futures import Future, ThreadPoolExecutor
from concurrent.futures import wait as wait_for_futures
from dataclasses import asdict, dataclass, replace

import numpy as np
import torch

from common.checks import require_int
from common.vocabulary import EpisodeCounts, QueryCause
from learner.conditions import Condition, ModelKind, get_condition
from learner.dataset import FeedbackDataset, SampleSource, draw_mask
from learner.errors import AgentStateError, FeedbackError, ObservationError, SettingsError, UpdateCancelled
from learner.feedback import Correction, Evaluation, Feedback, Hold, Unsure, as_feedback_tuple
from learner.grace import grace_period
from learner.network import EnsembleNetwork, InferenceSnapshot
from learner.optim import StackedAdam
from learner.passive import PassiveRewardTimer, passive_reward_step
from learner.queries import QueryDecision, QueryThresholds, decide_query, target_rate_threshold
from learner.settings import (
    LearnerSettings,
    default_architecture,
    make_settings,
    settings_from_plain,
    settings_to_plain,
)
from learner.threads import torch_threads
from learner.training import UpdateReport, mistake_update, policy_update
from learner.uncertainty import ensemble_mean, epistemic_uncertainty, normalised_head_weights

FORMAT_VERSION = 4
"""4: D's bootstrap masks (None without them) and the random state that draws them.
3: plain data only, loaded with ``weights_only=True`` (numpy arrays as tensors, settings as dicts).
2: heads stored stacked per fused group (learner.network); frames stored in D as their fixed encoding."""
READABLE_FORMATS = (3, 4)
"""Formats ``from_state_dict`` loads: a format-3 agent had no bootstrap masks (the setting did not exist)."""
EARLIER_FORMATS = {
    1: "saved by an earlier version, whose network stored each head separately; "
    "finish or restart that session with the version that saved it",
    2: "saved by an earlier version, which pickled Python objects (settings, numpy arrays) that cannot be "
    "loaded without running code from the file; finish or restart that session with the version that saved it",
}
STATE_KEYS = (
    "format_version",
    "obs_shape",
    "n_actions",
    "condition",
    "settings",
    "seed",
    "network",
    "policy_optimizer",
    "mistake_optimizer",
    "dataset",
    "rng",
    "thresholds",
    "episode",
    "t",
    "total_steps",
    "updates",
    "previous",
    "on_hold",
    "timer",
    "last_now",
    "counts",
    "recent_epistemic",
    "recent_aleatoric",
    "mask_rng",
)
"""The parts of a saved agent (``Agent.state_dict``); a format-3 state has all but ``mask_rng``."""


def array_state(array: np.ndarray) -> dict:
    """A numpy array as plain data: its dtype string and its values as a tensor (a copy, native byte order)."""
    array = np.asarray(array)
    native = np.array(array, dtype=array.dtype.newbyteorder("="), order="C", copy=True)
    return {"dtype": array.dtype.str, "values": torch.from_numpy(native)}


def array_from_state(state: object, name: str) -> np.ndarray:
    """The numpy array ``array_state`` saved, with its dtype (byte order included); ``name`` is for errors."""
    if not (isinstance(state, dict) and isinstance(state.get("values"), torch.Tensor) and "dtype" in state):
        raise AgentStateError(f"agent state {name}: expected {{'dtype', 'values' (a tensor)}}, got {state!r:.200}")
    return state["values"].numpy().astype(np.dtype(state["dtype"]), copy=True)


def _optional_float(value: float | None) -> float | None:
    return None if value is None else float(value)


@dataclass(frozen=True)
class Prediction:
    """What the agent thinks of a state, without acting on it."""

    policy_action: int
    """pi(s) of Eq. (3)."""
    probabilities: np.ndarray
    """The weighted ensemble mean (C,); for Deep TAMER the softmax of the mean H(s, .)."""
    head_outputs: np.ndarray
    """Every head's output (K, C): probabilities, or H(s, a) values for Deep TAMER."""
    epistemic_uncertainty: float
    """u_e = G(s)."""
    aleatoric_uncertainty: float
    """u_a = A(s), the predicted probability of a policy mistake."""
    query: QueryDecision
    """Which uncertainties exceed their thresholds, as the condition allows."""


@dataclass(frozen=True)
class StepResult:
    """What to execute and what to show after one pass of Algorithm 3."""

    episode: int
    """Episode index, from 0."""
    t: int
    """Step index within the episode, from 0."""
    policy_action: int
    """a_t = pi(s_t) before any correction."""
    action: int
    """The action to execute: the correction a_h if one came, else the policy action."""
    probabilities: np.ndarray
    epistemic_uncertainty: float
    aleatoric_uncertainty: float
    query_epistemic: bool
    """u_e > th_e with EQ enabled."""
    query_aleatoric: bool
    """u_a > th_a with AQ enabled."""
    corrected: bool
    """A correction was given at this step (and executed)."""
    evaluation: int
    """The evaluation given at this step: +1, -1, or 0 for none."""
    evaluation_credited: bool
    """The evaluation was aggregated for (s_{t-1}, a_{t-1}); False at an episode's first step."""
    passive_reward: bool
    """(s_t, a_t, +1) was aggregated by passive rewarding."""
    updated: bool
    """A per-step update of pi ran at this step."""
    on_hold: bool
    unsure: bool

    @property
    def query(self) -> bool:
        """Whether to show the query (the smiley)."""
        return self.query_epistemic or self.query_aleatoric

    @property
    def query_cause(self) -> QueryCause | None:
        """Epistemic, aleatoric, both or None."""
        return QueryDecision(self.query_epistemic, self.query_aleatoric).cause


@dataclass(frozen=True)
class EpisodeSummary:
    """One episode as the agent saw it, returned by ``end_episode``."""

    episode: int
    counts: EpisodeCounts
    """Its feedback counts, queries and uncertain ratios (u > th, whether or not the condition queries): Fig. 6."""
    dataset_size: int
    update_started: bool
    """An end-of-episode update ran (or, in the background, started)."""
    thresholds: QueryThresholds
    """th_e, th_a in force during the episode."""


@dataclass
class _EpisodeTallies:
    """The running counts of the episode under way (numbers of steps; ``EpisodeCounts`` at its end)."""

    steps: int = 0
    corrections: int = 0
    rewards: int = 0
    punishments: int = 0
    passive_rewards: int = 0
    queries: int = 0
    queries_epistemic: int = 0
    queries_aleatoric: int = 0
    uncertain_epistemic: int = 0
    uncertain_aleatoric: int = 0
    uncertain: int = 0

    def counts(self) -> EpisodeCounts:
        return EpisodeCounts.from_tallies(
            self.steps,
            corrections=self.corrections,
            rewards=self.rewards,
            punishments=self.punishments,
            passive_rewards=self.passive_rewards,
            queries_epistemic=self.queries_epistemic,
            queries_aleatoric=self.queries_aleatoric,
            queries_total=self.queries,
            uncertain_epistemic=self.uncertain_epistemic,
            uncertain_aleatoric=self.uncertain_aleatoric,
            uncertain_any=self.uncertain,
        )


class Agent:
    """An ICREATe learner (or one of its ablations / baselines, by ``condition``)."""

    def __init__(
        self,
        obs_shape: tuple[int, ...] | int,
        n_actions: int,
        condition: Condition | str,
        seed: int = 0,
        **settings,
    ) -> None:
        obs_shape = (obs_shape,) if isinstance(obs_shape, int) else tuple(int(d) for d in obs_shape)
        if not obs_shape or any(d < 1 for d in obs_shape):
            raise ObservationError(f"obs_shape must be positive dimensions, got {obs_shape}")
        require_int(n_actions, "n_actions", minimum=2, error=SettingsError)
        require_int(seed, "seed", error=SettingsError)
        self.obs_shape = obs_shape
        self.n_actions = n_actions
        self.condition = get_condition(condition)
        self.settings: LearnerSettings = make_settings(**settings)
        self.seed = seed
        s = self.settings
        self.architecture = s.architecture or default_architecture(obs_shape, s.ensemble_size)
        if len(self.architecture.head_layers) != s.ensemble_size:
            raise SettingsError(
                f"the architecture has {len(self.architecture.head_layers)} heads but ensemble_size is {s.ensemble_size}"
            )
        # generate_state(3)'s first two words are generate_state(2)'s: agents without masks draw as before
        init_seed, sampling_seed, mask_seed = np.random.SeedSequence(seed).generate_state(3)
        self._rng = np.random.default_rng(int(sampling_seed))
        self._mask_rng = np.random.default_rng(int(mask_seed))
        """Draws the bootstrap masks of new triples (``LearnerSettings.bootstrap_mask_probability``)."""
        self._net = EnsembleNetwork(
            obs_shape,
            n_actions,
            self.architecture,
            seed=int(init_seed),
            head_bias_std=s.head_bias_std,
            mistake_bias=s.mistake_bias,
            prior_scale=s.prior_scale,
            mistake_input=s.mistake_input,
        ).to(s.device)
        self._policy_optimizer, self._mistake_optimizer = self._make_optimizers(self._net)
        self._snapshot = InferenceSnapshot(self._net)
        self._last_prediction: tuple[InferenceSnapshot, QueryThresholds, np.ndarray, Prediction, np.ndarray] | None = (
            None
        )
        self._weights_np = normalised_head_weights(
            None if s.head_weights is None else np.asarray(s.head_weights), s.ensemble_size
        )
        self._weights = torch.as_tensor(self._weights_np, dtype=torch.float32, device=s.device)
        self.grace_period = grace_period(s.response_time, s.grace_coverage)
        epistemic = (
            s.reward_model_epistemic_threshold
            if self.condition.model is ModelKind.HUMAN_REWARD
            else s.epistemic_threshold
        )
        self.thresholds = QueryThresholds(epistemic, s.aleatoric_threshold)
        self.dataset: FeedbackDataset | None = None
        self.episode = 0
        self.t = 0
        self.total_steps = 0
        self.updates = 0
        self._previous: tuple[np.ndarray, int] | None = None
        self._on_hold = False
        self._timer = PassiveRewardTimer(self.grace_period)
        self._last_now: float | None = None
        self._counts = _EpisodeTallies()
        self._recent_epistemic: deque[float] = deque(maxlen=s.query_rate_window)
        self._recent_aleatoric: deque[float] = deque(maxlen=s.query_rate_window)
        self._executor: ThreadPoolExecutor | None = None
        self._pending: Future | None = None
        self._cancelled = threading.Event()
        """Set by ``cancel_update`` (from any thread); background updates stop at their next gradient step."""
        self.last_update: UpdateReport | None = None

    # ----------------------------------------------------------------- helpers
    def _make_optimizers(self, net: EnsembleNetwork) -> tuple[StackedAdam, StackedAdam]:
        s = self.settings
        return (
            StackedAdam(net.policy_parameters, lr=s.learning_rate, weight_decay=s.weight_decay),
            StackedAdam(net.mistake_parameters, lr=s.learning_rate, weight_decay=s.weight_decay),
        )

    def _check_observation(self, obs) -> np.ndarray:
        array = np.asarray(obs)
        if array.shape != self.obs_shape:
            raise ObservationError(f"expected an observation of shape {self.obs_shape}, got shape {array.shape}")
        if array.dtype.kind not in "biuf":
            raise ObservationError(f"expected a numeric observation, got dtype {array.dtype}")
        if array.dtype.kind == "f" and not np.isfinite(array).all():
            raise ObservationError("expected a finite observation, got NaN or infinity")
        return array

    def _stored_form(self, obs: np.ndarray) -> np.ndarray:
        """What D stores of an observation: the observation itself, or for frames their fixed encoding."""
        if self._net.encoder is None:
            return obs
        with torch_threads(self.settings.torch_threads):
            return self._snapshot.stored_form(obs)

    def _network_input(self, stored: np.ndarray) -> np.ndarray:
        if stored.dtype == np.uint8:
            return stored.astype(np.float64) / 255.0
        return stored.astype(np.float64)

    def _evaluate(self, obs: np.ndarray) -> tuple[Prediction, np.ndarray]:
        stored = self._stored_form(obs)
        outputs, mistake_logit = self._snapshot.evaluate(self._network_input(stored))
        aleatoric = float(1.0 / (1.0 + np.exp(-mistake_logit)))
        if self.condition.model is ModelKind.POLICY:
            heads = np.exp(outputs - outputs.max(axis=1, keepdims=True))
            heads /= heads.sum(axis=1, keepdims=True)
        else:
            heads = outputs
        mean = ensemble_mean(heads, self._weights_np)
        policy_action = int(np.argmax(mean))
        if self.condition.model is ModelKind.POLICY:
            probabilities = mean
        else:
            probabilities = np.exp(mean - mean.max())
            probabilities /= probabilities.sum()
        epistemic = float(epistemic_uncertainty(heads))
        query = decide_query(
            epistemic,
            aleatoric,
            self.thresholds,
            epistemic_queries=self.condition.epistemic_queries,
            aleatoric_queries=self.condition.aleatoric_queries,
        )
        return Prediction(policy_action, probabilities, heads, epistemic, aleatoric, query), stored

    def _aggregate(self, stored: np.ndarray, action: int, h: int, source: SampleSource) -> None:
        """Add (s, a, h) to D, with its bootstrap mask when masks are on; ``stored`` is from ``_stored_form``."""
        p = self.settings.bootstrap_mask_probability
        heads = self.settings.ensemble_size
        if self.dataset is None:
            self.dataset = FeedbackDataset(stored.shape, stored.dtype, mask_heads=None if p is None else heads)
        mask = None if p is None else draw_mask(self._mask_rng, heads, p)
        self.dataset.aggregate(stored, action, h, source, mask)

    def _learns(self, feedback: Correction | Evaluation) -> bool:
        c = self.condition
        if isinstance(feedback, Correction):
            return c.corrections
        return c.evaluations and (feedback.h > 0 or c.negative_evaluations)

    def _collect_finished_update(self) -> None:
        if self._pending is not None and self._pending.done():
            if isinstance(self._pending.exception(), UpdateCancelled):
                self._pending = None  # abandoned on purpose: the current weights stay
                return
            net, policy_optimizer, mistake_optimizer, report, snapshot = self._pending.result()
            self._net, self._policy_optimizer, self._mistake_optimizer = net, policy_optimizer, mistake_optimizer
            self._snapshot = snapshot
            self.last_update = report
            self._pending = None

    # -------------------------------------------------------------- public API
    @property
    def dataset_size(self) -> int:
        """|D|, the number of aggregated triples."""
        return 0 if self.dataset is None else len(self.dataset)

    @property
    def update_pending(self) -> bool:
        """A background update (at an episode's end or within one) is still training."""
        return self._pending is not None and not self._pending.done()

    def predict(self, obs) -> Prediction:
        """pi(s), G(s), A(s) and the query decision for ``obs``; changes nothing.

        The prediction is remembered, so a ``step`` on the same observation with the
        same weights and thresholds (a simulated teacher looks at the query first)
        does not evaluate the network twice.
        """
        self._collect_finished_update()
        obs = self._check_observation(obs)
        prediction, stored = self._evaluate(obs)
        self._last_prediction = (self._snapshot, self.thresholds, obs.copy(), prediction, stored)
        return prediction

    def _prediction_for(self, obs: np.ndarray) -> tuple[Prediction, np.ndarray]:
        """The remembered prediction (and stored form) if it is for ``obs`` under the current weights and thresholds."""
        if self._last_prediction is not None:
            snapshot, thresholds, seen, prediction, stored = self._last_prediction
            self._last_prediction = None
            if snapshot is self._snapshot and thresholds == self.thresholds and np.array_equal(seen, obs):
                return prediction, stored
        return self._evaluate(obs)

    def step(self, obs, feedback: Feedback | Iterable[Feedback] | None = None, now: float = 0.0) -> StepResult:
        """One pass of Algorithm 3 at state ``obs`` with the feedback gathered since the last step."""
        now = float(now)
        if not np.isfinite(now):
            raise SettingsError(f"now must be a finite time in seconds, got {now}")
        if self._last_now is not None and now < self._last_now:
            raise SettingsError(f"now must not decrease: the previous step was at {self._last_now} s, got {now} s")
        obs = self._check_observation(obs)
        signals = as_feedback_tuple(feedback)
        correction: Correction | None = None
        evaluation: Evaluation | None = None
        unsure = False
        for signal in signals:
            if isinstance(signal, Correction):
                if not 0 <= signal.action < self.n_actions:
                    raise FeedbackError(
                        f"a correction must name an action in 0..{self.n_actions - 1}, got {signal.action}"
                    )
                correction = signal
            elif isinstance(signal, Evaluation):
                evaluation = signal
            elif isinstance(signal, Hold):
                self._on_hold = signal.active
            elif isinstance(signal, Unsure):
                unsure = True

        self._collect_finished_update()
        prediction, stored = self._prediction_for(obs)
        self._last_now = now
        counts = self._counts
        counts.steps += 1
        epistemic_high = prediction.epistemic_uncertainty > self.thresholds.epistemic
        aleatoric_high = prediction.aleatoric_uncertainty > self.thresholds.aleatoric
        counts.uncertain_epistemic += epistemic_high
        counts.uncertain_aleatoric += aleatoric_high
        counts.uncertain += epistemic_high or aleatoric_high
        counts.queries += prediction.query.query
        counts.queries_epistemic += prediction.query.epistemic
        counts.queries_aleatoric += prediction.query.aleatoric
        self._recent_epistemic.append(prediction.epistemic_uncertainty)
        self._recent_aleatoric.append(prediction.aleatoric_uncertainty)

        action = prediction.policy_action
        if correction is not None:
            action = correction.action
            counts.corrections += 1
            if self._learns(correction):
                self._aggregate(stored, action, 1, SampleSource.CORRECTION)
        credited = False
        if evaluation is not None:
            if evaluation.h > 0:
                counts.rewards += 1
            else:
                counts.punishments += 1
            if self._previous is not None and self._learns(evaluation):
                previous_stored, previous_action = self._previous
                self._aggregate(previous_stored, previous_action, evaluation.h, SampleSource.EVALUATION)
                credited = True

        passive = False
        if self.condition.passive_reward:
            decision = passive_reward_step(
                self._timer,
                now=now,
                querying=prediction.query.query,
                feedback_given=correction is not None or evaluation is not None,
                on_hold=self._on_hold,
                unsure=unsure,
            )
            self._timer, passive = decision.timer, decision.reward
            if passive:
                self._aggregate(stored, action, 1, SampleSource.PASSIVE)
                counts.passive_rewards += 1

        self._previous = (stored.copy(), action)
        updated = False
        self.total_steps += 1
        if (
            not self.condition.episodic_update
            and self.total_steps % self.settings.update_every == 0
            and self.dataset_size > 0
            and self._pending is None
        ):
            self._run_update(policy_steps=self.settings.step_update_steps, mistake_steps=0)
            updated = True
        result = StepResult(
            episode=self.episode,
            t=self.t,
            policy_action=prediction.policy_action,
            action=action,
            probabilities=prediction.probabilities,
            epistemic_uncertainty=prediction.epistemic_uncertainty,
            aleatoric_uncertainty=prediction.aleatoric_uncertainty,
            query_epistemic=prediction.query.epistemic,
            query_aleatoric=prediction.query.aleatoric,
            corrected=correction is not None,
            evaluation=0 if evaluation is None else evaluation.h,
            evaluation_credited=credited,
            passive_reward=passive,
            updated=updated,
            on_hold=self._on_hold,
            unsure=unsure,
        )
        self.t += 1
        return result

    def _update_job(self, net, policy_optimizer, mistake_optimizer, data, rng, policy_steps, mistake_steps):
        s = self.settings
        with torch_threads(s.torch_threads):
            policy_loss = policy_update(
                net,
                policy_optimizer,
                data,
                rng,
                steps=policy_steps,
                batch_size=s.batch_size,
                model=self.condition.model,
                device=s.device,
                stop=self._cancelled.is_set,
            )
            mistake_loss = None
            if mistake_steps:
                mistake_loss = mistake_update(
                    net,
                    mistake_optimizer,
                    data,
                    rng,
                    steps=mistake_steps,
                    batch_size=s.batch_size,
                    model=self.condition.model,
                    weights=self._weights,
                    device=s.device,
                    stop=self._cancelled.is_set,
                    out_of_bag=s.mistake_targets == "out_of_bag",
                    from_passive=s.mistake_from_passive,
                )
            report = UpdateReport(policy_steps, mistake_steps, policy_loss, mistake_loss, data.size)
            snapshot = InferenceSnapshot(net, frame_weights=self._snapshot.frame_weights)  # the encoder is fixed
            return net, policy_optimizer, mistake_optimizer, report, snapshot

    def _run_update(self, *, policy_steps: int, mistake_steps: int, background: bool = False) -> None:
        data = self.dataset.view()
        rng = np.random.default_rng(self._rng.integers(2**63))
        self.updates += 1
        if not background:
            *_, self.last_update, self._snapshot = self._update_job(
                self._net, self._policy_optimizer, self._mistake_optimizer, data, rng, policy_steps, mistake_steps
            )
            return
        net, policy_optimizer, mistake_optimizer = copy.deepcopy(
            (self._net, self._policy_optimizer, self._mistake_optimizer)
        )
        if self._executor is None:
            self._executor = ThreadPoolExecutor(max_workers=1, thread_name_prefix="icreate-update")
        self._pending = self._executor.submit(
            self._update_job, net, policy_optimizer, mistake_optimizer, data, rng, policy_steps, mistake_steps
        )

    def wait(self, timeout: float | None = None) -> bool:
        """Block until a background update has finished (at most ``timeout`` seconds) and swap its weights in.

        True when no update is pending any more; an error of the update is raised here.
        """
        if self._pending is not None:
            wait_for_futures((self._pending,), timeout)
            self._collect_finished_update()
        return self._pending is None

    def cancel_update(self) -> None:
        """Abandon the background update under way, and any later one, to leave at once (safe from any thread).

        The update stops at its next gradient step and its weights are discarded;
        the agent keeps deciding with its current weights. Meant for shutting
        down (a signal): close the agent afterwards.
        """
        self._cancelled.set()

    def update(self, background: bool = False) -> bool:
        """The bounded update of pi, then of A (when AQ is on), started within an episode without ending it.

        Algorithm 3 updates pi every b steps (line 32); here the content of the
        episodic update (lines 36-37: ``episode_update_steps`` gradient steps of pi,
        then as many of A when the condition needs the mistake model) is started by
        the caller, e.g. a session on a time interval. The episode number, t, the
        passive-reward timer and the episode's tallies are untouched.

        True when an update started. False, and nothing is done, when D is empty,
        ``episode_update_steps`` is 0 or a background update is still training:
        updates never overlap, and this never waits. With ``background=True`` the
        update trains a copy in a worker thread and its weights are swapped in at
        the first ``step`` (or ``predict``, ``wait``) after it finished.
        """
        self._collect_finished_update()  # a finished update's weights first: the next one trains on them
        if self._pending is not None:
            return False
        s = self.settings
        if self.dataset_size == 0 or s.episode_update_steps == 0:
            return False
        mistake_steps = s.episode_update_steps if self.condition.needs_mistake_model else 0
        self._run_update(policy_steps=s.episode_update_steps, mistake_steps=mistake_steps, background=background)
        return True

    def end_episode(self, background: bool = False) -> EpisodeSummary:
        """Algorithm 3 lines 36-37: update pi, then A (when AQ is on), and start a new episode.

        The update is ``update(background)``. With ``background=True`` it trains a
        copy in a worker thread and this call returns at once; the weights are
        swapped in by a later ``step``. A previous background update (of an earlier
        episode end or within this episode) is waited for first, so updates never
        overlap and every episode end starts one when D has data.
        """
        self.wait()
        s = self.settings
        summary = EpisodeSummary(
            episode=self.episode,
            counts=self._counts.counts(),
            dataset_size=self.dataset_size,
            update_started=self.update(background=background),
            thresholds=self.thresholds,
        )
        if s.target_query_rate is not None and self._recent_epistemic:
            self.thresholds = QueryThresholds(
                target_rate_threshold(np.fromiter(self._recent_epistemic, float), s.target_query_rate),
                target_rate_threshold(np.fromiter(self._recent_aleatoric, float), s.target_query_rate),
            )
        self.episode += 1
        self.t = 0
        self._previous = None
        self._timer = PassiveRewardTimer(self.grace_period)
        self._counts = _EpisodeTallies()
        return summary

    # ------------------------------------------------------------ persistence
    def state_dict(self) -> dict:
        """Everything needed to resume, as plain data: weights, optimisers, D, random state, timers, counters."""
        self.wait()
        dataset = None
        if self.dataset is not None:
            saved = self.dataset.state_dict()
            dataset = {
                "obs_shape": tuple(int(d) for d in saved["obs_shape"]),
                "obs_dtype": str(saved["obs_dtype"]),
                **{name: array_state(saved[name]) for name in ("observations", "actions", "h", "source")},
                "masks": None if saved["masks"] is None else array_state(saved["masks"]),
            }
        previous = None
        if self._previous is not None:
            stored, action = self._previous
            previous = {"observation": array_state(stored), "action": int(action)}
        return {
            "format_version": FORMAT_VERSION,
            "obs_shape": tuple(int(d) for d in self.obs_shape),
            "n_actions": int(self.n_actions),
            "condition": asdict(self.condition) | {"model": self.condition.model.value},
            "settings": settings_to_plain(self.settings),
            "seed": int(self.seed),
            "network": self._net.state_dict(),
            "policy_optimizer": self._policy_optimizer.state_dict(),
            "mistake_optimizer": self._mistake_optimizer.state_dict(),
            "dataset": dataset,
            "rng": self._rng.bit_generator.state,  # a dict of str and int (PCG64's 128-bit state as Python ints)
            "thresholds": (float(self.thresholds.epistemic), float(self.thresholds.aleatoric)),
            "episode": int(self.episode),
            "t": int(self.t),
            "total_steps": int(self.total_steps),
            "updates": int(self.updates),
            "previous": previous,
            "on_hold": bool(self._on_hold),
            "timer": _optional_float(self._timer.silent_since),
            "last_now": _optional_float(self._last_now),
            "counts": {name: int(value) for name, value in asdict(self._counts).items()},
            "recent_epistemic": [float(u) for u in self._recent_epistemic],
            "recent_aleatoric": [float(u) for u in self._recent_aleatoric],
            "mask_rng": self._mask_rng.bit_generator.state,
        }

    @classmethod
    def from_state_dict(cls, state: dict) -> Agent:
        """Rebuild an agent saved with ``state_dict``; it decides exactly as the saved one would."""
        if not isinstance(state, dict):
            raise AgentStateError(f"expected an agent state (a dict from Agent.state_dict), got {type(state).__name__}")
        version = state.get("format_version")
        if version not in READABLE_FORMATS:
            earlier = EARLIER_FORMATS.get(version) if isinstance(version, int) else None
            raise AgentStateError(
                f"expected an agent state of format {' or '.join(map(str, READABLE_FORMATS))}, got {version!r}"
                + (f" ({earlier})" if earlier else "")
            )
        needed = STATE_KEYS if version == FORMAT_VERSION else tuple(k for k in STATE_KEYS if k != "mask_rng")
        missing = [key for key in needed if key not in state]
        if missing:
            raise AgentStateError(f"agent state of format {version}: expected the parts {missing}, missing")
        settings = settings_from_plain(state["settings"])
        condition = Condition(**state["condition"])
        agent = cls(
            tuple(state["obs_shape"]), state["n_actions"], condition, state["seed"], **_settings_kwargs(settings)
        )
        agent._net.load_state_dict(state["network"])
        agent._policy_optimizer.load_state_dict(state["policy_optimizer"])
        agent._mistake_optimizer.load_state_dict(state["mistake_optimizer"])
        agent._snapshot = InferenceSnapshot(agent._net)
        if state["dataset"] is not None:
            saved = state["dataset"]
            arrays = {name: array_from_state(saved[name], name) for name in ("observations", "actions", "h", "source")}
            masks = saved.get("masks")
            arrays["masks"] = None if masks is None else array_from_state(masks, "masks")
            if (arrays["masks"] is None) != (settings.bootstrap_mask_probability is None):
                raise AgentStateError(
                    "agent state: expected bootstrap masks in D exactly when the settings ask for them "
                    f"(bootstrap_mask_probability={settings.bootstrap_mask_probability!r}), "
                    f"got {'none' if arrays['masks'] is None else 'masks'}"
                )
            agent.dataset = FeedbackDataset.from_state_dict(
                {"obs_shape": tuple(saved["obs_shape"]), "obs_dtype": saved["obs_dtype"], **arrays}
            )
        agent._rng.bit_generator.state = state["rng"]
        agent.thresholds = QueryThresholds(*state["thresholds"])
        agent.episode, agent.t = state["episode"], state["t"]
        agent.total_steps, agent.updates = state["total_steps"], state["updates"]
        previous = state["previous"]
        if previous is not None:
            agent._previous = (array_from_state(previous["observation"], "previous"), int(previous["action"]))
        agent._on_hold = state["on_hold"]
        agent._timer = replace(agent._timer, silent_since=state["timer"])
        agent._last_now = state["last_now"]
        agent._counts = _EpisodeTallies(**state["counts"])
        agent._recent_epistemic.extend(state["recent_epistemic"])
        agent._recent_aleatoric.extend(state["recent_aleatoric"])
        if "mask_rng" in state:
            agent._mask_rng.bit_generator.state = state["mask_rng"]
        return agent

    def to_bytes(self) -> bytes:
        """The whole agent as bytes (torch's format holding plain data only; see ``from_bytes``)."""
        buffer = io.BytesIO()
        torch.save(self.state_dict(), buffer)
        return buffer.getvalue()

    @classmethod
    def from_bytes(cls, data: bytes) -> Agent:
        """The agent saved with ``to_bytes``, loaded with ``torch.load(weights_only=True)``.

        Only tensors and plain data are built: a file holding any other Python object
        (code, an earlier format's pickled settings) is refused with an ``AgentStateError``
        before anything in it runs.
        """
        try:
            state = torch.load(io.BytesIO(data), weights_only=True)
        except (pickle.UnpicklingError, EOFError, RuntimeError) as error:
            raise AgentStateError(_refusal(data, error)) from error
        return cls.from_state_dict(state)

    def close(self) -> None:
        """Finish (after ``cancel_update``: abandon) a background update and stop the worker thread."""
        self.wait()
        if self._executor is not None:
            self._executor.shutdown(wait=True)
            self._executor = None


def _settings_kwargs(settings: LearnerSettings) -> dict:
    return {name: getattr(settings, name) for name in settings.__dataclass_fields__}


def _refusal(data: bytes, error: Exception) -> str:
    """Why ``torch.load(weights_only=True)`` refused ``data``: the Python objects it names, or torch's reason."""
    try:
        names = torch.serialization.get_unsafe_globals_in_checkpoint(io.BytesIO(data))
    except (ValueError, RuntimeError, pickle.UnpicklingError):  # not torch's zip format: read torch's message
        names = re.findall(r"GLOBAL ([\w.]+)", str(error))
    names = sorted(set(names))
    if any(name.startswith("learner.") for name in names):
        return (
            f"expected an agent state of format {' or '.join(map(str, READABLE_FORMATS))} (plain data), got one that pickles the Python "
            f"objects {names} (format 2 or earlier: {EARLIER_FORMATS[2]})"
        )
    if names:
        return (
            "refused to load an agent: expected plain data (tensors, numbers, strings, lists, dicts), got a file "
            f"that builds the Python objects {names}; nothing in it was run"
        )
    text = str(error).strip()
    found = re.search(r"WeightsUnpickler error:\s*(\S[^\n]*)", text)
    if found:
        reason = found.group(1).strip()
    elif text and not text.startswith("Weights only load failed"):  # not torch's advice to load it unsafely
        reason = f"{type(error).__name__}: {text.splitlines()[0]}"
    else:
        reason = type(error).__name__
    return (
        "refused to load an agent: expected bytes from Agent.to_bytes (torch's format, plain data only), "
        f"got {len(data)} bytes that a weights-only load rejects ({reason}); nothing in them was run"
    )
