"""Bounded-cost updates of pi_theta (Eq. 2, or Deep TAMER's MSE) and of A_phi (Eq. 7).

Every update runs a fixed number of gradient steps on random minibatches of D,
never epochs over the whole, ever-growing data set, so its time does not grow
with the session. Each head draws its own batch with replacement (a bootstrap of
D), which keeps the ensemble diverse (Sect. 3.2.1, "different random batches").
A is updated after pi (Sect. 3.2.2) with the mistake targets of Eq. (6) computed
from the freshly updated policy; A's loss reaches only the mistake head, so
training A never changes pi.

With bootstrap masks (``learner.dataset``) head k draws its batches only from the
triples in its bag. The Eq. (6) targets are then either computed in sample, by the
whole ensemble (version 1), or **out of bag**: a triple's target compares its label
with the weighted mean (Eq. 3) of only the heads that never trained on it, so A(s)
learns where labels disagree with what the policy predicts on states it did not fit,
not the residuals of its own fit (an expressive policy that memorises its labels
leaves in-sample targets near 0 everywhere). Triples that every head trained on have
no out-of-bag prediction and are left out of A's batches, as are passive labels when
``mistake_from_passive`` is off.

The work is fused: the bootstrap indices, inputs and labels of a chunk of steps
are drawn and built at once in NumPy, all heads train in one batched computation
(``EnsembleNetwork.policy_forward`` / ``policy_backward``, gradients by hand in
``learner.backprop``), and one fused Adam (``learner.optim``) steps a few stacked
tensors. Since pi does not change while A trains, the Eq. (6) targets (and the shared
features A reads) of all of A's steps come from one batched forward pass.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import torch

from learner.backprop import (
    binary_cross_entropy_gradient,
    cross_entropy_gradient,
    squared_error_gradient,
    tanh_mlp_backward,
    tanh_mlp_forward,
)
from learner.conditions import ModelKind
from learner.dataset import DatasetView, SampleSource, head_bags
from learner.errors import UpdateCancelled
from learner.labels import binary_cross_entropy, categorical_cross_entropy, feedback_labels, mistake_targets
from learner.network import EnsembleNetwork, InferenceSnapshot
from learner.optim import StackedAdam
from learner.threads import torch_threads


def as_input(observations: np.ndarray, device: str | torch.device = "cpu") -> torch.Tensor:
    """Observations as float tensors; bytes (RAM, pixels) are scaled from 0..255 to 0..1."""
    tensor = torch.as_tensor(observations)
    tensor = tensor.float().div_(255.0) if tensor.dtype == torch.uint8 else tensor.float()
    return tensor.to(device)


def policy_actions(head_outputs: torch.Tensor, weights: torch.Tensor, model: ModelKind) -> torch.Tensor:
    """Eq. (3) in torch: the arg max of the weighted ensemble mean, for a batch (B, K, C).

    ``weights`` is (K,) for one mean over all heads, or (B, K) for a mean per sample over some heads
    (the out-of-bag heads of each triple: weight 0 for the heads that trained on it).
    """
    values = head_outputs.softmax(-1) if model is ModelKind.POLICY else head_outputs
    if weights.dim() == 2:
        return torch.einsum("bkc,bk->bc", values, weights).argmax(-1)
    return torch.einsum("bkc,k->bc", values, weights).argmax(-1)


def bootstrap_indices(data: DatasetView, rng: np.random.Generator, shape: tuple[int, int, int]) -> np.ndarray:
    """Batch indices (steps, K, B): head k draws with replacement from its bag, or from all of D without masks."""
    steps, n_heads, batch = shape
    if data.masks is None:
        return rng.integers(0, data.size, size=shape)
    bags = head_bags(data.masks, data.size)
    if len(bags) != n_heads:
        raise ValueError(f"the data set's masks have {len(bags)} heads, the network has {n_heads}")
    return np.stack([bag[rng.integers(0, bag.size, size=(steps, batch))] for bag in bags], axis=1)


def mistake_candidates(data: DatasetView, *, out_of_bag: bool, from_passive: bool) -> np.ndarray:
    """The indices of D's triples that A trains on: all, without passive labels (``from_passive`` False), and
    for out-of-bag targets only triples with at least one head that never trained on them."""
    candidates = np.arange(data.size)
    if not from_passive:
        if data.source is None:
            raise ValueError("leaving passive labels out of A's targets needs the triples' sources")
        candidates = candidates[data.source[: data.size] != SampleSource.PASSIVE]
    if out_of_bag:
        if data.masks is None:
            raise ValueError("out-of-bag mistake targets need bootstrap masks")
        candidates = candidates[~data.masks[candidates].all(axis=1)]
    return candidates


@dataclass(frozen=True)
class UpdateReport:
    """What one update did."""

    policy_steps: int
    mistake_steps: int
    policy_loss: float
    """Mean per-head loss of the last gradient step (CCE, or MSE for Deep TAMER)."""
    mistake_loss: float | None
    """BCE of the last step of A, or None when A was not updated."""
    samples: int
    """Size of D that the update saw."""


CHUNK_STEPS = 50
"""Gradient steps whose batches are drawn and built at once (bounds the memory of an update)."""

StopCheck = Callable[[], bool]
"""True when an update under way must stop (``Agent.cancel_update``); asked before every gradient step."""


@dataclass(frozen=True)
class UpdatePlan:
    """What every gradient step of one update of pi or of A shares."""

    batch_size: int
    """Triples per minibatch (per head for pi)."""
    model: ModelKind
    """pi's kind: a policy (Eq. 2 on the Eq. 1 labels) or Deep TAMER's H(s, a)."""
    device: str = "cpu"
    stop: StopCheck | None = None
    """Asked before every step; when it says True the update raises ``UpdateCancelled``."""


def _check_stop(stop: StopCheck | None, done: int, steps: int) -> None:
    if stop is not None and stop():
        raise UpdateCancelled(f"the update was cancelled after {done} of {steps} gradient steps")


def _chunks(steps: int) -> list[int]:
    return [min(CHUNK_STEPS, steps - start) for start in range(0, steps, CHUNK_STEPS)]


def ensemble_loss(outputs: torch.Tensor, actions: torch.Tensor, labels_or_h: torch.Tensor, model: ModelKind):
    """The sum over heads of each head's loss on its own batch; outputs (K, B, C).

    POLICY: Eq. (2), the CCE of each head against the Eq. (1) labels (K, B, C).
    HUMAN_REWARD (Deep TAMER): the MSE between H(s, a) of the labelled action and h (K, B).
    Both are batch means per head, summed over the K heads.
    """
    n_heads = outputs.shape[0]
    if model is ModelKind.POLICY:
        return n_heads * categorical_cross_entropy(outputs.log_softmax(-1), labels_or_h)
    chosen = outputs.gather(-1, actions[..., None]).squeeze(-1)
    return n_heads * torch.nn.functional.mse_loss(chosen, labels_or_h)


def policy_step(
    net: EnsembleNetwork,
    optimizer: StackedAdam,
    inputs: torch.Tensor,
    actions: torch.Tensor,
    targets: torch.Tensor,
    model: ModelKind,
) -> torch.Tensor:
    """One gradient step of every head, head k on batch k: inputs (K, B, n); returns the outputs (K, B, C).

    targets: the Eq. (1) labels (K, B, C) for the policy, or h (K, B) for Deep TAMER's H(s, a).
    The gradient is that of ``ensemble_loss``.
    """
    with torch.no_grad():
        outputs, cache = net.policy_forward(inputs)
        if model is ModelKind.POLICY:
            d_outputs = cross_entropy_gradient(outputs, targets)
        else:
            d_outputs = squared_error_gradient(outputs, actions, targets)
        optimizer.step(net.policy_backward(cache, d_outputs))
    return outputs


def mistake_step(net: EnsembleNetwork, optimizer: StackedAdam, features: torch.Tensor, targets: torch.Tensor):
    """One gradient step of A(s) on Eq. (7) for what A reads (B, W) and mistake targets (B,); returns the logits."""
    with torch.no_grad():
        layers = net.mistake_layers()
        logits, inputs_of_layers = tanh_mlp_forward(features, layers)
        logits = logits.squeeze(-1)
        grads, _ = tanh_mlp_backward(
            inputs_of_layers, layers, binary_cross_entropy_gradient(logits, targets)[:, None], input_gradient=False
        )
        optimizer.step([g for dw, db in grads for g in (dw.t(), db)])
    return logits


def policy_update(
    net: EnsembleNetwork,
    optimizer: StackedAdam,
    data: DatasetView,
    rng: np.random.Generator,
    *,
    steps: int,
    plan: UpdatePlan,
) -> float:
    """``steps`` gradient steps of every head on its own bootstrap batch; returns the last step's loss per head."""
    batch_size, model, device = plan.batch_size, plan.model, plan.device
    n_heads, n_actions = net.n_heads, net.n_actions
    loss_value = float("nan")
    done = 0
    for n in _chunks(steps):
        index = bootstrap_indices(data, rng, (n, n_heads, batch_size))
        flat = index.reshape(-1)
        inputs = as_input(data.observations[flat], device).view(n, n_heads, batch_size, -1)
        actions = torch.from_numpy(data.actions[flat]).to(device).view(n, n_heads, batch_size)
        if model is ModelKind.POLICY:
            labels = feedback_labels(data.actions[flat], data.h[flat], n_actions)
            targets = torch.from_numpy(labels).to(device).view(n, n_heads, batch_size, n_actions)
        else:
            targets = torch.from_numpy(data.h[flat].astype(np.float32)).to(device).view(n, n_heads, batch_size)
        for i in range(n):
            _check_stop(plan.stop, done, steps)
            outputs = policy_step(net, optimizer, inputs[i], actions[i], targets[i], model)
            done += 1
        loss_value = float(ensemble_loss(outputs, actions[-1], targets[-1], model)) / n_heads
    return loss_value


def mistake_update(
    net: EnsembleNetwork,
    optimizer: StackedAdam,
    data: DatasetView,
    rng: np.random.Generator,
    *,
    steps: int,
    plan: UpdatePlan,
    weights: torch.Tensor,
    out_of_bag: bool = False,
    from_passive: bool = True,
) -> float:
    """``steps`` gradient steps of A on Eq. (6) targets with the BCE of Eq. (7); returns the last step's loss
    (NaN, and nothing trained, when no triple qualifies).

    ``weights``: the head weights of Eq. (3). ``out_of_bag``: each triple's Eq. (6) target uses the weighted
    mean of its out-of-bag heads only (module docstring); ``from_passive`` False leaves passive labels out.
    """
    candidates = mistake_candidates(data, out_of_bag=out_of_bag, from_passive=from_passive)
    if candidates.size == 0:
        return float("nan")
    loss_value = float("nan")
    done = 0
    for n in _chunks(steps):
        index = candidates[rng.integers(0, candidates.size, size=n * plan.batch_size)]
        with torch.no_grad():
            inputs = as_input(data.observations[index], plan.device)
            features = net.features(inputs)
            head_weights = weights
            if out_of_bag:
                head_weights = weights[None, :] * torch.from_numpy(~data.masks[index]).to(weights)
            chosen = policy_actions(net.head_outputs(inputs, features), head_weights, plan.model).cpu().numpy()
            features = net.mistake_inputs_of(inputs, features)
        targets = torch.from_numpy(mistake_targets(data.actions[index], data.h[index], chosen)).to(plan.device)
        features = features.view(n, plan.batch_size, -1)
        targets = targets.view(n, plan.batch_size)
        for i in range(n):
            _check_stop(plan.stop, done, steps)
            logits = mistake_step(net, optimizer, features[i], targets[i])
            done += 1
        loss_value = float(binary_cross_entropy(logits, targets[-1]))
    return loss_value


@dataclass(frozen=True)
class BoundedUpdate:
    """Everything of one bounded update (lines 36-37) that is not the networks, the data or the random stream:
    plain values, so the update can train in another thread or another process."""

    policy_steps: int
    mistake_steps: int
    """Gradient steps of A after pi's; 0 when the condition has no mistake model."""
    batch_size: int
    model: ModelKind
    device: str
    torch_threads: int
    weights: torch.Tensor
    """The ensemble's head weights of Eq. (3), for A's targets."""
    out_of_bag: bool
    from_passive: bool
    frame_weights: tuple | None = None
    """The fixed frame encoder's weights (pixels), which every decision snapshot shares; None otherwise."""


TrainedUpdate = tuple[EnsembleNetwork, StackedAdam, StackedAdam, UpdateReport, InferenceSnapshot]
"""What an update hands back: the trained network, its two optimisers, its report and the snapshot to decide with."""


def bounded_update(
    net: EnsembleNetwork,
    policy_optimizer: StackedAdam,
    mistake_optimizer: StackedAdam,
    data: DatasetView,
    rng: np.random.Generator,
    job: BoundedUpdate,
    *,
    stop: StopCheck | None = None,
) -> TrainedUpdate:
    """Lines 36-37 of Algorithm 3: ``job.policy_steps`` gradient steps of pi, then ``job.mistake_steps`` of A
    (Eq. 6-7), on ``torch_threads`` threads; returns the trained networks, their optimisers, the report and the
    NumPy snapshot the agent decides with (built here, off the frame loop). A module-level function of plain
    inputs, so it trains the same in a worker thread or in a trainer process."""
    plan = UpdatePlan(job.batch_size, job.model, job.device, stop=stop)
    with torch_threads(job.torch_threads):
        policy_loss = policy_update(net, policy_optimizer, data, rng, steps=job.policy_steps, plan=plan)
        mistake_loss = None
        if job.mistake_steps:
            mistake_loss = mistake_update(
                net,
                mistake_optimizer,
                data,
                rng,
                steps=job.mistake_steps,
                plan=plan,
                weights=job.weights,
                out_of_bag=job.out_of_bag,
                from_passive=job.from_passive,
            )
    report = UpdateReport(job.policy_steps, job.mistake_steps, policy_loss, mistake_loss, data.size)
    return net, policy_optimizer, mistake_optimizer, report, InferenceSnapshot(net, frame_weights=job.frame_weights)
