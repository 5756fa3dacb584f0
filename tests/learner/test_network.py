"""The network of Fig. 2, its fused ensemble computation and its NumPy inference snapshot.

The fused computation (heads of one depth stacked and zero-padded, one batched
product per layer, every head on its own batch) is checked against the plain one:
each head's own unpadded Linear layers, one after another, on its own batch.
"""

import numpy as np
import pytest
import torch
from torch import nn

from learner.backprop import cross_entropy_gradient, squared_error_gradient
from learner.conditions import ModelKind
from learner.labels import binary_cross_entropy, categorical_cross_entropy, feedback_labels
from learner.network import EnsembleNetwork, InferenceSnapshot, fused_groups
from learner.optim import StackedAdam
from learner.settings import Architecture, default_architecture
from learner.training import as_input, ensemble_loss, mistake_step, policy_step

SHAPES = [(4,), (128,), (4, 84, 84)]


def _net(shape, n_actions=3, seed=0, prior_scale=3.0, architecture=None):
    return EnsembleNetwork(
        shape,
        n_actions,
        architecture or default_architecture(shape, 5),
        seed=seed,
        head_bias_std=1.0,
        mistake_bias=-4.0,
        prior_scale=prior_scale,
    )


def _observations(shape, n, seed=0):
    return np.random.default_rng(seed).integers(0, 256, size=(n, *shape), dtype=np.uint8)


def _inputs(net, shape, n, seed=0):
    return net.encode(as_input(_observations(shape, n, seed)))


def test_fused_groups_stack_consecutive_heads_of_one_depth_while_padding_stays_small():
    # CartPole's heads: (16,)+(64,) pad to 1.6x their own work, (32,16)+(64,32) to 1.4x; adding (128,64) would be 2.05x
    assert fused_groups(((16,), (64,), (32, 16), (64, 32), (128, 64)), 32, 2) == ((0, 1), (2, 3), (4,))
    assert fused_groups(((32,), (128,), (64, 32), (128, 64), (256, 64)), 128, 3) == ((0, 1), (2, 3, 4))
    assert fused_groups(((8,), (8, 8, 8), (8,)), 4, 2) == ((0,), (1,), (2,))  # depths differ: never stacked
    assert fused_groups(((8,), (8,), (8,)), 4, 2) == ((0, 1, 2),)  # equal heads: no padding at all


@pytest.mark.parametrize("shape", SHAPES)
def test_fused_forward_equals_each_head_computed_alone_on_its_own_batch(shape):
    net = _net(shape)
    inputs = _inputs(net, shape, 5 * 7).view(5, 7, -1)  # head k gets rows 7k..7k+6
    with torch.no_grad():
        fused, _ = net.policy_forward(inputs)
        for k in range(5):
            torch.testing.assert_close(fused[k], net.reference_head_output(k, inputs[k]), rtol=1e-5, atol=1e-5)


def test_the_same_batch_path_equals_the_per_head_reference():
    net = _net((128,))
    inputs = _inputs(net, (128,), 9)
    with torch.no_grad():
        outputs = net.head_outputs(inputs)  # (B, K, C)
        for k in range(5):
            torch.testing.assert_close(outputs[:, k], net.reference_head_output(k, inputs), rtol=1e-5, atol=1e-5)


@pytest.mark.parametrize("model", [ModelKind.POLICY, ModelKind.HUMAN_REWARD])
@pytest.mark.parametrize("shape", [(4,), (128,)])
def test_hand_written_gradients_equal_autograd_of_the_per_head_losses(model, shape):
    """policy_forward / policy_backward against autograd on each head computed alone (Eq. 2, or Deep TAMER's MSE)."""
    net = _net(shape, n_actions=3)
    rng = np.random.default_rng(1)
    inputs = _inputs(net, shape, 5 * 11, seed=1).view(5, 11, -1)
    actions = rng.integers(0, 3, size=(5, 11))
    h = rng.choice([-1, 1], size=(5, 11))
    if model is ModelKind.POLICY:
        targets = torch.from_numpy(feedback_labels(actions.ravel(), h.ravel(), 3)).view(5, 11, 3)
    else:
        targets = torch.from_numpy(h.astype(np.float32))
    actions_t = torch.from_numpy(actions)

    with torch.no_grad():
        outputs, cache = net.policy_forward(inputs)
        d_outputs = (
            cross_entropy_gradient(outputs, targets)
            if model is ModelKind.POLICY
            else squared_error_gradient(outputs, actions_t, targets)
        )
        fused_grads = net.policy_backward(cache, d_outputs)

    reference = 0.0
    for k in range(5):
        output = net.reference_head_output(k, inputs[k])
        if model is ModelKind.POLICY:
            reference = reference + categorical_cross_entropy(output.log_softmax(-1), targets[k])
        else:
            chosen = output.gather(1, actions_t[k][:, None]).squeeze(1)
            reference = reference + nn.functional.mse_loss(chosen, targets[k])
    reference_grads = torch.autograd.grad(reference, net.policy_parameters)

    torch.testing.assert_close(
        ensemble_loss(outputs, actions_t, targets, model), reference.detach(), rtol=1e-5, atol=1e-6
    )
    assert len(fused_grads) == len(net.policy_parameters)
    for a, b in zip(fused_grads, reference_grads, strict=True):
        torch.testing.assert_close(a, b, rtol=1e-4, atol=1e-6)


def test_the_mistake_step_follows_the_gradient_of_eq_7():
    net = _net((4,), n_actions=2)
    features = torch.tanh(torch.randn(16, net.trunk[0].out_features, generator=torch.Generator().manual_seed(0)))
    targets = torch.tensor([0.0, 1.0] * 8)
    logits = net.mistake_logit(features)
    expected = torch.autograd.grad(binary_cross_entropy(logits, targets), net.mistake_parameters)
    recorded = []

    class Recorder:
        def step(self, grads):
            recorded.extend(grads)

    mistake_step(net, Recorder(), features, targets)
    for a, b in zip(recorded, expected, strict=True):
        torch.testing.assert_close(a, b, rtol=1e-5, atol=1e-7)


def _plain_heads(net):
    """Each head as its own nn.Sequential of Linear/Tanh layers, with the fused network's weights."""
    trunk = nn.Linear(net.in_features, net.trunk[0].out_features)
    trunk.load_state_dict(net.trunk[0].state_dict())
    heads = []
    for k in range(net.n_heads):
        modules = []
        layers = net.head_layers(k)
        for i, (weight, bias) in enumerate(layers):
            linear = nn.Linear(*weight.shape)
            with torch.no_grad():
                linear.weight.copy_(weight.T)
                linear.bias.copy_(bias)
            modules.append(linear)
            if i < len(layers) - 1:
                modules.append(nn.Tanh())
        heads.append(nn.Sequential(*modules))
    return trunk, heads


def test_training_the_fused_ensemble_equals_training_a_plain_loop_of_heads():
    """20 steps of the agent's fused training (hand-written gradients, functional fused Adam) against
    torch.optim.Adam with autograd on a plain loop of heads, same per-head batches: the same weights,
    and the padding stays exactly zero."""
    net = _net((4,), n_actions=2, prior_scale=0.0)
    trunk, heads = _plain_heads(net)
    fused_opt = StackedAdam(net.policy_parameters, lr=1e-2, weight_decay=1e-2)
    plain_opt = torch.optim.Adam(
        [*trunk.parameters(), *(p for h in heads for p in h.parameters())], lr=1e-2, weight_decay=1e-2
    )
    rng = np.random.default_rng(2)
    data = torch.from_numpy(rng.normal(size=(200, 4)).astype(np.float32))
    labels_all = torch.from_numpy(feedback_labels(rng.integers(0, 2, 200), rng.choice([-1, 1], 200), 2))
    for _ in range(20):
        index = torch.from_numpy(rng.integers(0, 200, size=(5, 16)))
        inputs, labels = data[index], labels_all[index]
        policy_step(net, fused_opt, inputs, None, labels, ModelKind.POLICY)
        plain = sum(
            categorical_cross_entropy(heads[k](torch.tanh(trunk(inputs[k]))).log_softmax(-1), labels[k])
            for k in range(5)
        )
        plain_opt.zero_grad()
        plain.backward()
        plain_opt.step()
    # float32 sums run in a CPU-dependent order (seen: exact to 1e-5 on one machine, 4e-5 apart on another);
    # Adam's normalised steps carry such 1e-7 gradient differences into the weights, which move by ~0.2 here
    tolerance = {"rtol": 1e-4, "atol": 1e-4}
    torch.testing.assert_close(net.trunk[0].weight, trunk.weight, **tolerance)
    for k in range(5):
        linears = [m for m in heads[k] if isinstance(m, nn.Linear)]
        for (weight, bias), linear in zip(net.head_layers(k), linears, strict=True):
            torch.testing.assert_close(weight, linear.weight.T, **tolerance)
            torch.testing.assert_close(bias, linear.bias, **tolerance)
    for group in net.head_groups:  # every padded entry is still exactly zero
        for i, weight in enumerate(group.weights):
            for g, widths in enumerate(group.widths):
                assert not weight[g, widths[i] :, :].any() and not weight[g, :, widths[i + 1] :].any()
                assert not group.biases[i][g, 0, widths[i + 1] :].any()


@pytest.mark.parametrize("shape", SHAPES)
def test_snapshot_matches_the_torch_forward_pass(shape):
    net = _net(shape)
    inputs = _inputs(net, shape, 1)
    with torch.no_grad():
        heads, mistake = net(inputs)
    outputs, logit = InferenceSnapshot(net).evaluate(inputs[0].numpy())
    np.testing.assert_allclose(outputs, heads[0].numpy(), rtol=1e-4, atol=1e-4)
    assert logit == pytest.approx(float(mistake[0]), abs=1e-4)


def test_heads_have_different_widths_and_depths_and_a_shared_layer():
    net = _net((128,))
    shapes = {tuple(w.shape[1] for w, _ in net.head_layers(k)) for k in range(5)}
    assert len(shapes) == 5
    assert {len(s) for s in shapes} == {2, 3}
    assert net.trunk[0].in_features == 128
    assert float(net.mistake_head[-1].bias.detach()) == -4.0
    assert not net.prior_weight.requires_grad and "prior_weight" not in dict(net.named_parameters())


def test_heads_start_from_their_own_random_streams_and_disagree():
    net = _net((4,), n_actions=2)
    first_layers = [net.head_layers(k)[0][0] for k in (0, 2)]  # two depth-1 heads, widths 16 and 64
    assert not torch.allclose(first_layers[0], first_layers[1][:, :16])
    assert not torch.equal(net.head_layers(0)[-1][1], net.head_layers(2)[-1][1])


def test_mistake_head_training_leaves_the_policy_unchanged():
    net = _net((4,), n_actions=2)
    names = {id(p) for p in net.mistake_parameters}
    assert names.isdisjoint(id(p) for p in net.policy_parameters)


def test_the_frame_encoder_is_fixed_and_standardised():
    net = _net((4, 84, 84))
    assert not any(p.requires_grad for p in net.encoder.parameters())
    assert all(not any(p is q for q in net.policy_parameters) for p in net.encoder.parameters())
    encoded = _inputs(net, (4, 84, 84), 6)
    assert encoded.shape == (6, 256)
    torch.testing.assert_close(encoded.mean(-1), torch.zeros(6), atol=1e-5, rtol=0)
    torch.testing.assert_close(encoded.std(-1), torch.ones(6), atol=1e-4, rtol=0)
    assert encoded.std(0).mean() > 0.1  # different frames, different encodings


def test_a_convolutional_architecture_needs_frames():
    with pytest.raises(ValueError, match=r"needs frames \(C, H, W\), got shape \(128,\)"):
        _net((128,), architecture=Architecture(8, ((4,),), (4,), convolutional=True))


def test_the_numpy_frame_encoding_equals_the_torch_encoder():
    from learner.network import encode_frame

    net = _net((4, 84, 84))
    frames = _observations((4, 84, 84), 3, seed=4)
    weights = net.encoder.frame_weights()
    expected = _inputs(net, (4, 84, 84), 3, seed=4).numpy()
    for frame, row in zip(frames, expected, strict=True):
        encoded = encode_frame(frame, weights)
        assert encoded.dtype == np.float32 and encoded.shape == (256,)
        np.testing.assert_allclose(encoded, row, rtol=1e-4, atol=1e-4)
