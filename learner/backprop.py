"""Forward and backward passes of the agent's tanh MLPs, written out by hand.

For networks this small, autograd's bookkeeping (a graph node, a saved tensor and
a Python-visible call per operation) costs as much as the arithmetic: measured here,
one gradient step of the five CartPole heads took 0.85 ms with autograd and about
half of that with these functions. The maths is the ordinary chain rule of a stack
of affine layers with tanh between them:

    z_i = h_i W_i + b_i,   h_{i+1} = tanh(z_i),   dL/dz_i = (dL/dh_{i+1}) * (1 - h_{i+1}^2),
    dL/dW_i = h_i^T dL/dz_i,   dL/db_i = sum over the batch of dL/dz_i,   dL/dh_i = dL/dz_i W_i^T.

Layers are (W, b) pairs, W of shape (in, out) and b of shape (out,), or stacked for
G heads: W (G, in, out) and b (G, 1, out) with inputs (G, B, in), one batched
product per layer. ``tests/learner/test_network.py`` checks every gradient here
against autograd on the plain per-head network.
"""

from __future__ import annotations

import torch

Layer = tuple[torch.Tensor, torch.Tensor]


def _affine(h: torch.Tensor, weight: torch.Tensor, bias: torch.Tensor) -> torch.Tensor:
    return torch.baddbmm(bias, h, weight) if weight.dim() == 3 else torch.addmm(bias, h, weight)


def tanh_mlp_forward(x: torch.Tensor, layers: list[Layer]) -> tuple[torch.Tensor, list[torch.Tensor]]:
    """The output of affine-tanh-...-affine and the input of every layer (kept for the backward pass)."""
    inputs = []
    h = x
    last = len(layers) - 1
    for i, (weight, bias) in enumerate(layers):
        inputs.append(h)
        h = _affine(h, weight, bias)
        if i < last:
            h = h.tanh_()
    return h, inputs


def tanh_mlp_backward(
    inputs: list[torch.Tensor], layers: list[Layer], d_output: torch.Tensor, *, input_gradient: bool
) -> tuple[list[Layer], torch.Tensor | None]:
    """The gradients (dW, db) of every layer from dL/d(output), and dL/d(input) if ``input_gradient``."""
    grads: list[Layer] = [None] * len(layers)  # type: ignore[list-item]
    d = d_output
    for i in range(len(layers) - 1, -1, -1):
        weight = layers[i][0]
        h = inputs[i]
        if weight.dim() == 3:
            grads[i] = (torch.bmm(h.transpose(1, 2), d), d.sum(1, keepdim=True))
        else:
            grads[i] = (h.t() @ d, d.sum(0))
        if i == 0 and not input_gradient:
            return grads, None
        d_input = torch.bmm(d, weight.transpose(1, 2)) if weight.dim() == 3 else d @ weight.t()
        if i == 0:
            return grads, d_input
        d = d_input.mul_(1.0 - h * h)  # h = tanh(z_{i-1})
    return grads, None


def cross_entropy_gradient(outputs: torch.Tensor, labels: torch.Tensor) -> torch.Tensor:
    """d/d(outputs) of Eq. (2) averaged over the batch dimension (-2): (softmax - labels) / B.

    Exact because every Eq. (1) label sums to one (one-hot, or one-cold divided by C - 1).
    """
    return (outputs.softmax(-1) - labels).div_(outputs.shape[-2])


def squared_error_gradient(outputs: torch.Tensor, actions: torch.Tensor, h: torch.Tensor) -> torch.Tensor:
    """d/d(outputs) of Deep TAMER's mean over the batch (-1 of h) of (H(s, a) - h)^2."""
    chosen = outputs.gather(-1, actions[..., None]).squeeze(-1)
    d_chosen = (chosen - h).mul_(2.0 / h.shape[-1])
    return torch.zeros_like(outputs).scatter_(-1, actions[..., None], d_chosen[..., None])


def binary_cross_entropy_gradient(logits: torch.Tensor, targets: torch.Tensor) -> torch.Tensor:
    """d/d(logits) of Eq. (7) averaged over the batch: (sigmoid(logit) - m) / B."""
    return (logits.sigmoid() - targets).div_(logits.shape[0])
