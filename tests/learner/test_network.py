"""The network of Fig. 2 and its NumPy inference snapshot."""

import numpy as np
import pytest
import torch

from learner.network import EnsembleNetwork, InferenceSnapshot
from learner.settings import default_architecture
from learner.training import as_input


@pytest.mark.parametrize("shape", [(4,), (128,), (4, 84, 84)])
def test_snapshot_matches_the_torch_forward_pass(shape):
    net = EnsembleNetwork(
        shape, 3, default_architecture(shape, 5), seed=0, head_bias_std=1.0, mistake_bias=-4.0, prior_scale=3.0
    )
    obs = np.random.default_rng(0).integers(0, 256, size=shape, dtype=np.uint8)
    x = as_input(obs[None])
    with torch.no_grad():
        heads, mistake = net(x)
    outputs, logit = InferenceSnapshot(net).evaluate(x)
    np.testing.assert_allclose(outputs, heads[0].numpy(), rtol=1e-4, atol=1e-4)
    assert logit == pytest.approx(float(mistake[0]), abs=1e-4)


def test_heads_have_different_widths_and_depths_and_a_shared_layer():
    net = EnsembleNetwork(
        (128,), 3, default_architecture((128,), 5), seed=0, head_bias_std=1.0, mistake_bias=-4.0, prior_scale=3.0
    )
    shapes = {tuple(m.out_features for m in head if isinstance(m, torch.nn.Linear)) for head in net.heads}
    assert len(shapes) == 5
    assert net.trunk[0].in_features == 128
    assert float(net.mistake_head[-1].bias.detach()) == -4.0
    assert all(not p.requires_grad for p in net.priors.parameters())


def test_mistake_head_training_leaves_the_policy_unchanged():
    net = EnsembleNetwork(
        (4,), 2, default_architecture((4,), 5), seed=0, head_bias_std=1.0, mistake_bias=-4.0, prior_scale=3.0
    )
    names = {id(p) for p in net.mistake_parameters}
    assert names.isdisjoint(id(p) for p in net.policy_parameters)
