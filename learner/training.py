"""Bounded-cost updates of pi_theta (Eq. 2, or Deep TAMER's MSE) and of A_phi (Eq. 7).

Every update runs a fixed number of gradient steps on random minibatches of D,
never epochs over the whole, ever-growing data set, so its time does not grow
with the session. Each head draws its own batch with replacement (a bootstrap of
D), which keeps the ensemble diverse (Sect. 3.2.1, "different random batches").
A is updated after pi (Sect. 3.2.2) with the mistake targets of Eq. (6) computed
from the freshly updated policy; A's loss reaches only the mistake head, so
training A never changes pi.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from learner.conditions import ModelKind
from learner.dataset import DatasetView
from learner.labels import binary_cross_entropy, categorical_cross_entropy, feedback_labels, mistake_targets
from learner.network import EnsembleNetwork


def as_input(observations: np.ndarray, device: str | torch.device = "cpu") -> torch.Tensor:
    """Observations as float tensors; bytes (RAM, pixels) are scaled from 0..255 to 0..1."""
    tensor = torch.as_tensor(observations)
    tensor = tensor.float().div_(255.0) if tensor.dtype == torch.uint8 else tensor.float()
    return tensor.to(device)


def policy_actions(head_outputs: torch.Tensor, weights: torch.Tensor, model: ModelKind) -> torch.Tensor:
    """Eq. (3) in torch: the arg max of the weighted ensemble mean, for a batch (B, K, C)."""
    values = head_outputs.softmax(-1) if model is ModelKind.POLICY else head_outputs
    return torch.einsum("bkc,k->bc", values, weights).argmax(-1)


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


def policy_update(
    net: EnsembleNetwork,
    optimizer: torch.optim.Optimizer,
    data: DatasetView,
    rng: np.random.Generator,
    *,
    steps: int,
    batch_size: int,
    model: ModelKind,
    device: str = "cpu",
) -> float:
    """``steps`` gradient steps of every head on its own bootstrap batch; returns the last loss."""
    n_heads, n_actions = len(net.heads), net.n_actions
    loss_value = float("nan")
    for _ in range(steps):
        index = rng.integers(0, data.size, size=(n_heads, batch_size))
        observations = as_input(data.observations[index.ravel()], device)
        features = net.features(observations).view(n_heads, batch_size, -1)
        observations = observations.view(n_heads, batch_size, *observations.shape[1:])
        actions = data.actions[index]
        losses = []
        for k in range(n_heads):
            outputs = net.head_output(k, features[k], observations[k])
            if model is ModelKind.POLICY:
                labels = torch.from_numpy(feedback_labels(actions[k], data.h[index[k]], n_actions)).to(device)
                losses.append(categorical_cross_entropy(outputs.log_softmax(-1), labels))
            else:
                chosen = outputs.gather(1, torch.from_numpy(actions[k]).to(device)[:, None]).squeeze(1)
                target = torch.from_numpy(data.h[index[k]].astype(np.float32)).to(device)
                losses.append(torch.nn.functional.mse_loss(chosen, target))
        loss = torch.stack(losses).sum()
        optimizer.zero_grad(set_to_none=True)
        loss.backward()
        optimizer.step()
        loss_value = float(loss.detach()) / n_heads
    return loss_value


def mistake_update(
    net: EnsembleNetwork,
    optimizer: torch.optim.Optimizer,
    data: DatasetView,
    rng: np.random.Generator,
    *,
    steps: int,
    batch_size: int,
    model: ModelKind,
    weights: torch.Tensor,
    device: str = "cpu",
) -> float:
    """``steps`` gradient steps of A on Eq. (6) targets with the BCE of Eq. (7); returns the last loss."""
    loss_value = float("nan")
    for _ in range(steps):
        index = rng.integers(0, data.size, size=batch_size)
        with torch.no_grad():
            observations = as_input(data.observations[index], device)
            features = net.features(observations)
            chosen = policy_actions(net.head_outputs(features, observations), weights, model).cpu().numpy()
        targets = torch.from_numpy(mistake_targets(data.actions[index], data.h[index], chosen)).to(device)
        loss = binary_cross_entropy(net.mistake_logit(features), targets)
        optimizer.zero_grad(set_to_none=True)
        loss.backward()
        optimizer.step()
        loss_value = float(loss.detach())
    return loss_value
