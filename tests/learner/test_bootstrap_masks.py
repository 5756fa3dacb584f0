"""Bootstrap masks per head (Osband et al. 2016) and out-of-bag Eq. (6) targets for A(s) (Sect. 3.2.2)."""

import numpy as np
import pytest
import torch

from learner import Agent, Correction, SettingsError
from learner.conditions import ModelKind
from learner.dataset import DatasetView, FeedbackDataset, SampleSource, draw_mask, head_bags
from learner.errors import AgentStateError
from learner.labels import mistake_targets
from learner.persistence import STATE_KEYS
from learner.settings import make_settings
from learner.training import bootstrap_indices, mistake_candidates, policy_actions

MASKED = {"bootstrap_mask_probability": 0.5, "mistake_targets": "out_of_bag", "weight_decay": 0.0}


def _view(masks, source=None, size=None):
    masks = np.asarray(masks, dtype=bool)
    n = masks.shape[0] if size is None else size
    source = np.zeros(masks.shape[0], np.int8) if source is None else np.asarray(source, np.int8)
    zeros = np.zeros(masks.shape[0])
    return DatasetView(np.zeros((masks.shape[0], 1)), zeros.astype(np.int64), zeros.astype(np.int8), n, source, masks)


def test_a_mask_includes_each_head_with_its_probability():
    rng = np.random.default_rng(0)
    masks = np.array([draw_mask(rng, 5, 0.3) for _ in range(20_000)])
    assert masks.shape == (20_000, 5) and masks.dtype == bool
    np.testing.assert_allclose(masks.mean(axis=0), 0.3, atol=0.015)


def test_head_bags_are_the_triples_of_each_head_and_all_of_d_for_an_empty_bag():
    masks = np.array([[1, 0, 0], [0, 1, 0], [1, 1, 0], [1, 0, 0]], dtype=bool)
    bags = head_bags(masks, size=3)  # the 4th triple is past the snapshot
    assert [b.tolist() for b in bags] == [[0, 2], [1, 2], [0, 1, 2]]


def test_each_head_draws_its_batches_only_from_its_bag():
    rng = np.random.default_rng(1)
    masks = rng.random((50, 4)) < 0.5
    index = bootstrap_indices(_view(masks), rng, (7, 4, 16))
    assert index.shape == (7, 4, 16)
    for k in range(4):
        assert set(index[:, k].ravel()) <= set(np.flatnonzero(masks[:, k]))


def test_without_masks_the_batches_are_version_1s_draws():
    view = DatasetView(np.zeros((30, 1)), np.zeros(30, np.int64), np.ones(30, np.int8), 30)
    a = bootstrap_indices(view, np.random.default_rng(3), (2, 5, 8))
    b = np.random.default_rng(3).integers(0, 30, size=(2, 5, 8))
    np.testing.assert_array_equal(a, b)


def test_mistake_candidates_leave_out_passive_labels_and_triples_without_out_of_bag_heads():
    masks = [[1, 1], [1, 0], [0, 1], [0, 0], [1, 0]]
    source = [SampleSource.CORRECTION, SampleSource.PASSIVE, SampleSource.EVALUATION, SampleSource.CORRECTION, 0]
    view = _view(masks, source)
    assert mistake_candidates(view, out_of_bag=False, from_passive=True).tolist() == [0, 1, 2, 3, 4]
    assert mistake_candidates(view, out_of_bag=False, from_passive=False).tolist() == [0, 2, 3, 4]
    assert mistake_candidates(view, out_of_bag=True, from_passive=True).tolist() == [1, 2, 3, 4]
    assert mistake_candidates(view, out_of_bag=True, from_passive=False).tolist() == [2, 3, 4]


def test_out_of_bag_policy_actions_use_only_the_heads_that_did_not_train_on_the_triple():
    # heads 0 and 1 say action 0 with certainty, head 2 says action 1 (logits)
    outputs = torch.tensor([[[9.0, 0.0], [9.0, 0.0], [0.0, 9.0]]]).repeat(2, 1, 1)
    weights = torch.full((3,), 1 / 3)
    assert policy_actions(outputs, weights, ModelKind.POLICY).tolist() == [0, 0]
    out_of_bag = torch.tensor([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0]]) * weights  # triple 0: only head 2 left it out
    assert policy_actions(outputs, out_of_bag, ModelKind.POLICY).tolist() == [1, 0]


def _mistake_rates(settings: dict) -> tuple[float, float]:
    """(in-sample, out-of-bag) Eq. (6) target rates after an expressive agent fits 100 random labels in 8-D."""
    rng = np.random.default_rng(0)
    agent = Agent((8,), 2, "ICREATe V.1", seed=0, episode_update_steps=1500, weight_decay=0.0, **settings)
    try:
        for s in rng.uniform(-1, 1, (100, 8)).astype(np.float32):
            agent.step(s, [Correction(int(rng.random() < 0.5))])
        agent.end_episode()
        data = agent.dataset.view()
        n = data.size
        with torch.no_grad():
            outputs = agent._net.head_outputs(torch.as_tensor(data.observations[:n]).float())
        actions, h = data.actions[:n], data.h[:n]
        everyone = policy_actions(outputs, agent._weights, ModelKind.POLICY).numpy()
        in_sample = float(mistake_targets(actions, h, everyone).mean())
        if data.masks is None:
            return in_sample, float("nan")
        left_out = torch.from_numpy(~data.masks[:n]).float() * agent._weights
        out_of_bag = policy_actions(outputs, left_out, ModelKind.POLICY).numpy()
        has = ~data.masks[:n].all(axis=1)
        return in_sample, float(mistake_targets(actions[has], h[has], out_of_bag[has]).mean())
    finally:
        agent.close()


def test_out_of_bag_targets_see_the_errors_that_in_sample_targets_hide():
    """Labels are coin flips, so an honest mistake rate is about 0.5; version 1's in-sample targets say far less."""
    version_1, _ = _mistake_rates({})
    _, out_of_bag = _mistake_rates({"bootstrap_mask_probability": 0.5, "mistake_targets": "out_of_bag"})
    assert version_1 < 0.1, version_1  # measured 0.00
    assert out_of_bag > 0.3, out_of_bag  # measured 0.42


def test_out_of_bag_mistake_prediction_is_high_only_where_labels_contradict(contradicting_halves):
    agent = Agent((2,), 2, "ICREATe V.1", seed=0, **MASKED)
    contradictory, consistent = contradicting_halves(agent, seed=0)
    assert contradictory > 0.35, contradictory
    assert consistent < 0.2, consistent
    assert contradictory > 2 * consistent


@pytest.mark.parametrize("mistake_input", ["shared", "own"])
def test_a_masked_agent_saves_its_masks_and_decides_the_same_after_loading(mistake_input):
    agent = Agent((3,), 3, "ICREATe", seed=4, mistake_input=mistake_input, mistake_from_passive=False, **MASKED)
    rng = np.random.default_rng(4)
    for t in range(40):
        agent.step(rng.normal(size=3).astype(np.float32), [Correction(t % 3)], now=0.1 * t)
    agent.end_episode()
    loaded = Agent.from_bytes(agent.to_bytes())
    try:
        np.testing.assert_array_equal(loaded.dataset.view().masks[:40], agent.dataset.view().masks[:40])
        for _ in range(5):
            s = rng.normal(size=3).astype(np.float32)
            a, b = agent.predict(s), loaded.predict(s)
            assert a.policy_action == b.policy_action
            assert a.aleatoric_uncertainty == pytest.approx(b.aleatoric_uncertainty)
        # the next triples get the same masks: the mask stream was saved too
        for x in (agent, loaded):
            x.step(np.zeros(3, np.float32), [Correction(1)], now=10.0)
        np.testing.assert_array_equal(loaded.dataset.view().masks[40], agent.dataset.view().masks[40])
    finally:
        agent.close()
        loaded.close()


def test_an_agent_of_format_3_loads_without_masks():
    agent = Agent((2,), 2, "PL", seed=1)
    agent.step(np.zeros(2, np.float32), [Correction(1)])
    state = agent.state_dict()
    state["format_version"] = 3
    del state["mask_rng"]
    state["dataset"].pop("masks")
    loaded = Agent.from_state_dict(state)
    assert loaded.dataset.view().masks is None and len(loaded.dataset) == 1
    assert "mask_rng" in STATE_KEYS


def test_masks_in_d_must_match_the_settings():
    agent = Agent((2,), 2, "PL", seed=1)
    agent.step(np.zeros(2, np.float32), [Correction(1)])
    state = agent.state_dict()
    state["settings"]["bootstrap_mask_probability"] = 0.5
    with pytest.raises(AgentStateError, match="expected bootstrap masks in D exactly when the settings ask for them"):
        Agent.from_state_dict(state)


def test_masks_are_drawn_only_when_asked_for():
    assert FeedbackDataset((2,), np.float32).view().masks is None
    with pytest.raises(ValueError, match="expects no mask per triple"):
        FeedbackDataset((2,), np.float32).aggregate(np.zeros(2), 0, 1, SampleSource.CORRECTION, np.ones(3, bool))


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        ({"mistake_targets": "out_of_bag"}, "needs bootstrap masks that leave heads out"),
        ({"mistake_targets": "out_of_bag", "bootstrap_mask_probability": 1.0}, "needs bootstrap masks"),
        ({"bootstrap_mask_probability": 0.0}, "bootstrap_mask_probability"),
        ({"mistake_targets": "oob"}, "mistake_targets must be one of"),
        ({"mistake_input": "raw"}, "mistake_input must be one of"),
    ],
)
def test_bad_mask_settings_are_named(overrides, message):
    with pytest.raises(SettingsError, match=message):
        make_settings(**overrides)
