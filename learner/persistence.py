"""A saved agent: its checkpoint format, and saving and loading it as plain data.

A saved agent (``Agent.state_dict``, ``Agent.to_bytes``) is plain data only: tensors,
numbers, strings, None, lists, tuples and dicts. numpy arrays are stored as tensors with
their dtype, the numpy random states as their bit generators' state dicts, the settings
and the condition as dicts of their fields. So ``state_from_bytes`` loads with
``torch.load(weights_only=True)``, which builds nothing else: a file carrying code (a
pickle with a malicious ``__reduce__``) is refused before anything in it runs.

The state holds everything Algorithm 3 needs to go on exactly as the saved agent would:
the ensemble's weights and optimisers, D, the random states (of the update batches and of
the bootstrap masks), th_e and th_a, the step counters, the previous step's (s, a), the
hold state and the passive-reward timer of Eq. (8), and the episode's tallies.
"""

from __future__ import annotations

import io
import pickle
import re
from dataclasses import asdict, replace
from typing import TYPE_CHECKING

import numpy as np
import torch

from learner.conditions import Condition
from learner.dataset import FeedbackDataset
from learner.errors import AgentStateError
from learner.network import InferenceSnapshot
from learner.queries import QueryThresholds
from learner.records import EpisodeTallies
from learner.settings import LearnerSettings, settings_from_plain, settings_to_plain

if TYPE_CHECKING:
    from learner.agent import Agent

FORMAT_VERSION = 4
"""4: D's bootstrap masks (None without them) and the random state that draws them.
3: plain data only, loaded with ``weights_only=True`` (numpy arrays as tensors, settings as dicts).
2: heads stored stacked per fused group (learner.network); frames stored in D as their fixed encoding."""
READABLE_FORMATS = (3, 4)
"""Formats ``restore_agent`` loads: a format-3 agent had no bootstrap masks (the setting did not exist)."""
EARLIER_FORMATS = {
    1: "saved by an earlier version, whose network stored each head separately; "
    "finish or restart that session with the version that saved it",
    2: "saved by an earlier version, which pickled Python objects (settings, numpy arrays) that cannot be "
    "loaded without running code from the file; finish or restart that session with the version that saved it",
}
STATE_KEYS = (
    "format_version",
    "obs_shape",
    "n_actions",
    "condition",
    "settings",
    "seed",
    "network",
    "policy_optimizer",
    "mistake_optimizer",
    "dataset",
    "rng",
    "thresholds",
    "episode",
    "t",
    "total_steps",
    "updates",
    "previous",
    "on_hold",
    "timer",
    "last_now",
    "counts",
    "recent_epistemic",
    "recent_aleatoric",
    "mask_rng",
)
"""The parts of a saved agent (``Agent.state_dict``); a format-3 state has all but ``mask_rng``."""

DATASET_ARRAYS = ("observations", "actions", "h", "source")
"""D's arrays that every saved D has (its bootstrap masks are saved beside them, or None)."""


def array_state(array: np.ndarray) -> dict:
    """A numpy array as plain data: its dtype string and its values as a tensor (a copy, native byte order)."""
    array = np.asarray(array)
    native = np.array(array, dtype=array.dtype.newbyteorder("="), order="C", copy=True)
    return {"dtype": array.dtype.str, "values": torch.from_numpy(native)}


def array_from_state(state: object, name: str) -> np.ndarray:
    """The numpy array ``array_state`` saved, with its dtype (byte order included); ``name`` is for errors."""
    if not (isinstance(state, dict) and isinstance(state.get("values"), torch.Tensor) and "dtype" in state):
        raise AgentStateError(f"agent state {name}: expected {{'dtype', 'values' (a tensor)}}, got {state!r:.200}")
    return state["values"].numpy().astype(np.dtype(state["dtype"]), copy=True)


def _optional_float(value: float | None) -> float | None:
    return None if value is None else float(value)


def _dataset_state(dataset: FeedbackDataset | None) -> dict | None:
    if dataset is None:
        return None
    saved = dataset.state_dict()
    return {
        "obs_shape": tuple(int(d) for d in saved["obs_shape"]),
        "obs_dtype": str(saved["obs_dtype"]),
        **{name: array_state(saved[name]) for name in DATASET_ARRAYS},
        "masks": None if saved["masks"] is None else array_state(saved["masks"]),
    }


def _dataset_from_state(saved: dict, settings: LearnerSettings) -> FeedbackDataset:
    arrays = {name: array_from_state(saved[name], name) for name in DATASET_ARRAYS}
    masks = saved.get("masks")
    arrays["masks"] = None if masks is None else array_from_state(masks, "masks")
    if (arrays["masks"] is None) != (settings.bootstrap_mask_probability is None):
        raise AgentStateError(
            "agent state: expected bootstrap masks in D exactly when the settings ask for them "
            f"(bootstrap_mask_probability={settings.bootstrap_mask_probability!r}), "
            f"got {'none' if arrays['masks'] is None else 'masks'}"
        )
    return FeedbackDataset.from_state_dict(
        {"obs_shape": tuple(saved["obs_shape"]), "obs_dtype": saved["obs_dtype"], **arrays}
    )


def agent_state(agent: Agent) -> dict:
    """The agent's state of format ``FORMAT_VERSION``, as plain data (no background update may be pending)."""
    previous = None
    if agent._previous is not None:
        stored, action = agent._previous
        previous = {"observation": array_state(stored), "action": int(action)}
    return {
        "format_version": FORMAT_VERSION,
        "obs_shape": tuple(int(d) for d in agent.obs_shape),
        "n_actions": int(agent.n_actions),
        "condition": asdict(agent.condition) | {"model": agent.condition.model.value},
        "settings": settings_to_plain(agent.settings),
        "seed": int(agent.seed),
        "network": agent._net.state_dict(),
        "policy_optimizer": agent._policy_optimizer.state_dict(),
        "mistake_optimizer": agent._mistake_optimizer.state_dict(),
        "dataset": _dataset_state(agent.dataset),
        "rng": agent._rng.bit_generator.state,  # a dict of str and int (PCG64's 128-bit state as Python ints)
        "thresholds": (float(agent.thresholds.epistemic), float(agent.thresholds.aleatoric)),
        "episode": int(agent.episode),
        "t": int(agent.t),
        "total_steps": int(agent.total_steps),
        "updates": int(agent.updates),
        "previous": previous,
        "on_hold": bool(agent._on_hold),
        "timer": _optional_float(agent._timer.silent_since),
        "last_now": _optional_float(agent._last_now),
        "counts": {name: int(value) for name, value in asdict(agent._counts).items()},
        "recent_epistemic": [float(u) for u in agent._recent_epistemic],
        "recent_aleatoric": [float(u) for u in agent._recent_aleatoric],
        "mask_rng": agent._mask_rng.bit_generator.state,
    }


def _check_state(state: object) -> int:
    """The format of a saved state, after checking it is one ``restore_agent`` reads and has all its parts."""
    if not isinstance(state, dict):
        raise AgentStateError(f"expected an agent state (a dict from Agent.state_dict), got {type(state).__name__}")
    version = state.get("format_version")
    if version not in READABLE_FORMATS:
        earlier = EARLIER_FORMATS.get(version) if isinstance(version, int) else None
        raise AgentStateError(
            f"expected an agent state of format {' or '.join(map(str, READABLE_FORMATS))}, got {version!r}"
            + (f" ({earlier})" if earlier else "")
        )
    needed = STATE_KEYS if version == FORMAT_VERSION else tuple(k for k in STATE_KEYS if k != "mask_rng")
    missing = [key for key in needed if key not in state]
    if missing:
        raise AgentStateError(f"agent state of format {version}: expected the parts {missing}, missing")
    return version


def restore_agent(agent_class: type[Agent], state: dict) -> Agent:
    """The agent ``agent_state`` saved, built as ``agent_class``; it decides exactly as the saved one would."""
    _check_state(state)
    settings = settings_from_plain(state["settings"])
    condition = Condition(**state["condition"])
    agent = agent_class(
        tuple(state["obs_shape"]), state["n_actions"], condition, state["seed"], **_settings_kwargs(settings)
    )
    agent._net.load_state_dict(state["network"])
    agent._policy_optimizer.load_state_dict(state["policy_optimizer"])
    agent._mistake_optimizer.load_state_dict(state["mistake_optimizer"])
    agent._snapshot = InferenceSnapshot(agent._net)
    if state["dataset"] is not None:
        agent.dataset = _dataset_from_state(state["dataset"], settings)
    agent._rng.bit_generator.state = state["rng"]
    agent.thresholds = QueryThresholds(*state["thresholds"])
    agent.episode, agent.t = state["episode"], state["t"]
    agent.total_steps, agent.updates = state["total_steps"], state["updates"]
    previous = state["previous"]
    if previous is not None:
        agent._previous = (array_from_state(previous["observation"], "previous"), int(previous["action"]))
    agent._on_hold = state["on_hold"]
    agent._timer = replace(agent._timer, silent_since=state["timer"])
    agent._last_now = state["last_now"]
    agent._counts = EpisodeTallies(**state["counts"])
    agent._recent_epistemic.extend(state["recent_epistemic"])
    agent._recent_aleatoric.extend(state["recent_aleatoric"])
    if "mask_rng" in state:
        agent._mask_rng.bit_generator.state = state["mask_rng"]
    return agent


def state_to_bytes(state: dict) -> bytes:
    """A saved state as bytes: torch's format, holding plain data only."""
    buffer = io.BytesIO()
    torch.save(state, buffer)
    return buffer.getvalue()


def state_from_bytes(data: bytes) -> object:
    """What ``state_to_bytes`` wrote, loaded with ``torch.load(weights_only=True)`` (not checked further).

    Only tensors and plain data are built: a file holding any other Python object
    (code, an earlier format's pickled settings) is refused with an ``AgentStateError``
    before anything in it runs.
    """
    try:
        return torch.load(io.BytesIO(data), weights_only=True)
    except (pickle.UnpicklingError, EOFError, RuntimeError) as error:
        raise AgentStateError(_refusal(data, error)) from error


def _settings_kwargs(settings: LearnerSettings) -> dict:
    return {name: getattr(settings, name) for name in settings.__dataclass_fields__}


def _refusal(data: bytes, error: Exception) -> str:
    """Why ``torch.load(weights_only=True)`` refused ``data``: the Python objects it names, or torch's reason."""
    try:
        names = torch.serialization.get_unsafe_globals_in_checkpoint(io.BytesIO(data))
    except (ValueError, RuntimeError, pickle.UnpicklingError):  # not torch's zip format: read torch's message
        names = re.findall(r"GLOBAL ([\w.]+)", str(error))
    names = sorted(set(names))
    if any(name.startswith("learner.") for name in names):
        return (
            f"expected an agent state of format {' or '.join(map(str, READABLE_FORMATS))} (plain data), got one that pickles the Python "
            f"objects {names} (format 2 or earlier: {EARLIER_FORMATS[2]})"
        )
    if names:
        return (
            "refused to load an agent: expected plain data (tensors, numbers, strings, lists, dicts), got a file "
            f"that builds the Python objects {names}; nothing in it was run"
        )
    text = str(error).strip()
    found = re.search(r"WeightsUnpickler error:\s*(\S[^\n]*)", text)
    if found:
        reason = found.group(1).strip()
    elif text and not text.startswith("Weights only load failed"):  # not torch's advice to load it unsafely
        reason = f"{type(error).__name__}: {text.splitlines()[0]}"
    else:
        reason = type(error).__name__
    return (
        "refused to load an agent: expected bytes from Agent.to_bytes (torch's format, plain data only), "
        f"got {len(data)} bytes that a weights-only load rejects ({reason}); nothing in them was run"
    )
