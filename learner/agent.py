"""The agent: one pass of Algorithm 3 per ``step``, the episodic updates in ``end_episode``.

``result = agent.step(obs, feedback, now)``:

1. (lines 5-8) evaluate the ensemble at s_t: a_t = pi(s_t), the arg max of the
   weighted ensemble mean (Eq. 3), u_e = G(s_t), u_a = A(s_t);
2. (lines 9-14) decide the query from th_e and th_a, as the condition allows;
3. hold / unsure signals update the passive-rewarding state (Sect. 3.3);
4. (lines 15-20) a correction replaces a_t by a_h and aggregates (s_t, a_h, +1);
5. (lines 21-25) an evaluation h aggregates (s_{t-1}, a_{t-1}, h), the previous
   step's state and executed action;
6. (lines 27-31) passive rewarding aggregates (s_t, a_t, +1) once silent queries
   have lasted longer than the grace period t_g (Eq. 8);
7. (lines 32-34) every b steps, unless the condition is episodic, a bounded update
   of pi.

Every triple (s, a, h) aggregated into D becomes the Eq. (1) label of a (one-hot
for h = +1, one-cold for h = -1) when pi trains on it (``learner.training``).

The caller then executes ``result.action`` (line 26). ``end_episode()`` runs lines
36-37: a bounded update of pi, then of A. ``update()`` starts that same bounded
update in the middle of an episode without ending it (the session starts it on a
time interval, in the place of line 32's update every b steps). With
``background=True`` an update trains a copy of the networks in a worker thread
(``learner.background``), or in a trainer process after ``use_trainer_process``
(``learner.trainer``), while ``step`` keeps deciding with the current weights;
the trained weights are swapped in at the start of the first ``step`` after the
update finished (per-step updates pause meanwhile). Updates never overlap.

The agent never reads the wall clock or touches files: ``now`` is the caller's
clock in seconds, and ``to_bytes`` / ``from_bytes`` leave storage to the caller
(the saved format is ``learner.persistence``'s).
"""

from __future__ import annotations

from collections import deque
from collections.abc import Iterable

import numpy as np
import torch

from common.checks import require_int
from learner.background import BackgroundUpdates
from learner.conditions import Condition, ModelKind, get_condition
from learner.dataset import FeedbackDataset, SampleSource, draw_mask
from learner.errors import FeedbackError, ObservationError, SettingsError
from learner.feedback import Correction, Evaluation, Feedback, Hold, Unsure, as_feedback_tuple
from learner.grace import grace_period
from learner.network import EnsembleNetwork, InferenceSnapshot
from learner.optim import StackedAdam
from learner.passive import PassiveRewardTimer, passive_reward_step
from learner.persistence import agent_state, restore_agent, state_from_bytes, state_to_bytes
from learner.queries import QueryThresholds, decide_query, target_rate_threshold
from learner.records import EpisodeSummary, EpisodeTallies, Prediction, StepResult
from learner.settings import LearnerSettings, default_architecture, make_settings
from learner.threads import torch_threads
from learner.trainer import HANG_AFTER_S, ProcessUpdates
from learner.training import BoundedUpdate, TrainedUpdate, UpdateReport, bounded_update
from learner.uncertainty import ensemble_mean, epistemic_uncertainty, normalised_head_weights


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
        """t_g of Eq. (8), in seconds."""
        epistemic = (
            s.reward_model_epistemic_threshold
            if self.condition.model is ModelKind.HUMAN_REWARD
            else s.epistemic_threshold
        )
        self.thresholds = QueryThresholds(epistemic, s.aleatoric_threshold)
        """th_e, th_a of lines 9-14 (recomputed at episode ends with a target query rate)."""
        self.dataset: FeedbackDataset | None = None
        self.episode = 0
        self.t = 0
        self.total_steps = 0
        self.updates = 0
        self._previous: tuple[np.ndarray, int] | None = None
        self._on_hold = False
        self._timer = PassiveRewardTimer(self.grace_period)
        self._last_now: float | None = None
        self._counts = EpisodeTallies()
        self._recent_epistemic: deque[float] = deque(maxlen=s.query_rate_window)
        self._recent_aleatoric: deque[float] = deque(maxlen=s.query_rate_window)
        self._background: BackgroundUpdates[TrainedUpdate] | ProcessUpdates[TrainedUpdate] = BackgroundUpdates()
        """Where background updates train (a worker thread, or a trainer process after ``use_trainer_process``),
        and the cancel flag every update asks (``cancel_update``)."""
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
        """Lines 5-14 at ``obs``: pi(s) by the weighted ensemble mean of Eq. (3), G(s), A(s), the query decision.

        Returns the prediction and the stored form of ``obs`` (what D would aggregate).
        """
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
        """Swap in the weights of a finished background update, between two decisions."""
        finished = self._background.collect()
        if finished is not None:
            self._net, self._policy_optimizer, self._mistake_optimizer, self.last_update, self._snapshot = finished

    # -------------------------------------------------------------- public API
    @property
    def dataset_size(self) -> int:
        """|D|, the number of aggregated triples."""
        return 0 if self.dataset is None else len(self.dataset)

    @property
    def update_pending(self) -> bool:
        """A background update (at an episode's end or within one) is still training."""
        return self._background.training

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

    def _sort_feedback(self, signals: tuple[Feedback, ...]) -> tuple[Correction | None, Evaluation | None, bool]:
        """The step's correction, evaluation and unsure signal (the last of each kind); a hold signal sets the
        hold state at once (Sect. 3.3)."""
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
        return correction, evaluation, unsure

    def _take_correction(self, correction: Correction, stored: np.ndarray) -> int:
        """Lines 15-20: a_t is replaced by a_h, and (s_t, a_h, +1) is aggregated; returns a_h."""
        self._counts.corrections += 1
        if self._learns(correction):
            self._aggregate(stored, correction.action, 1, SampleSource.CORRECTION)
        return correction.action

    def _credit_evaluation(self, evaluation: Evaluation) -> bool:
        """Lines 21-25: aggregate (s_{t-1}, a_{t-1}, h); False when there is no previous step (or it is not learnt)."""
        if evaluation.h > 0:
            self._counts.rewards += 1
        else:
            self._counts.punishments += 1
        if self._previous is None or not self._learns(evaluation):
            return False
        previous_stored, previous_action = self._previous
        self._aggregate(previous_stored, previous_action, evaluation.h, SampleSource.EVALUATION)
        return True

    def _passive_reward(
        self, stored: np.ndarray, action: int, now: float, *, querying: bool, feedback_given: bool, unsure: bool
    ) -> bool:
        """Lines 27-31: aggregate (s_t, a_t, +1) once silent queries have lasted longer than t_g (Eq. 8)."""
        if not self.condition.passive_reward:
            return False
        decision = passive_reward_step(
            self._timer,
            now=now,
            querying=querying,
            feedback_given=feedback_given,
            on_hold=self._on_hold,
            unsure=unsure,
        )
        self._timer = decision.timer
        if decision.reward:
            self._aggregate(stored, action, 1, SampleSource.PASSIVE)
            self._counts.passive_rewards += 1
        return decision.reward

    def step(self, obs, feedback: Feedback | Iterable[Feedback] | None = None, now: float = 0.0) -> StepResult:
        """One pass of Algorithm 3 at state ``obs`` with the feedback gathered since the last step."""
        now = float(now)
        if not np.isfinite(now):
            raise SettingsError(f"now must be a finite time in seconds, got {now}")
        if self._last_now is not None and now < self._last_now:
            raise SettingsError(f"now must not decrease: the previous step was at {self._last_now} s, got {now} s")
        obs = self._check_observation(obs)
        correction, evaluation, unsure = self._sort_feedback(as_feedback_tuple(feedback))

        # lines 5-14: a_t = pi(s_t) (Eq. 3), u_e, u_a and the query, with the latest finished update's weights
        self._collect_finished_update()
        prediction, stored = self._prediction_for(obs)
        self._last_now = now
        self._counts.count_step(prediction, self.thresholds)
        self._recent_epistemic.append(prediction.epistemic_uncertainty)
        self._recent_aleatoric.append(prediction.aleatoric_uncertainty)

        action = prediction.policy_action
        if correction is not None:
            action = self._take_correction(correction, stored)
        credited = evaluation is not None and self._credit_evaluation(evaluation)
        passive = self._passive_reward(
            stored,
            action,
            now,
            querying=prediction.query.query,
            feedback_given=correction is not None or evaluation is not None,
            unsure=unsure,
        )
        self._previous = (stored.copy(), action)

        # lines 32-34: every b steps a bounded update of pi, unless the condition is episodic
        updated = False
        self.total_steps += 1
        if (
            not self.condition.episodic_update
            and self.total_steps % self.settings.update_every == 0
            and self.dataset_size > 0
            and not self._background.started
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

    # ----------------------------------------------------------------- updates
    def _run_update(self, *, policy_steps: int, mistake_steps: int, background: bool = False) -> None:
        data = self.dataset.view()
        rng = np.random.default_rng(self._rng.integers(2**63))
        self.updates += 1
        s = self.settings
        job = BoundedUpdate(
            policy_steps,
            mistake_steps,
            s.batch_size,
            self.condition.model,
            s.device,
            s.torch_threads,
            self._weights,
            s.mistake_targets == "out_of_bag",
            s.mistake_from_passive,
            self._snapshot.frame_weights,  # the encoder is fixed: every snapshot shares its weights
        )
        models = (self._net, self._policy_optimizer, self._mistake_optimizer)
        if background:
            self._background.start(bounded_update, models, data, rng, job)
        else:
            *_, self.last_update, self._snapshot = bounded_update(*models, data, rng, job, stop=self._background.stop)

    def wait(self, timeout: float | None = None) -> bool:
        """Block until a background update has finished (at most ``timeout`` seconds) and swap its weights in.

        True when no update is pending any more; an error of the update is raised here.
        """
        if self._background.started:
            self._background.wait(timeout)
            self._collect_finished_update()
        return not self._background.started

    def use_trainer_process(self, *, hang_after_s: float = HANG_AFTER_S) -> None:
        """From now on train background updates in a trainer process (``learner.trainer``), started here.

        The same computation as in a worker thread, so the same weights; the frame loop no longer shares
        its interpreter with training. A trainer that dies or hangs costs one update (``take_trainer_fault``).
        """
        if self._background.started:
            raise SettingsError("a background update is under way: choose the trainer before the first update")
        self._background.close()
        self._background = ProcessUpdates(hang_after_s=hang_after_s)
        self._background.prepare()

    def take_trainer_fault(self) -> str | None:
        """What went wrong with the trainer process since the last call (None when nothing did, or in a thread)."""
        return self._background.take_fault()

    def cancel_update(self) -> None:
        """Abandon the background update under way, and any later one, to leave at once (safe from any thread).

        The update stops at its next gradient step and its weights are discarded;
        the agent keeps deciding with its current weights. Meant for shutting
        down (a signal): close the agent afterwards.
        """
        self._background.cancel()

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
        if self._background.started:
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
        overlap and every episode end starts one when D has data. With a target
        query rate, th_e and th_a are then recomputed from the recent uncertainties.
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
        self._counts = EpisodeTallies()
        return summary

    # ------------------------------------------------------------ persistence
    def state_dict(self) -> dict:
        """Everything needed to resume, as plain data (``learner.persistence``), after any background update."""
        self.wait()
        return agent_state(self)

    @classmethod
    def from_state_dict(cls, state: dict) -> Agent:
        """Rebuild an agent saved with ``state_dict``; it decides exactly as the saved one would."""
        return restore_agent(cls, state)

    def to_bytes(self) -> bytes:
        """The whole agent as bytes (torch's format holding plain data only; see ``from_bytes``)."""
        return state_to_bytes(self.state_dict())

    @classmethod
    def from_bytes(cls, data: bytes) -> Agent:
        """The agent saved with ``to_bytes``, loaded with ``torch.load(weights_only=True)``.

        Only tensors and plain data are built: a file holding any other Python object
        (code, an earlier format's pickled settings) is refused with an ``AgentStateError``
        before anything in it runs.
        """
        return cls.from_state_dict(state_from_bytes(data))

    def close(self) -> None:
        """Finish (after ``cancel_update``: abandon) a background update and stop the worker thread."""
        self.wait()
        self._background.close()
