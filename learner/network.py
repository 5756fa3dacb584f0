"""The network of Fig. 2 (Sect. 3.2.3): a shared hidden layer feeding K policy heads and
the mistake-prediction head A(s).

* The shared layer (gray in Fig. 2) is one tanh layer after the input (after a small
  conv stack for stacked frames).
* Each policy head (blue) is an MLP of its own width and depth ending in C outputs:
  logits of a softmax for ICREATe's policy, or values H(s, a) for Deep TAMER.
* The mistake head (green) ends in one logit of a sigmoid, A(s) = sigmoid(logit).

Heads start different: each is initialised from its own random stream and its
output bias gets per-action random offsets (``head_bias_std``), so their softmax
outputs differ before any data (a constant offset per head, as in the authors'
code, would vanish in the softmax). The mistake head's bias starts at
``mistake_bias`` (-4), so A(s) is near 0 at the start.

Bias offsets alone are not enough for the ensemble to stay uncertain away from
the data: a trained head extrapolates from the data it saw, and with a shared,
saturating layer all heads extrapolate alike (measured here: G fell to 0.001 on
far-away CartPole states). So each head also carries a fixed, untrained random
linear "prior" function of the input (randomized prior functions, Osband et al.
2018), added to its output with weight ``prior_scale``: near the data the
trainable part compensates it; away from the data the priors, which grow with the
distance and point in different directions, make the heads disagree (measured
with 20 CartPole-like training states: median G at distance 10 from them rose
from 0.000 without priors to 0.37 with ``prior_scale`` 3; a larger scale makes
the heads disagree closer to the data but slows learning from noisy labels). This
is our reading of the paper's "randomly initialize the weights, forcing each
output to start in different ranges" (Sect. 3.2.1).
"""

from __future__ import annotations

import math

import numpy as np
import torch
from torch import nn

from learner.settings import Architecture


def _mlp(in_features: int, hidden: tuple[int, ...], out_features: int) -> nn.Sequential:
    layers: list[nn.Module] = []
    width = in_features
    for h in hidden:
        layers += [nn.Linear(width, h), nn.Tanh()]
        width = h
    layers.append(nn.Linear(width, out_features))
    return nn.Sequential(*layers)


def _conv_trunk(obs_shape: tuple[int, ...], width: int) -> tuple[nn.Sequential, int]:
    channels, height, wide = obs_shape
    conv = nn.Sequential(
        nn.Conv2d(channels, 16, kernel_size=8, stride=4),
        nn.ReLU(),
        nn.Conv2d(16, 32, kernel_size=4, stride=2),
        nn.ReLU(),
        nn.Flatten(),
    )
    with torch.no_grad():
        flat = conv(torch.zeros(1, channels, height, wide)).shape[1]
    return nn.Sequential(conv, nn.Linear(flat, width), nn.Tanh()), width


def _reinitialise(module: nn.Module, generator: torch.Generator) -> None:
    """PyTorch's default uniform(-1/sqrt(fan_in), 1/sqrt(fan_in)) init, from an explicit stream."""
    for layer in module.modules():
        if isinstance(layer, nn.Linear | nn.Conv2d):
            fan_in = layer.weight[0].numel()
            bound = 1.0 / math.sqrt(fan_in)
            with torch.no_grad():
                layer.weight.uniform_(-bound, bound, generator=generator)
                layer.bias.uniform_(-bound, bound, generator=generator)


def _prior_input(observations: torch.Tensor) -> torch.Tensor:
    """What the priors read: the input itself, or 4x4-pooled frames for pixels."""
    if observations.dim() == 4:
        observations = nn.functional.avg_pool2d(observations, 4)
    return observations.flatten(1)


class EnsembleNetwork(nn.Module):
    """Shared layer, K heads with C outputs each (plus fixed random priors), and the mistake head A(s)."""

    def __init__(
        self,
        obs_shape: tuple[int, ...],
        n_actions: int,
        architecture: Architecture,
        *,
        seed: int,
        head_bias_std: float,
        mistake_bias: float,
        prior_scale: float,
    ) -> None:
        super().__init__()
        if architecture.convolutional:
            self.trunk, width = _conv_trunk(obs_shape, architecture.trunk_width)
        else:
            width = architecture.trunk_width
            self.trunk = nn.Sequential(nn.Linear(math.prod(obs_shape), width), nn.Tanh())
        self.heads = nn.ModuleList(_mlp(width, h, n_actions) for h in architecture.head_layers)
        self.mistake_head = _mlp(width, architecture.mistake_layers, 1)
        self.n_actions = n_actions
        self.prior_scale = prior_scale
        with torch.no_grad():
            prior_features = _prior_input(torch.zeros(1, *obs_shape)).shape[1]
        self.priors = nn.ModuleList(nn.Linear(prior_features, n_actions) for _ in architecture.head_layers)
        self.priors.requires_grad_(False)

        generator = torch.Generator().manual_seed(seed)
        _reinitialise(self.trunk, generator)
        for head in self.heads:
            _reinitialise(head, generator)
            with torch.no_grad():
                head[-1].bias.add_(head_bias_std * torch.randn(n_actions, generator=generator))
        for prior in self.priors:
            _reinitialise(prior, generator)
        _reinitialise(self.mistake_head, generator)
        with torch.no_grad():
            self.mistake_head[-1].bias.fill_(mistake_bias)

    @property
    def policy_parameters(self) -> list[nn.Parameter]:
        """theta: the shared layer and the ensemble heads."""
        return [*self.trunk.parameters(), *self.heads.parameters()]

    @property
    def mistake_parameters(self) -> list[nn.Parameter]:
        """phi: the mistake head (it reads the shared features without changing them)."""
        return list(self.mistake_head.parameters())

    def features(self, observations: torch.Tensor) -> torch.Tensor:
        """The shared hidden layer for a batch of observations (B, n) or (B, C, H, W)."""
        return self.trunk(observations)

    def head_output(self, k: int, features: torch.Tensor, observations: torch.Tensor) -> torch.Tensor:
        """Head k's C outputs (B, C): its trainable part plus its fixed prior."""
        output = self.heads[k](features)
        if self.prior_scale:
            output = output + self.prior_scale * self.priors[k](_prior_input(observations))
        return output

    def head_outputs(self, features: torch.Tensor, observations: torch.Tensor) -> torch.Tensor:
        """Every head's C outputs, shape (B, K, C)."""
        return torch.stack([self.head_output(k, features, observations) for k in range(len(self.heads))], dim=1)

    def mistake_logit(self, features: torch.Tensor) -> torch.Tensor:
        """The logit of A(s), shape (B,)."""
        return self.mistake_head(features).squeeze(-1)

    def forward(self, observations: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """(head outputs (B, K, C), mistake logits (B,))."""
        features = self.features(observations)
        return self.head_outputs(features, observations), self.mistake_logit(features)


def _numpy_layers(sequential: nn.Sequential) -> tuple[tuple[np.ndarray, np.ndarray, bool], ...]:
    """(W^T, b, tanh after?) for each Linear of an MLP built by ``_mlp``."""
    modules = list(sequential)
    layers = []
    for i, module in enumerate(modules):
        if isinstance(module, nn.Linear):
            followed_by_tanh = i + 1 < len(modules) and isinstance(modules[i + 1], nn.Tanh)
            weight = module.weight.detach().cpu().numpy().T.astype(np.float64)
            bias = module.bias.detach().cpu().numpy().astype(np.float64)
            layers.append((np.ascontiguousarray(weight), bias, followed_by_tanh))
    return tuple(layers)


def _apply(layers, x: np.ndarray) -> np.ndarray:
    for weight, bias, tanh in layers:
        x = x @ weight + bias
        if tanh:
            x = np.tanh(x)
    return x


class InferenceSnapshot:
    """A frozen NumPy copy of the network for deciding one state at a time.

    Deciding with NumPy instead of torch avoids torch's per-operation overhead at
    batch size 1 (about 0.3 ms for the 5 heads, against about 0.05 ms here), and a
    snapshot never changes while a background update trains the torch network, so
    swapping in a new snapshot is atomic. Frame stacks go through a frozen copy of
    the torch conv trunk.
    """

    def __init__(self, net: EnsembleNetwork) -> None:
        self.convolutional = not isinstance(net.trunk[0], nn.Linear)
        if self.convolutional:
            import copy

            self._torch_trunk = copy.deepcopy(net.trunk).cpu().eval()
            self._trunk = ()
        else:
            weight, bias, _ = _numpy_layers(net.trunk[:1])[0]
            self._trunk = ((weight, bias, True),)  # Linear then Tanh
        self._heads = tuple(_numpy_layers(head) for head in net.heads)
        self._priors = tuple(_numpy_layers(nn.Sequential(prior)) for prior in net.priors)
        self._mistake = _numpy_layers(net.mistake_head)
        self.prior_scale = net.prior_scale

    def evaluate(self, observation: torch.Tensor) -> tuple[np.ndarray, float]:
        """(head outputs (K, C), mistake logit) for one observation given as a (1, ...) float tensor."""
        if self.convolutional:
            with torch.inference_mode():
                features = self._torch_trunk(observation).numpy()[0].astype(np.float64)
            prior_input = _prior_input(observation).numpy()[0].astype(np.float64)
        else:
            x = observation.numpy()[0].astype(np.float64)
            features = _apply(self._trunk, x)
            prior_input = x
        outputs = np.stack([_apply(head, features) for head in self._heads])
        if self.prior_scale:
            outputs += self.prior_scale * np.stack([_apply(prior, prior_input) for prior in self._priors])
        return outputs, float(_apply(self._mistake, features)[0])
