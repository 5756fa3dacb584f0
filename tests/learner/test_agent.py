"""The agent's pass of Algorithm 3, known answers on tiny problems."""

import io
import pickle
import time
import warnings

import numpy as np
import pytest
import torch

from learner import (
    CONDITIONS,
    HOLD_OFF,
    HOLD_ON,
    PUNISHMENT,
    REWARD,
    UNSURE,
    Agent,
    AgentStateError,
    Architecture,
    ConditionError,
    Correction,
    Evaluation,
    FeedbackError,
    LearnerSettings,
    ObservationError,
    ResponseTimeModel,
    SettingsError,
)
from learner.dataset import SampleSource
from learner.network import InferenceSnapshot

FAST = {"episode_update_steps": 60}


def _states(n, dim=4, seed=0):
    return np.random.default_rng(seed).normal(size=(n, dim)).astype(np.float32)


@pytest.mark.parametrize(("shape", "dtype"), [((4,), np.float32), ((128,), np.uint8), ((4, 84, 84), np.uint8)])
def test_heads_disagree_before_any_data(shape, dtype):
    agent = Agent(shape, 3, "ICREATe", seed=1)
    rng = np.random.default_rng(0)
    for _ in range(5):
        obs = (
            rng.integers(0, 256, size=shape).astype(dtype)
            if dtype == np.uint8
            else rng.normal(size=shape).astype(dtype)
        )
        prediction = agent.predict(obs)
        assert prediction.epistemic_uncertainty > agent.thresholds.epistemic
        assert prediction.query.epistemic
        assert prediction.aleatoric_uncertainty < 0.05  # mistake head starts near sigmoid(-4)


def test_epistemic_uncertainty_low_on_trained_states_high_far_away():
    agent = Agent((4,), 2, "HG-DAgger", seed=0, episode_update_steps=400)
    trained = _states(20, seed=1) * 0.5

    def expert(s):
        return int(s[2] + 0.5 * s[3] > 0)

    for s in trained:
        agent.step(s, Correction(expert(s)))
    agent.end_episode()
    assert all(agent.predict(s).policy_action == expert(s) for s in trained)
    near = np.array([agent.predict(s).epistemic_uncertainty for s in trained])
    directions = _states(50, seed=2)
    far_states = 10.0 * directions / np.linalg.norm(directions, axis=1, keepdims=True)
    far = np.array([agent.predict(s).epistemic_uncertainty for s in far_states])
    threshold = agent.thresholds.epistemic
    assert np.median(near) < threshold / 2
    assert np.median(far) > 2 * threshold
    assert (far > threshold).mean() > 0.6 > (near > threshold).mean()


def test_aleatoric_uncertainty_higher_on_contradicted_state():
    agent = Agent((4,), 2, "AQ", seed=0, episode_update_steps=300)
    ambiguous, clear = np.full(4, 0.5, np.float32), np.full(4, -0.5, np.float32)
    for _ in range(3):
        for i in range(20):
            agent.step(ambiguous, Correction(i % 2))
            agent.step(clear, Correction(1))
        agent.end_episode()
    a_ambiguous = agent.predict(ambiguous).aleatoric_uncertainty
    a_clear = agent.predict(clear).aleatoric_uncertainty
    assert a_ambiguous > 0.3
    assert a_clear < 0.1
    assert agent.predict(ambiguous).query.aleatoric


def test_correction_overrides_the_executed_action_and_is_aggregated():
    agent = Agent((4,), 3, "ICREATe", seed=0)
    obs = _states(1)[0]
    policy = agent.predict(obs).policy_action
    correction = (policy + 1) % 3
    result = agent.step(obs, Correction(correction), now=0.0)
    assert result.corrected and result.action == correction and result.policy_action == policy
    view = agent.dataset.view()
    assert view.size == 1 and view.actions[0] == correction and view.h[0] == 1
    np.testing.assert_array_equal(view.observations[0], obs)


def test_evaluation_is_credited_to_the_previous_step():
    agent = Agent((4,), 3, "ICREATe V.1", seed=0)
    s0, s1 = _states(2)
    first = agent.step(s0, PUNISHMENT, now=0.0)
    assert first.evaluation == -1 and not first.evaluation_credited  # nothing before the first step
    agent.step(s1, REWARD, now=0.1)
    view = agent.dataset.view()
    assert view.size == 1
    np.testing.assert_array_equal(view.observations[0], s0)
    assert view.actions[0] == first.action and view.h[0] == 1
    assert agent.dataset.count(SampleSource.EVALUATION) == 1


def test_evaluation_of_a_corrected_step_credits_the_executed_action():
    agent = Agent((4,), 3, "ICREATe V.1", seed=0)
    s0, s1 = _states(2)
    agent.step(s0, Correction(2), now=0.0)
    agent.step(s1, PUNISHMENT, now=0.1)
    view = agent.dataset.view()
    assert view.actions[:2].tolist() == [2, 2] and view.h[:2].tolist() == [1, -1]


def test_learning_from_punishments_alone_finds_the_right_action():
    agent = Agent((4,), 4, "ICREATe V.2", seed=3, step_update_steps=5)
    state, right = np.zeros(4, np.float32), 2
    previous = None
    for _ in range(300):
        feedback = PUNISHMENT if previous is not None and previous != right else None
        previous = agent.step(state, feedback).action
    assert agent.predict(state).policy_action == right
    assert agent.dataset.count(SampleSource.EVALUATION) > 0
    assert (agent.dataset.view().h[: agent.dataset_size] == -1).all()


def test_passive_rewarding_rewards_the_exact_steps_after_the_grace_period():
    agent = Agent((4,), 2, "EAQPR", seed=0, epistemic_threshold=0.0)  # every state queries
    obs = np.zeros(4, np.float32)
    rewarded = []
    for i in range(20):
        result = agent.step(obs, None, now=i * 0.1)
        assert result.query
        if result.passive_reward:
            rewarded.append(i)
    # silence starts at t = 0; t_g = 1.328 s, so steps at 1.4 s, 1.5 s, ... are rewarded
    assert rewarded == list(range(14, 20))
    view = agent.dataset.view()
    assert agent.dataset.count(SampleSource.PASSIVE) == 6 and (view.h[:6] == 1).all()


@pytest.mark.parametrize("interruption", [REWARD, Correction(0), UNSURE, HOLD_ON])
def test_passive_timer_restarts_on_feedback_hold_and_unsure(interruption):
    agent = Agent((4,), 2, "EAQPR", seed=0, epistemic_threshold=0.0)
    obs = np.zeros(4, np.float32)
    rewarded = []
    for i in range(40):
        feedback = interruption if i == 16 else (HOLD_OFF if i == 17 else None)
        if agent.step(obs, feedback, now=i * 0.1).passive_reward:
            rewarded.append(i)
    # rewarded 14, 15; interrupted at 16; silence restarts at 17 -> rewarded from 17 + 14 = 31
    assert rewarded == [14, 15, *range(31, 40)]


def test_hold_suspends_passive_rewarding_until_released():
    agent = Agent((4,), 2, "EAQPR", seed=0, epistemic_threshold=0.0)
    obs = np.zeros(4, np.float32)
    results = [agent.step(obs, HOLD_ON if i == 0 else None, now=i * 0.1) for i in range(30)]
    assert all(r.on_hold for r in results) and not any(r.passive_reward for r in results)


def test_no_passive_rewarding_without_the_feature_or_without_queries():
    obs = np.zeros(4, np.float32)
    for condition in ("EAQ", "PL"):
        agent = Agent((4,), 2, condition, seed=0, epistemic_threshold=0.0)
        assert not any(agent.step(obs, None, now=i * 0.1).passive_reward for i in range(40))
        assert agent.dataset_size == 0


def test_no_queries_in_passive_learning():
    agent = Agent((4,), 2, "PL", seed=0, epistemic_threshold=0.0, aleatoric_threshold=0.0)
    assert not any(agent.step(s).query for s in _states(10))


def test_per_step_updates_only_when_not_episodic():
    s = _states(3)
    per_step = Agent((4,), 2, "ICREATe V.2", seed=0)
    episodic = Agent((4,), 2, "ICREATe V.1", seed=0)
    assert [per_step.step(x, Correction(1)).updated for x in s] == [True, True, True]
    assert [episodic.step(x, Correction(1)).updated for x in s] == [False, False, False]
    assert episodic.end_episode().update_started


def test_same_seed_same_run_and_other_seed_other_run():
    def run(seed):
        agent = Agent((4,), 3, "ICREATe", seed=seed, **FAST)
        out = []
        for episode in range(3):
            for i, s in enumerate(_states(15, seed=episode)):
                r = agent.step(
                    s,
                    Correction(i % 3) if i % 4 == 0 else (PUNISHMENT if i % 5 == 0 else None),
                    now=episode * 10 + i * 0.2,
                )
                out.append((r.action, r.probabilities.copy(), r.epistemic_uncertainty, r.aleatoric_uncertainty))
            agent.end_episode()
        return out

    first, second, other = run(7), run(7), run(8)
    for a, b in zip(first, second, strict=True):
        assert a[0] == b[0] and np.array_equal(a[1], b[1]) and a[2:] == b[2:]
    assert any(not np.array_equal(a[1], c[1]) for a, c in zip(first, other, strict=True))


def _same_result(a, b) -> bool:
    fields = a.__dataclass_fields__
    return all(
        np.array_equal(getattr(a, f), getattr(b, f)) if f == "probabilities" else getattr(a, f) == getattr(b, f)
        for f in fields
    )


def test_save_and_load_give_identical_decisions():
    agent = Agent((4,), 3, "ICREATe", seed=2, **FAST)
    states = _states(30, seed=5)
    for i, s in enumerate(states[:20]):
        agent.step(s, Correction(i % 3) if i % 2 else REWARD, now=i * 0.1)
    agent.end_episode()
    agent.step(states[20], HOLD_ON, now=5.0)
    clone = Agent.from_bytes(agent.to_bytes())
    assert clone.dataset_size == agent.dataset_size and clone.episode == agent.episode
    for i, s in enumerate(states[21:]):
        feedback = Correction(i % 3) if i % 3 == 0 else None
        a, b = agent.step(s, feedback, now=6 + i * 0.1), clone.step(s, feedback, now=6 + i * 0.1)
        assert _same_result(a, b)
    agent.end_episode()
    clone.end_episode()
    for s in states:
        assert np.array_equal(agent.predict(s).head_outputs, clone.predict(s).head_outputs)


def test_background_update_matches_the_synchronous_one():
    sync, background = (Agent((4,), 2, "ICREATe", seed=4, **FAST) for _ in range(2))
    states = _states(20, seed=9)
    for agent in (sync, background):
        for i, s in enumerate(states):
            agent.step(s, Correction(i % 2))
    before = background.predict(states[0]).head_outputs
    sync.end_episode()
    background.end_episode(background=True)
    # step keeps working while the update trains on its copy
    background.step(states[1], None, now=1.0)
    background.wait()
    after = background.predict(states[0]).head_outputs
    assert not np.array_equal(before, after)
    np.testing.assert_allclose(after, sync.predict(states[0]).head_outputs, rtol=1e-5, atol=1e-6)
    background.close()


def test_target_query_rate_recomputes_thresholds():
    agent = Agent((4,), 2, "EAQ", seed=0, target_query_rate=0.2, **FAST)
    states = _states(200, seed=3)
    values = [agent.step(s).epistemic_uncertainty for s in states]
    agent.end_episode()
    assert agent.thresholds.epistemic == pytest.approx(np.quantile(values, 0.8))


def test_ceiling_ignores_punishments_and_hg_dagger_ignores_evaluations():
    s0, s1, s2 = _states(3)
    ceiling = Agent((4,), 2, "CEILing", seed=0)
    ceiling.step(s0)
    ceiling.step(s1, PUNISHMENT)
    ceiling.step(s2, REWARD)
    assert ceiling.dataset_size == 1 and ceiling.dataset.view().h[0] == 1
    hg = Agent((4,), 2, "HG-DAgger", seed=0)
    hg.step(s0)
    hg.step(s1, REWARD)
    hg.step(s2, Correction(0))
    assert hg.dataset_size == 1 and hg.dataset.count(SampleSource.CORRECTION) == 1


def test_deep_tamer_learns_the_rewarded_action():
    agent = Agent((4,), 3, "D-TAMER", seed=0, step_update_steps=3)
    state = np.zeros(4, np.float32)
    previous = None
    for _ in range(200):
        feedback = None if previous is None else (REWARD if previous == 1 else PUNISHMENT)
        previous = agent.step(state, feedback).action
    prediction = agent.predict(state)
    assert prediction.policy_action == 1
    assert prediction.head_outputs[:, 1].mean() > 0.5  # H(s, 1) regressed towards +1


def test_end_episode_summary_counts():
    agent = Agent((4,), 2, "EAQPR", seed=0, epistemic_threshold=0.0, **FAST)
    obs = np.zeros(4, np.float32)
    feedback = {1: Correction(0), 2: REWARD, 3: PUNISHMENT, 4: PUNISHMENT}
    for i in range(25):
        agent.step(obs, feedback.get(i), now=i * 0.1)
    counts = agent.end_episode().counts
    assert (counts.length, counts.corrections, counts.rewards, counts.punishments) == (25, 1, 1, 2)
    # silence from step 5 (0.5 s): rewarded from 0.5 + 1.328 -> step 19 (1.9 s) to 24
    assert counts.passive_rewards == 6
    assert counts.queries_total == counts.queries_epistemic == 25
    assert counts.uncertain_ratio_epistemic == 1.0
    assert agent.episode == 1 and agent.t == 0


def test_bad_arguments_raise_clear_errors():
    agent = Agent((4,), 2, "ICREATe", seed=0)
    with pytest.raises(ObservationError, match=r"shape \(4,\), got shape \(3,\)"):
        agent.step(np.zeros(3))
    with pytest.raises(ObservationError, match="finite"):
        agent.step(np.array([0, np.nan, 0, 0]))
    with pytest.raises(ConditionError, match="unknown condition 'ICREATE'.*ICREATe"):
        Agent((4,), 2, "ICREATE")
    with pytest.raises(FeedbackError, match=r"\+1 \(reward\) or -1"):
        Evaluation(0)
    with pytest.raises(FeedbackError, match=r"action in 0\.\.1, got 2"):
        agent.step(np.zeros(4), Correction(2))
    with pytest.raises(FeedbackError, match="Correction, Evaluation"):
        agent.step(np.zeros(4), ["left"])
    with pytest.raises(SettingsError, match="unknown learner settings"):
        Agent((4,), 2, "ICREATe", learnin_rate=0.1)
    with pytest.raises(SettingsError, match="n_actions"):
        Agent((4,), 1, "ICREATe")
    agent.step(np.zeros(4), now=2.0)
    with pytest.raises(SettingsError, match="must not decrease"):
        agent.step(np.zeros(4), now=1.0)


def test_every_table_method_is_a_preset():
    expected = {
        "PL",
        "EQ",
        "AQ",
        "EAQ",
        "EAQPR",
        "ICREATe",
        "ICREATe V.1",
        "ICREATe V.2",
        "HG-DAgger",
        "HG-DAgger V.1",
        "D-TAMER",
        "D-TAMER V.1",
        "D-TAMER V.2",
        "D-TAMER V.3",
        "D-TAMER V.4",
        "D-TAMER V.5",
        "CEILing",
    }
    assert set(CONDITIONS) == expected
    icreate = CONDITIONS["ICREATe"]
    assert (icreate.aleatoric_queries, icreate.epistemic_queries, icreate.episodic_update, icreate.passive_reward) == (
        True,
        True,
        True,
        True,
    )
    assert CONDITIONS["EAQPR"] == type(icreate)(**{**icreate.__dict__, "name": "EAQPR"})


def test_step_reuses_the_prediction_of_the_same_state(monkeypatch):
    agent = Agent((4,), 2, "EAQ", seed=0)
    s0, s1 = _states(2)
    calls = []
    original = agent._evaluate
    monkeypatch.setattr(agent, "_evaluate", lambda obs: calls.append(1) or original(obs))
    prediction = agent.predict(s0)
    result = agent.step(s0.copy())
    assert len(calls) == 1 and result.policy_action == prediction.policy_action
    agent.predict(s0)
    agent.step(s1)  # another state: evaluated again
    assert len(calls) == 3


@pytest.mark.parametrize("background", [False, True])
def test_updates_run_on_the_agents_own_thread_count_and_restore_the_callers(monkeypatch, background):
    import torch

    import learner.training as training_module

    seen = []
    real_update = training_module.policy_update

    def recording_update(*args, **kwargs):
        seen.append(torch.get_num_threads())
        return real_update(*args, **kwargs)

    monkeypatch.setattr(training_module, "policy_update", recording_update)
    caller_threads = torch.get_num_threads()
    wanted = 2 if caller_threads == 1 else 1
    try:
        torch.set_num_threads(3)
        agent = Agent((4,), 2, "HG-DAgger", seed=0, episode_update_steps=5, torch_threads=wanted)
        agent.step(_states(1)[0], Correction(1))
        agent.end_episode(background=background)
        agent.wait()
        assert seen == [wanted]
        assert torch.get_num_threads() == 3  # the caller's setting, unchanged
        agent.close()
    finally:
        torch.set_num_threads(caller_threads)


def test_torch_threads_must_be_a_positive_int():
    with pytest.raises(SettingsError, match="torch_threads must be a positive int, got 0"):
        Agent((4,), 2, "PL", torch_threads=0)


def test_an_agent_saved_by_the_per_head_format_gets_a_clear_error():
    state = Agent((4,), 2, "PL").state_dict() | {"format_version": 1}
    with pytest.raises(SettingsError, match="expected an agent state of format 3 or 4, got 1 .saved by an earlier version"):
        Agent.from_state_dict(state)


def test_frames_are_stored_in_d_as_their_fixed_encoding():
    agent = Agent((4, 84, 84), 3, "HG-DAgger", seed=0, episode_update_steps=5)
    rng = np.random.default_rng(0)
    frames = rng.integers(0, 256, size=(3, 4, 84, 84), dtype=np.uint8)
    for frame in frames:
        agent.step(frame, Correction(2))
    view = agent.dataset.view()
    assert view.observations.shape[1:] == (256,) and view.observations.dtype == np.float32
    agent.end_episode()
    assert agent.predict(frames[0]).policy_action == 2


def test_an_update_keeps_the_fixed_frame_encoding_and_reuses_its_weights():
    agent = Agent((4, 84, 84), 3, "HG-DAgger", seed=0, episode_update_steps=5)
    frames = np.random.default_rng(2).integers(0, 256, size=(3, 4, 84, 84), dtype=np.uint8)
    before = agent._snapshot
    encoded_before = before.stored_form(frames[0])
    for frame in frames:
        agent.step(frame, Correction(1))
    agent.end_episode()
    after = agent._snapshot
    assert after is not before and after.frame_weights is before.frame_weights
    fresh = InferenceSnapshot(agent._net)  # weights copied from the encoder again
    assert np.array_equal(after.stored_form(frames[0]), encoded_before)
    assert np.array_equal(fresh.stored_form(frames[0]), encoded_before)
    assert np.array_equal(after.evaluate(encoded_before)[0], fresh.evaluate(encoded_before)[0])


def test_a_frame_agent_saved_and_loaded_decides_and_stores_as_before():
    agent = Agent((4, 84, 84), 3, "HG-DAgger", seed=0, episode_update_steps=5)
    frames = np.random.default_rng(1).integers(0, 256, size=(3, 4, 84, 84), dtype=np.uint8)
    for frame in frames:
        agent.step(frame, Correction(1))
    agent.end_episode()
    clone = Agent.from_bytes(agent.to_bytes())
    for frame in frames:
        assert np.array_equal(agent.predict(frame).head_outputs, clone.predict(frame).head_outputs)
    agent.step(frames[0], Correction(2))
    clone.step(frames[0], Correction(2))
    assert np.array_equal(agent.dataset.view().observations[3], clone.dataset.view().observations[3])


PLAIN_TYPES = (dict, list, tuple, str, int, float, bool, type(None), torch.Tensor)


def _plain_paths(value, path="state"):
    """The paths of every value in ``value`` that is not plain data (empty when it all is)."""
    if isinstance(value, dict):
        return [p for k, v in value.items() for p in _plain_paths(v, f"{path}[{k!r}]")]
    if isinstance(value, list | tuple):
        return [p for i, v in enumerate(value) for p in _plain_paths(v, f"{path}[{i}]")]
    return [] if type(value) in PLAIN_TYPES else [f"{path}: {type(value).__name__}"]


def test_a_saved_agent_is_plain_data_and_round_trips_exactly():
    settings = {
        "episode_update_steps": 5,
        "target_query_rate": 0.2,  # thresholds recomputed by np.quantile: numpy floats
        "head_weights": tuple(np.array([1.0, 2.0, 1.0, 1.0, 3.0])),  # numpy floats
        "response_time": ResponseTimeModel(3.0, 0.2),
        "architecture": Architecture(16, ((8,), (8,), (8, 4), (16,), (4,)), (8,)),
    }
    agent = Agent((128,), 3, "EAQPR", seed=5, **settings)
    rng = np.random.default_rng(0)
    ram = rng.integers(0, 256, size=(12, 128), dtype=np.uint8)
    for i, obs in enumerate(ram[:8]):
        agent.step(obs, Correction(i % 3) if i % 2 else None, now=0.5 * i)
    agent.end_episode()
    agent.step(ram[8], REWARD, now=9.0)
    state = agent.state_dict()
    assert _plain_paths(state) == []
    clone = Agent.from_bytes(agent.to_bytes())
    assert clone.settings == agent.settings and clone.condition == agent.condition
    assert clone._rng.bit_generator.state == agent._rng.bit_generator.state
    assert clone.thresholds == agent.thresholds and clone._previous[1] == agent._previous[1]
    for mine, theirs in ((agent.dataset.view(), clone.dataset.view()),):
        assert theirs.observations.dtype == mine.observations.dtype == np.uint8
        assert np.array_equal(theirs.observations[: mine.size], mine.observations[: mine.size])
        assert np.array_equal(theirs.h[: mine.size], mine.h[: mine.size]) and theirs.h.dtype == np.int8
    assert clone._previous[0].dtype == agent._previous[0].dtype and np.array_equal(
        clone._previous[0], agent._previous[0]
    )
    for i, obs in enumerate(ram[9:]):
        a, b = agent.step(obs, Correction(1), now=10 + i), clone.step(obs, Correction(1), now=10 + i)
        assert _same_result(a, b)
    assert agent.end_episode().thresholds == clone.end_episode().thresholds


class _CreatesAFile:
    """A pickle payload that would create a file when unpickled."""

    def __init__(self, path):
        self.path = str(path)

    def __reduce__(self):
        return (open, (self.path, "w"))


@pytest.mark.parametrize("packing", ["torch", "pickle protocol 2", "pickle default protocol"])
def test_a_pickle_with_code_is_refused_and_does_not_run(tmp_path, packing):
    target = tmp_path / "created-by-the-pickle"
    payload = {"format_version": 3, "settings": _CreatesAFile(target)}
    if packing == "torch":
        buffer = io.BytesIO()
        torch.save(payload, buffer)
        data = buffer.getvalue()
    else:
        data = pickle.dumps(payload, protocol=2 if packing.endswith("2") else None)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # torch notes a pickle protocol other than its own
        with pytest.raises(AgentStateError, match="refused to load an agent: expected .*nothing in (it|them) was run"):
            Agent.from_bytes(data)
    assert not target.exists()


def test_an_agent_of_the_pickled_format_2_gets_a_clear_error():
    old = {
        "format_version": 2,
        "settings": LearnerSettings(),
        "dataset": {"observations": np.zeros((2, 4), np.float32)},
    }
    buffer = io.BytesIO()
    torch.save(old, buffer)
    with pytest.raises(AgentStateError, match="expected an agent state of format 3 or 4 .plain data., got one that pickles"):
        Agent.from_bytes(buffer.getvalue())
    in_memory = Agent((4,), 2, "PL").state_dict() | {"format_version": 2}
    with pytest.raises(SettingsError, match="format 3 or 4, got 2 .saved by an earlier version, which pickled"):
        Agent.from_state_dict(in_memory)


def test_a_state_with_parts_missing_names_them():
    state = Agent((4,), 2, "PL").state_dict()
    del state["rng"], state["counts"]
    with pytest.raises(AgentStateError, match=r"expected the parts \['rng', 'counts'\], missing"):
        Agent.from_state_dict(state)
    with pytest.raises(AgentStateError, match="expected bytes from Agent.to_bytes"):
        Agent.from_bytes(b"")


def test_a_cancelled_background_update_stops_at_once_and_the_weights_stay():
    agent = Agent((4,), 2, "ICREATe", seed=4, episode_update_steps=1_000_000)  # hours of training
    states = _states(20, seed=9)
    for i, s in enumerate(states):
        agent.step(s, Correction(i % 2))
    before = agent.predict(states[0]).head_outputs
    agent.end_episode(background=True)
    assert not agent.wait(timeout=0.05) and agent.update_pending
    start = time.monotonic()
    agent.cancel_update()
    agent.close()
    assert time.monotonic() - start < 10.0  # hours of work abandoned; 10 s, not 1: a loaded CI machine once took 2.7 s
    assert not agent.update_pending and agent.last_update is None
    np.testing.assert_array_equal(agent.predict(states[0]).head_outputs, before)
    assert agent.step(states[1], None, now=1.0).action in (0, 1)  # it still decides, with the weights it had


EPISODE_PARTS = ("episode", "t", "total_steps", "previous", "on_hold", "timer", "last_now", "counts")
"""What an update within an episode leaves as it was (parts of ``Agent.state_dict``)."""


def _taught(condition="EAQPR", seed=4, **settings):
    """An agent in the middle of an episode: 20 corrected steps, a reward, silent queries."""
    agent = Agent((4,), 2, condition, seed=seed, **(FAST | settings))
    states = _states(24, seed=9)
    for i, s in enumerate(states[:20]):
        agent.step(s, Correction(i % 2), now=0.1 * i)
    agent.step(states[20], REWARD, now=2.0)
    for i, s in enumerate(states[21:]):
        agent.step(s, None, now=2.1 + 0.1 * i)
    return agent, states


def _episode_parts(agent):
    state = agent.state_dict()
    return {name: state[name] for name in EPISODE_PARTS}


@pytest.mark.parametrize(("condition", "mistake_steps"), [("EAQPR", 60), ("PL", 0)])
def test_an_update_within_an_episode_is_the_episodic_update_and_keeps_the_episode(condition, mistake_steps):
    within, ended = _taught(condition)[0], _taught(condition)[0]
    states = _states(24, seed=9)
    before = within.predict(states[0]).head_outputs
    parts = _episode_parts(within)
    assert within.update() is True
    assert within.updates == 1 and within.last_update.policy_steps == 60
    assert within.last_update.mistake_steps == mistake_steps  # A only when the condition needs the mistake model
    assert (within.last_update.mistake_loss is None) == (mistake_steps == 0)
    assert not np.array_equal(within.predict(states[0]).head_outputs, before)
    after = _episode_parts(within)
    for name in EPISODE_PARTS:  # the episode goes on: its number, t, passive-reward timer and tallies as they were
        if name == "previous":
            assert np.array_equal(after[name]["observation"]["values"], parts[name]["observation"]["values"])
            assert after[name]["action"] == parts[name]["action"]
        else:
            assert after[name] == parts[name], name
    assert within.step(states[0], None, now=3.0).t == 24 and within.episode == 0
    # the same update as at an episode's end: the same random draws, the same weights
    ended.end_episode()
    np.testing.assert_array_equal(within.predict(states[1]).head_outputs, ended.predict(states[1]).head_outputs)


def test_an_update_within_an_episode_starts_only_with_data_steps_and_no_update_pending():
    empty = Agent((4,), 2, "EAQ", seed=0, **FAST)
    empty.step(_states(1)[0], None, now=0.0)
    assert empty.update() is False and empty.update(background=True) is False
    assert empty.updates == 0 and not empty.update_pending
    no_steps, _ = _taught(episode_update_steps=0)
    assert no_steps.update() is False and no_steps.updates == 0 and no_steps.last_update is None
    agent, states = _taught(episode_update_steps=1_000_000)  # hours of training: still pending below
    try:
        assert agent.update(background=True) is True and agent.update_pending
        start = time.monotonic()
        assert agent.update(background=True) is False and agent.update() is False  # never overlaps, never waits
        assert time.monotonic() - start < 1.0 and agent.updates == 1
        assert agent.step(states[0], None, now=3.0).t == 24  # it decides meanwhile, in the same episode
    finally:
        agent.cancel_update()
        agent.close()


def test_a_background_update_within_an_episode_is_swapped_in_at_a_later_step():
    sync, background = _taught()[0], _taught()[0]
    states = _states(24, seed=9)
    before = background.predict(states[0]).head_outputs
    assert sync.update() is True and background.update(background=True) is True
    result = background.step(states[1], None, now=3.0)  # decides with the current weights while the copy trains
    assert result.t == 24 and result.episode == 0
    background.wait()
    after = background.predict(states[0]).head_outputs
    assert not np.array_equal(before, after)
    np.testing.assert_allclose(after, sync.predict(states[0]).head_outputs, rtol=1e-5, atol=1e-6)
    assert background.update(background=True) is True  # the next one starts once the first is in
    background.wait()
    assert background.updates == 2 and background.episode == 0
    background.close()
