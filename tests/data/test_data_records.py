"""Record types: field checks, observation packing and the episode summary."""

import tracemalloc
import zlib

import numpy as np
import pytest

from data import (
    EpisodeRecord,
    EventRecord,
    ObservationBlob,
    RecordError,
    SessionRecord,
    decode_observation,
    encode_observation,
    summarize_episode,
)


def test_observations_round_trip_raw_and_compressed():
    ram = np.arange(128, dtype=np.uint8)
    blob = encode_observation(ram)
    assert (blob.codec, blob.dtype, blob.shape, blob.data) == ("raw", "|u1", (128,), ram.tobytes())
    pixels = np.zeros((4, 84, 84), dtype=np.uint8)
    packed = encode_observation(pixels)
    assert packed.codec == "zlib" and len(packed.data) < pixels.nbytes // 50
    np.testing.assert_array_equal(decode_observation(packed), pixels)
    state = np.array([[0.5, -1.25]], dtype=np.float32)
    restored = decode_observation(encode_observation(state, "zlib"))
    assert restored.dtype == np.float32 and restored.shape == (1, 2)
    np.testing.assert_array_equal(restored, state)
    assert encode_observation(None) is None
    with pytest.raises(RecordError, match="expected a numeric array"):
        encode_observation(np.array([object()]))


def test_a_zip_bomb_blob_is_refused_without_being_expanded():
    packer, zeros = zlib.compressobj(9), bytes(2**20)
    bomb = b"".join(packer.compress(zeros) for _ in range(64)) + packer.flush()  # 64 MiB of zeros in 64 KiB
    assert len(bomb) < 2**17
    blob = ObservationBlob(bomb, "|u1", (4, 84, 84), "zlib")  # its shape needs 28224 bytes
    tracemalloc.start()
    try:
        with pytest.raises(
            RecordError, match=r"zlib data of 28224 bytes for shape \(4, 84, 84\) of '\|u1', got data that"
        ):
            decode_observation(blob)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak < 2**20  # the 28 KiB the shape needs, not the 64 MiB the data would expand to


@pytest.mark.parametrize(
    ("blob", "message"),
    [
        (ObservationBlob(zlib.compress(bytes(100)), "<f4", (5,), "zlib"), "expected zlib data of 20 bytes .* to more"),
        (ObservationBlob(zlib.compress(bytes(8)), "<f4", (5,), "zlib"), "expected zlib data of 20 bytes .*got 8 bytes"),
        (ObservationBlob(zlib.compress(bytes(20))[:-6], "<f4", (5,), "zlib"), "a stream that ends early"),
        (ObservationBlob(zlib.compress(bytes(20)) + b"xx", "<f4", (5,), "zlib"), "got 2 bytes after it"),
        (ObservationBlob(b"not zlib", "<f4", (5,), "zlib"), "got data zlib cannot read"),
        (ObservationBlob(bytes(12), "<f4", (5,), "raw"), "expected 20 raw bytes for shape \\(5,\\) of '<f4', got 12"),
        (ObservationBlob(zlib.compress(b""), "<f4", (0,), "zlib"), None),
        (ObservationBlob(zlib.compress(b"x"), "<f4", (0,), "zlib"), "expected zlib data of 0 bytes .* to more"),
        (ObservationBlob(b"", "|u1", (2**20, 2**20), "zlib"), "expected at most 67108864 bytes, got a shape"),
        (ObservationBlob(b"", "|O", (1,), "raw"), "expected a numeric dtype, got '|O'"),
        (ObservationBlob(b"", "nonsense", (1,), "raw"), "expected a numpy dtype string"),
        (ObservationBlob(b"", "|u1", (-1,), "raw"), "expected a shape of sizes >= 0, got \\(-1,\\)"),
    ],
)
def test_a_blob_holds_exactly_what_its_shape_and_dtype_need(blob, message):
    if message is None:
        assert decode_observation(blob).shape == (0,)
        return
    with pytest.raises(RecordError, match=message):
        decode_observation(blob)


@pytest.mark.parametrize(
    ("fields", "message"),
    [
        ({"feedback_kind": "praise", "feedback_label": 1}, "feedback_kind: expected one of 'correction'"),
        ({"feedback_kind": "reward", "feedback_label": -1}, "feedback_label: expected 1 for feedback kind 'reward'"),
        ({"feedback_kind": "punishment", "feedback_label": None}, "expected -1 for feedback kind 'punishment'"),
        ({"feedback_kind": "correction", "feedback_label": None}, "feedback_label: expected an integer"),
        ({"feedback_kind": "hold", "feedback_label": 2}, "expected 0 or 1 for feedback kind 'hold'"),
        ({"feedback_kind": None, "feedback_label": 3}, "expected None for feedback kind None"),
        ({"query": True}, "query_cause: expected a cause exactly when query is True"),
        ({"query_cause": "epistemic"}, "query_cause: expected a cause exactly when query is True"),
        ({"query": True, "query_cause": "tired"}, "query_cause: expected one of 'epistemic'"),
        ({"passive": 1}, "passive: expected True or False, got 1"),
        ({"epistemic_uncertainty": float("nan")}, "epistemic_uncertainty: expected a number or None"),
        ({"observation": np.zeros(3)}, "observation: expected an ObservationBlob"),
    ],
)
def test_step_records_refuse_inconsistent_fields(make_step, fields, message):
    with pytest.raises(RecordError, match=message.replace("(", r"\(").replace(")", r"\)")):
        make_step(1, 0, **fields)


def test_valid_feedback_labels(make_step):
    assert make_step(1, 0, feedback_kind="correction", feedback_label=2).feedback_label == 2
    assert make_step(1, 0, feedback_kind="reward", feedback_label=1).feedback_label == 1
    assert make_step(1, 0, feedback_kind="hold", feedback_label=0).feedback_kind == "hold"
    assert make_step(1, 0, feedback_kind="unsure").feedback_label is None
    with pytest.raises(RecordError, match="step_index: expected an integer >= 0, got -1"):
        make_step(1, -1)


def test_summarize_episode_counts_and_ratios(make_step):
    steps = [
        make_step(
            4,
            0,
            episode=2,
            env_reward=-3.0,
            feedback_kind="correction",
            feedback_label=0,
            epistemic_uncertainty=0.9,
            aleatoric_uncertainty=0.1,
            query=True,
            query_cause="epistemic",
        ),
        make_step(
            4,
            1,
            episode=2,
            env_reward=-3.0,
            feedback_kind="reward",
            feedback_label=1,
            epistemic_uncertainty=0.2,
            aleatoric_uncertainty=0.8,
            query=True,
            query_cause="both",
        ),
        make_step(
            4,
            2,
            episode=2,
            env_reward=-3.0,
            feedback_kind="punishment",
            feedback_label=-1,
            epistemic_uncertainty=0.5,
            aleatoric_uncertainty=0.6,
        ),
        make_step(4, 3, episode=2, env_reward=1.5, passive=True, epistemic_uncertainty=None),
    ]
    summary = summarize_episode(steps, epistemic_threshold=0.5, aleatoric_threshold=0.5, wall_time=7.0)
    assert summary == EpisodeRecord(
        session_id=4,
        episode_index=2,
        episode_return=-7.5,
        length=4,
        corrections=1,
        rewards=1,
        punishments=1,
        passive_rewards=1,
        queries_epistemic=2,
        queries_aleatoric=1,
        queries_total=2,
        uncertain_ratio_epistemic=0.25,
        uncertain_ratio_aleatoric=0.5,
        uncertain_ratio_any=0.75,
        wall_time=7.0,
    )
    with pytest.raises(RecordError, match="expected steps of one episode"):
        summarize_episode([steps[0], make_step(4, 9, episode=3)], epistemic_threshold=0, aleatoric_threshold=0)
    with pytest.raises(RecordError, match="got none"):
        summarize_episode([], epistemic_threshold=0, aleatoric_threshold=0)


def test_episode_records_check_counts_and_ratios():
    with pytest.raises(RecordError, match="queries_total: expected between 3 and 5"):
        EpisodeRecord(1, 0, 0.0, 10, queries_epistemic=3, queries_aleatoric=2, queries_total=6)
    with pytest.raises(RecordError, match="uncertain_ratio_any: expected a share between 0 and 1, got 1.5"):
        EpisodeRecord(1, 0, 0.0, 10, uncertain_ratio_any=1.5)
    with pytest.raises(RecordError, match="corrections: expected an integer >= 0, got -2"):
        EpisodeRecord(1, 0, 0.0, 10, corrections=-2)


def test_events_and_sessions_hold_read_only_json():
    event = EventRecord("pause", 5.0, participant_id="P001", payload={"reason": "toilet", "at": [1, 2]})
    assert dict(event.payload) == {"at": [1, 2], "reason": "toilet"}
    with pytest.raises(TypeError):
        event.payload["reason"] = "x"
    with pytest.raises(RecordError, match="expected JSON-serialisable values"):
        EventRecord("pause", 5.0, payload={"when": object()})
    with pytest.raises(RecordError, match="kind: expected a lower-case snake_case name"):
        EventRecord("Window Close", 5.0)
    session = SessionRecord(
        "sim", "simulated", "enduro", 1.0, condition="ICREATe", seed=3, settings={"mistake_rate": 0.2}
    )
    assert session.settings["mistake_rate"] == 0.2
    with pytest.raises(RecordError, match="condition: expected a non-empty string"):
        SessionRecord("sim", "simulated", "enduro", 1.0)
