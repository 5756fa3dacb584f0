"""The network of Fig. 2 (Sect. 3.2.3): a shared hidden layer feeding K policy heads and
the mistake-prediction head A(s).

* The shared layer (gray in Fig. 2) is one tanh layer after the input.
* Each policy head (blue) is an MLP of its own width and depth ending in C outputs:
  logits of a softmax for ICREATe's policy, or values H(s, a) for Deep TAMER.
* The mistake head (green) ends in one logit of a sigmoid, A(s) = sigmoid(logit). It reads the
  shared layer (Fig. 2) or, with ``mistake_input="own"``, the network's input through a hidden
  layer of its own (as the authors' code did), so that A's features are not shaped by the policy.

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

**One fused computation for the ensemble.** Consecutive heads of equal depth form a
group (``fused_groups``) whose layers are stored stacked, one (G, in, out) weight per
layer, padded with zeros to the widest head of the group. A padded unit has zero weights in and out, so it
computes tanh(0) = 0, contributes nothing, and receives exactly zero gradient
(and zero weight decay), so it stays zero through training: every head keeps its
own width and depth, and the group's layer is one batched matrix product. Each
head still sees its own batch: ``policy_forward`` takes inputs of shape
(K, B, n), row k for head k. ``head_layers`` returns a head's true, unpadded
weights; ``reference_head_output`` computes a head the plain way from them (for
the equivalence tests and the NumPy snapshot).

**Frames go through a fixed encoder.** For stacked frames (C, H, W) the input of
the trainable network is a fixed, untrained random convolutional encoding
(``FrameEncoder``), computed once per observation when the agent sees it and
stored in D instead of the frames, as Deep TAMER did with its fixed pretrained
encoder (Warnell et al. 2018). Training a conv trunk end to end costs about
18 MFLOP per sample and gradient step, 1.7 TFLOP per end-of-episode update of 300
steps of five heads with 64 samples each: a minute on this CPU, too slow for an
episode break. The paper does not specify its network for Enduro.
"""

from __future__ import annotations

import math

import numpy as np
import torch
from torch import nn

from learner.backprop import Layer, tanh_mlp_backward, tanh_mlp_forward
from learner.settings import Architecture


def _mlp(in_features: int, hidden: tuple[int, ...], out_features: int) -> nn.Sequential:
    layers: list[nn.Module] = []
    width = in_features
    for h in hidden:
        layers += [nn.Linear(width, h), nn.Tanh()]
        width = h
    layers.append(nn.Linear(width, out_features))
    return nn.Sequential(*layers)


def _uniform_linear(
    out_features: int, in_features: int, generator: torch.Generator
) -> tuple[torch.Tensor, torch.Tensor]:
    """PyTorch's default Linear init, uniform(+-1/sqrt(fan_in)), weight (out, in) then bias, from ``generator``."""
    bound = 1.0 / math.sqrt(in_features)
    weight = torch.empty(out_features, in_features).uniform_(-bound, bound, generator=generator)
    bias = torch.empty(out_features).uniform_(-bound, bound, generator=generator)
    return weight, bias


def _reinitialise(module: nn.Module, generator: torch.Generator) -> None:
    """Every Linear of ``module`` re-drawn with ``_uniform_linear`` from an explicit stream."""
    for layer in module.modules():
        if isinstance(layer, nn.Linear):
            weight, bias = _uniform_linear(layer.out_features, layer.in_features, generator)
            with torch.no_grad():
                layer.weight.copy_(weight)
                layer.bias.copy_(bias)


MAX_PADDING = 2.0
"""A group takes the next head while its padded multiply-adds stay within this factor of its heads' own."""


def _multiply_adds(sizes: tuple[int, ...]) -> int:
    return sum(a * b for a, b in zip(sizes, sizes[1:], strict=False))


def fused_groups(
    head_layers: tuple[tuple[int, ...], ...], in_features: int, n_actions: int, max_padding: float = MAX_PADDING
) -> tuple[tuple[int, ...], ...]:
    """Runs of consecutive heads of one depth that are stacked into one group (``StackedHeads``).

    Greedy: a group takes the next head if it has the group's depth and the padded
    group's multiply-adds stay within ``max_padding`` times those of its heads alone.
    Stacking saves operations, padding costs arithmetic. For the default heads every
    grouping measured here (one group per depth, one per head, this rule: CartPole's heads
    in three groups, the RAM heads in two) gave the same update time within this machine's
    noise (0.27 s and 0.58-0.66 s); the bound keeps one very wide head from multiplying the
    work of the narrow heads stacked with it in a custom architecture.
    """
    groups: list[list[int]] = []
    for k, hidden in enumerate(head_layers):
        if groups and len(head_layers[groups[-1][0]]) == len(hidden):
            candidate = [*groups[-1], k]
            sizes = [(in_features, *head_layers[j], n_actions) for j in candidate]
            padded = len(candidate) * _multiply_adds(tuple(max(column) for column in zip(*sizes, strict=True)))
            if padded <= max_padding * sum(_multiply_adds(size) for size in sizes):
                groups[-1] = candidate
                continue
        groups.append([k])
    return tuple(tuple(group) for group in groups)


class FrameEncoder(nn.Module):
    """A fixed random encoding of stacked frames (C, H, W) into ``width`` numbers.

    Two ReLU conv layers (8x8 stride 4, 16 channels; 4x4 stride 2, 32 channels; He
    initialisation, so activations keep their scale), a fixed random projection to
    ``width`` numbers, then each encoding is standardised to mean 0 and standard
    deviation 1 across its numbers, so the trainable layer sees inputs of unit
    scale whatever the frames' brightness. Never trained.
    """

    def __init__(self, obs_shape: tuple[int, ...], width: int, generator: torch.Generator) -> None:
        super().__init__()
        channels, height, wide = obs_shape
        self.conv = nn.Sequential(
            nn.Conv2d(channels, 16, kernel_size=8, stride=4),
            nn.ReLU(),
            nn.Conv2d(16, 32, kernel_size=4, stride=2),
            nn.ReLU(),
            nn.Flatten(),
        )
        with torch.no_grad():
            for layer in self.conv:
                if isinstance(layer, nn.Conv2d):
                    fan_in = layer.weight[0].numel()
                    layer.weight.normal_(0.0, math.sqrt(2.0 / fan_in), generator=generator)
                    layer.bias.zero_()
            flat = self.conv(torch.zeros(1, channels, height, wide)).shape[1]
        self.projection = nn.Linear(flat, width)
        with torch.no_grad():
            self.projection.weight.normal_(0.0, 1.0 / math.sqrt(flat), generator=generator)
            self.projection.bias.zero_()
        self.requires_grad_(False)

    def forward(self, frames: torch.Tensor) -> torch.Tensor:
        z = self.projection(self.conv(frames))
        z = z - z.mean(-1, keepdim=True)
        return z / (z.std(-1, keepdim=True) + 1e-6)

    def frame_weights(self) -> tuple:
        """The encoder's weights as contiguous float32 tensors laid out for ``encode_frame`` (copies)."""
        convs = [m for m in self.conv if isinstance(m, nn.Conv2d)]
        return (
            tuple(
                (
                    c.weight.detach().reshape(c.out_channels, -1).t().contiguous(),
                    c.bias.detach().clone(),
                    c.kernel_size[0],
                    c.stride[0],
                )
                for c in convs
            ),
            self.projection.weight.detach().t().contiguous(),
            self.projection.bias.detach().clone(),
        )


def encode_frame(frames: np.ndarray, weights: tuple) -> np.ndarray:
    """``FrameEncoder`` for one frame stack (C, H, W) (about 5x faster than the conv layers at batch 1).

    Each convolution is one matrix product over the image's patches (im2col), patch
    entries ordered (channel, row, column) as in torch's (out, in, kh, kw) weights. The
    patches are cut in NumPy; the products run in torch, which obeys ``torch_threads``
    (NumPy's OpenBLAS takes one thread per core, and measured here a product of this size
    took 20 ms instead of 0.4 ms while another process used a core). Call it inside
    ``torch_threads``.
    """
    convs, projection, bias = weights
    x = np.asarray(frames, dtype=np.float32)
    if frames.dtype == np.uint8:
        x *= np.float32(1.0 / 255.0)  # as ``training.as_input``
    for weight, conv_bias, kernel, stride in convs:
        windows = np.lib.stride_tricks.sliding_window_view(x, (kernel, kernel), axis=(1, 2))[:, ::stride, ::stride]
        rows, cols = windows.shape[1:3]
        patches = torch.from_numpy(np.ascontiguousarray(windows.transpose(1, 2, 0, 3, 4)).reshape(rows * cols, -1))
        x = torch.addmm(conv_bias, patches, weight).relu_().t().reshape(-1, rows, cols).numpy()
    z = torch.addmm(bias, torch.from_numpy(np.ascontiguousarray(x)).reshape(1, -1), projection)[0]
    z -= z.mean()
    return (z / (z.std() + 1e-6)).numpy()


class StackedHeads(nn.Module):
    """Policy heads of one depth, their layers stacked (G, in, out) and zero-padded to the widest head."""

    def __init__(
        self,
        in_features: int,
        hidden: tuple[tuple[int, ...], ...],
        out_features: int,
        initial: list[list[tuple[torch.Tensor, torch.Tensor]]],
    ) -> None:
        super().__init__()
        depth = len(hidden[0])
        if any(len(h) != depth for h in hidden):
            raise ValueError(f"a stacked group needs heads of one depth, got hidden widths {hidden}")
        self.widths = tuple((in_features, *h, out_features) for h in hidden)
        padded = [max(w[i] for w in self.widths) for i in range(depth + 2)]
        self.weights = nn.ParameterList()
        self.biases = nn.ParameterList()
        for i in range(depth + 1):
            weight = torch.zeros(len(hidden), padded[i], padded[i + 1])
            bias = torch.zeros(len(hidden), 1, padded[i + 1])
            for g, layers in enumerate(initial):
                w, b = layers[i]  # (out, in), (out,)
                weight[g, : w.shape[1], : w.shape[0]] = w.T
                bias[g, 0, : b.shape[0]] = b
            self.weights.append(nn.Parameter(weight))
            self.biases.append(nn.Parameter(bias))
        self._layers = list(zip(self.weights, self.biases, strict=True))  # ParameterList iteration is slow

    def layers(self) -> list[Layer]:
        """The stacked (W (G, in, out), b (G, 1, out)) of every layer."""
        return self._layers

    def head_layers(self, g: int) -> list[tuple[torch.Tensor, torch.Tensor]]:
        """Head g's true (unpadded) layers as (W (in, out), b (out,)) pairs."""
        widths = self.widths[g]
        return [
            (self.weights[i][g, : widths[i], : widths[i + 1]], self.biases[i][g, 0, : widths[i + 1]])
            for i in range(len(self.weights))
        ]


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
        mistake_input: str = "shared",
    ) -> None:
        super().__init__()
        generator = torch.Generator().manual_seed(seed)
        if architecture.convolutional:
            if len(obs_shape) != 3:
                raise ValueError(f"a convolutional architecture needs frames (C, H, W), got shape {obs_shape}")
            self.encoder: FrameEncoder | None = FrameEncoder(obs_shape, architecture.encoding_width, generator)
            in_features = architecture.encoding_width
        else:
            self.encoder = None
            in_features = math.prod(obs_shape)
        self.in_features = in_features
        self.n_actions = n_actions
        self.n_heads = len(architecture.head_layers)
        self.prior_scale = prior_scale
        width = architecture.trunk_width

        # Draw order: trunk; each head (its layers, then its bias offsets); priors; mistake head.
        self.trunk = nn.Sequential(nn.Linear(in_features, width), nn.Tanh())
        _reinitialise(self.trunk, generator)
        initial = []
        for hidden in architecture.head_layers:
            sizes = (width, *hidden, n_actions)
            layers = [_uniform_linear(sizes[i + 1], sizes[i], generator) for i in range(len(sizes) - 1)]
            layers[-1][1].add_(head_bias_std * torch.randn(n_actions, generator=generator))
            initial.append(layers)
        prior_weight = torch.empty(self.n_heads, in_features, n_actions)
        prior_bias = torch.empty(self.n_heads, 1, n_actions)
        for k in range(self.n_heads):
            w, b = _uniform_linear(n_actions, in_features, generator)
            prior_weight[k], prior_bias[k, 0] = w.T, b
        self.register_buffer("prior_weight", prior_weight)
        self.register_buffer("prior_bias", prior_bias)
        if mistake_input not in ("shared", "own"):
            raise ValueError(f"mistake_input must be 'shared' or 'own', got {mistake_input!r}")
        self.mistake_input = mistake_input
        if mistake_input == "shared":
            self.mistake_head = _mlp(width, architecture.mistake_layers, 1)
        else:  # its own hidden layer of the trunk's width on the network's input, then the mistake layers
            self.mistake_head = _mlp(in_features, (width, *architecture.mistake_layers), 1)
        _reinitialise(self.mistake_head, generator)
        with torch.no_grad():
            self.mistake_head[-1].bias.fill_(mistake_bias)

        self.groups = fused_groups(architecture.head_layers, width, n_actions)
        self.head_groups = nn.ModuleList(
            StackedHeads(width, tuple(architecture.head_layers[k] for k in g), n_actions, [initial[k] for k in g])
            for g in self.groups
        )
        self._slices = [slice(g[0], g[-1] + 1) for g in self.groups]

    @property
    def policy_parameters(self) -> list[nn.Parameter]:
        """theta: the shared layer and the ensemble heads."""
        return [*self.trunk.parameters(), *self.head_groups.parameters()]

    @property
    def mistake_parameters(self) -> list[nn.Parameter]:
        """phi: the mistake head (it reads the shared features without changing them, or its own input)."""
        return list(self.mistake_head.parameters())

    def encode(self, observations: torch.Tensor) -> torch.Tensor:
        """The trainable network's input: the fixed frame encoding, or the (flattened) observation itself."""
        if self.encoder is None:
            return observations.flatten(1)
        with torch.no_grad():
            return self.encoder(observations)

    def features(self, inputs: torch.Tensor) -> torch.Tensor:
        """The shared hidden layer for encoded inputs (..., n)."""
        return self.trunk(inputs)

    def priors(self, inputs: torch.Tensor) -> torch.Tensor:
        """Every head's fixed prior on its own inputs: (K, B, n) to (K, B, C)."""
        return torch.baddbmm(self.prior_bias, inputs, self.prior_weight)

    def prior_matrix(self) -> tuple[torch.Tensor, torch.Tensor]:
        """Every head's prior as one (n, K * C) weight and (K * C,) bias, for inputs shared by all heads."""
        return self.prior_weight.permute(1, 0, 2).reshape(self.in_features, -1), self.prior_bias.reshape(-1)

    def head_outputs(self, inputs: torch.Tensor, features: torch.Tensor | None = None) -> torch.Tensor:
        """Every head on the same batch: inputs (B, n) to outputs (B, K, C); the shared layer runs once
        (or not at all when its ``features`` are given).

        Each head runs on its own unpadded weights: on one large batch (A's targets) the
        padding of a stacked group costs more than the batched product saves (measured here).
        """
        if features is None:
            features = self.trunk(inputs)
        outputs = torch.stack([self._plain_head(k, features) for k in range(self.n_heads)], dim=1)
        if self.prior_scale:
            weight, bias = self.prior_matrix()
            outputs = outputs + self.prior_scale * torch.addmm(bias, inputs, weight).view_as(outputs)
        return outputs

    def _plain_head(self, k: int, features: torch.Tensor) -> torch.Tensor:
        return tanh_mlp_forward(features, self.head_layers(k))[0]

    def policy_forward(self, inputs: torch.Tensor) -> tuple[torch.Tensor, tuple]:
        """Every head on its own batch, inputs (K, B, n) with row k for head k, to outputs (K, B, C),
        and what ``policy_backward`` needs. Computed without autograd: call it under ``torch.no_grad``."""
        n_heads, batch, n = inputs.shape
        flat = inputs.reshape(n_heads * batch, n)
        trunk = self.trunk[0]
        features = torch.addmm(trunk.bias, flat, trunk.weight.t()).tanh_()
        grouped = features.view(n_heads, batch, -1)
        outputs, activations = [], []
        for heads, part in zip(self.head_groups, self._slices, strict=True):
            output, inputs_of_layers = tanh_mlp_forward(grouped[part], heads.layers())
            outputs.append(output)
            activations.append(inputs_of_layers)
        outputs = torch.cat(outputs, dim=0)
        if self.prior_scale:
            outputs += self.prior_scale * self.priors(inputs)
        return outputs, (flat, features, activations)

    def policy_backward(self, cache: tuple, d_outputs: torch.Tensor) -> list[torch.Tensor]:
        """The gradient of every ``policy_parameters`` tensor (in that order) from dL/d(outputs) (K, B, C)."""
        flat, features, activations = cache
        head_grads, d_features = [], []
        for heads, part, inputs_of_layers in zip(self.head_groups, self._slices, activations, strict=True):
            grads, d_in = tanh_mlp_backward(inputs_of_layers, heads.layers(), d_outputs[part], input_gradient=True)
            head_grads += [dw for dw, _ in grads] + [db for _, db in grads]
            d_features.append(d_in)
        d_pre = torch.cat(d_features, dim=0).view_as(features).mul_(1.0 - features * features)
        return [d_pre.t() @ flat, d_pre.sum(0), *head_grads]

    def mistake_layers(self) -> list[Layer]:
        """The mistake head's (W (in, out), b) layers, views of its parameters."""
        return [(m.weight.t(), m.bias) for m in self.mistake_head if isinstance(m, nn.Linear)]

    def mistake_logit(self, mistake_inputs: torch.Tensor) -> torch.Tensor:
        """The logit of A(s), shape (B,), from what A reads (``mistake_inputs_of``)."""
        return self.mistake_head(mistake_inputs).squeeze(-1)

    def mistake_inputs_of(self, inputs: torch.Tensor, features: torch.Tensor) -> torch.Tensor:
        """What A(s) reads: the shared features (Fig. 2) or, with ``mistake_input="own"``, the encoded input."""
        return features if self.mistake_input == "shared" else inputs

    def forward(self, inputs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """(head outputs (B, K, C), mistake logits (B,)) for encoded inputs (B, n)."""
        features = self.features(inputs)
        return self.head_outputs(inputs, features), self.mistake_logit(self.mistake_inputs_of(inputs, features))

    def head_layers(self, k: int) -> list[tuple[torch.Tensor, torch.Tensor]]:
        """Head k's true (unpadded) layers as (W (in, out), b (out,)) pairs."""
        for group, heads in zip(self.groups, self.head_groups, strict=True):
            if k in group:
                return heads.head_layers(group.index(k))
        raise IndexError(f"head index must lie in 0..{self.n_heads - 1}, got {k}")

    def reference_head_output(self, k: int, inputs: torch.Tensor) -> torch.Tensor:
        """Head k computed the plain way, one Linear after another from its unpadded weights: (B, n) to (B, C)."""
        h = self._plain_head(k, self.trunk(inputs))
        if self.prior_scale:
            h = h + self.prior_scale * (inputs @ self.prior_weight[k] + self.prior_bias[k, 0])
        return h


def _numpy(tensor: torch.Tensor) -> np.ndarray:
    return np.ascontiguousarray(tensor.detach().cpu().numpy().astype(np.float64))


class InferenceSnapshot:
    """A frozen NumPy copy of the network for deciding one state at a time.

    Deciding with NumPy instead of torch avoids torch's per-operation overhead at
    batch size 1 (about 0.3 ms for the 5 heads, against about 0.05 ms here), and a
    snapshot never changes while a background update trains the torch network, so
    swapping in a new snapshot is atomic. Each head runs on its own unpadded weights
    (at batch size 1 NumPy's stacked products cost more than they save: 66 against
    43 us for the RAM heads, measured here). Frames are encoded first (``stored_form``).
    """

    def __init__(self, net: EnsembleNetwork, frame_weights: tuple | None = None) -> None:
        """``frame_weights``: the fixed encoder's ``frame_weights()`` when the caller already holds
        them (an update never changes the encoder, so an update's snapshot reuses the previous
        one's instead of copying 2.6 MB again: a snapshot of the Enduro network took 1.46 ms, now
        0.76, which D-TAMER pays on every step); copied from ``net`` otherwise."""
        self._trunk = (_numpy(net.trunk[0].weight.T), _numpy(net.trunk[0].bias))
        self._heads = tuple(tuple((_numpy(w), _numpy(b)) for w, b in net.head_layers(k)) for k in range(net.n_heads))
        prior_weight, prior_bias = net.prior_matrix()
        self._prior_weight, self._prior_bias = _numpy(prior_weight), _numpy(prior_bias)
        if net.encoder is None:
            self.frame_weights = None
        else:
            self.frame_weights = net.encoder.frame_weights() if frame_weights is None else frame_weights
        self._mistake = tuple(
            (_numpy(m.weight.T), _numpy(m.bias)) for m in net.mistake_head if isinstance(m, nn.Linear)
        )
        self.prior_scale = net.prior_scale
        self._mistake_shared = net.mistake_input == "shared"

    def stored_form(self, observation: np.ndarray) -> np.ndarray:
        """What D stores of one observation: the observation itself, or for frames their fixed encoding.

        Torch work: call it inside ``torch_threads``.
        """
        return observation if self.frame_weights is None else encode_frame(observation, self.frame_weights)

    @staticmethod
    def _mlp(h: np.ndarray, layers) -> np.ndarray:
        last = len(layers) - 1
        for i, (weight, bias) in enumerate(layers):
            h = h @ weight + bias
            if i < last:
                h = np.tanh(h)
        return h

    def evaluate(self, inputs: np.ndarray) -> tuple[np.ndarray, float]:
        """(head outputs (K, C), mistake logit) for one encoded input (n,)."""
        x = np.asarray(inputs, dtype=np.float64).reshape(-1)
        features = np.tanh(x @ self._trunk[0] + self._trunk[1])
        heads = np.stack([self._mlp(features, layers) for layers in self._heads])
        if self.prior_scale:
            heads += self.prior_scale * (x @ self._prior_weight + self._prior_bias).reshape(heads.shape)
        return heads, float(self._mlp(features if self._mistake_shared else x, self._mistake)[0])
