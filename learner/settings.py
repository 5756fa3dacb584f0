"""Learner settings: one frozen dataclass, every field documented, defaults from the authors'
published settings where they exist (the paper and the authors' code) and from measurements here."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict, dataclass, field, fields
from types import MappingProxyType

from common.checks import require_at_least, require_in, require_int, require_positive
from learner.errors import SettingsError
from learner.grace import ResponseTimeModel


@dataclass(frozen=True)
class Architecture:
    """Sizes of the network of Fig. 2."""

    trunk_width: int
    """Units of the shared hidden layer (after the conv stack for pixels)."""
    head_layers: tuple[tuple[int, ...], ...]
    """Hidden widths of each policy head; different widths and depths keep the ensemble diverse."""
    mistake_layers: tuple[int, ...]
    """Hidden widths of the mistake-prediction head A(s)."""
    convolutional: bool = False
    """A fixed random conv encoder before the shared layer, for stacked pixel frames (C, H, W)."""
    encoding_width: int = 256
    """Numbers of the fixed frame encoding (used only when ``convolutional``)."""

    def __post_init__(self) -> None:
        widths = [
            self.trunk_width,
            self.encoding_width,
            *self.mistake_layers,
            *(w for h in self.head_layers for w in h),
        ]
        if not self.head_layers or any(not isinstance(w, int) or w < 1 for w in widths):
            raise SettingsError(f"architecture widths must be positive ints and at least one head, got {self}")


# Heads of equal depth are listed together, narrowest first, so that heads that can share a fused group
# (learner.network.fused_groups) stand next to each other.
LOW_DIMENSIONAL = Architecture(32, ((16,), (64,), (32, 16), (64, 32), (128, 64)), (32,))
"""For small state vectors such as CartPole's 4 numbers."""
RAM = Architecture(128, ((32,), (128,), (64, 32), (128, 64), (256, 64)), (64,))
"""For the 128 bytes of Atari RAM."""
PIXELS = Architecture(128, ((32,), (128,), (64, 32), (128, 64), (256, 64)), (64,), convolutional=True)
"""For stacked frames (4, 84, 84): the RAM sizes on a fixed 256-number encoding of the frames."""


def default_architecture(obs_shape: tuple[int, ...], ensemble_size: int) -> Architecture:
    """Sizes from the observation: state vectors (<= 32 numbers), RAM-like vectors, or frames."""
    if len(obs_shape) == 3:
        base = PIXELS
    elif len(obs_shape) == 1:
        base = LOW_DIMENSIONAL if obs_shape[0] <= 32 else RAM
    else:
        raise SettingsError(f"observations must be vectors (n,) or frame stacks (C, H, W), got shape {obs_shape}")
    heads = tuple(sorted((base.head_layers[k % len(base.head_layers)] for k in range(ensemble_size)), key=len))
    return Architecture(base.trunk_width, heads, base.mistake_layers, base.convolutional, base.encoding_width)


MISTAKE_TARGETS = ("in_sample", "out_of_bag")
"""How the Eq. (6) targets of A(s) are computed (``LearnerSettings.mistake_targets``)."""
MISTAKE_INPUTS = ("shared", "own")
"""What A(s) reads (``LearnerSettings.mistake_input``)."""


@dataclass(frozen=True)
class LearnerSettings:
    """Everything the agent can be configured with besides its condition and seed."""

    ensemble_size: int = 5
    """K, the number of policy heads (Sect. 3.2.1)."""
    architecture: Architecture | None = None
    """Network sizes; None picks them from the observation shape."""
    learning_rate: float = 1e-3
    """Adam step size of pi and A."""
    weight_decay: float = 1e-2
    """L2 penalty (Adam weight_decay); keeps tanh heads from memorising 40% wrong labels."""
    batch_size: int = 64
    """Samples per head and gradient step (each head draws its own bootstrap batch)."""
    update_every: int = 1
    """b of Algorithm 3: a per-step update every b steps unless the condition is episodic."""
    step_update_steps: int = 1
    """Gradient steps of each per-step update."""
    episode_update_steps: int = 300
    """Gradient steps of pi, then of A, at every episode end; bounded so updates do not grow with D."""
    epistemic_threshold: float = 0.05
    """th_e on G(s) (probability disagreement, see ``learner.uncertainty``)."""
    aleatoric_threshold: float = 0.3
    """th_a on A(s), as the authors' CartPole setting."""
    reward_model_epistemic_threshold: float = 0.15
    """th_e for Deep TAMER's H(s, a) heads, whose disagreement is on values in [-1, 1]."""
    target_query_rate: float | None = None
    """If set, th_e and th_a are recomputed at each episode end as the (1 - rate) quantile of recent u_e, u_a."""
    query_rate_window: int = 2000
    """How many recent steps the target-rate quantile looks at."""
    response_time: ResponseTimeModel = field(default_factory=ResponseTimeModel)
    """Human response-time model P(t) of Eq. (8)."""
    grace_coverage: float = 0.95
    """The probability mass of Eq. (8)."""
    head_bias_std: float = 1.0
    """Std of each head's random per-action output-bias offsets, so heads disagree before any data."""
    prior_scale: float = 3.0
    """Weight of each head's fixed random prior function (see ``learner.network``); 0 disables it."""
    mistake_bias: float = -4.0
    """Initial output bias of A(s): sigmoid(-4) = 0.018, no mistakes predicted before any data."""
    bootstrap_mask_probability: float | None = None
    """If set, every triple of D gets a fixed mask, one Bernoulli(p) bit per head, when it is aggregated, and
    head k trains only on the triples whose bit k is set (Osband et al. 2016); None: every head draws its
    batches from all of D (version 1)."""
    mistake_targets: str = "in_sample"
    """How the Eq. (6) targets of A(s) are computed: "in_sample" (version 1: by the ensemble that just trained
    on the very triples) or "out_of_bag" (by the heads whose mask excludes the triple, so A(s) learns where the
    policy's labels disagree on states it did not fit; needs ``bootstrap_mask_probability``)."""
    mistake_from_passive: bool = True
    """Whether passive labels (Sect. 3.3, the agent's own action with h = +1) are among A's training triples."""
    mistake_input: str = "shared"
    """What A(s) reads: "shared" (the shared hidden layer of Fig. 2) or "own" (the network's input, through
    its own hidden layers, as in the authors' code)."""
    head_weights: tuple[float, ...] | None = None
    """Optional w_k of Eq. (3); None = uniform."""
    device: str = "cpu"
    """Torch device of training ("cpu" or "cuda")."""
    torch_threads: int = 1
    """Torch intra-op threads of the agent's own torch work (updates, frame encoding), set and restored
    around it. Tiny networks run fastest on one thread; torch's default (one per core) made an update 15x
    slower here while another process used a core."""

    def __post_init__(self) -> None:
        positive_ints = (
            "ensemble_size",
            "batch_size",
            "update_every",
            "step_update_steps",
            "query_rate_window",
            "torch_threads",
        )
        for name in positive_ints:
            require_int(getattr(self, name), name, minimum=1, error=SettingsError)
        require_int(self.episode_update_steps, "episode_update_steps", minimum=0, error=SettingsError)
        require_positive(self.learning_rate, "learning_rate", error=SettingsError)
        for name in (
            "weight_decay",
            "epistemic_threshold",
            "aleatoric_threshold",
            "reward_model_epistemic_threshold",
            "head_bias_std",
            "prior_scale",
        ):
            require_at_least(getattr(self, name), name, 0.0, error=SettingsError)
        if self.target_query_rate is not None:
            require_in(
                self.target_query_rate,
                "target_query_rate",
                0.0,
                1.0,
                open_low=True,
                open_high=True,
                error=SettingsError,
            )
        if self.bootstrap_mask_probability is not None:
            require_in(
                self.bootstrap_mask_probability,
                "bootstrap_mask_probability",
                0.0,
                1.0,
                open_low=True,
                error=SettingsError,
            )
        if self.mistake_targets not in MISTAKE_TARGETS:
            raise SettingsError(f"mistake_targets must be one of {MISTAKE_TARGETS}, got {self.mistake_targets!r}")
        if self.mistake_targets == "out_of_bag" and self.bootstrap_mask_probability in (None, 1.0):
            raise SettingsError(
                "mistake_targets 'out_of_bag' needs bootstrap masks that leave heads out: expected "
                f"bootstrap_mask_probability in (0, 1), got {self.bootstrap_mask_probability!r}"
            )
        if self.mistake_input not in MISTAKE_INPUTS:
            raise SettingsError(f"mistake_input must be one of {MISTAKE_INPUTS}, got {self.mistake_input!r}")
        if not isinstance(self.mistake_from_passive, bool):
            raise SettingsError(f"mistake_from_passive must be a bool, got {self.mistake_from_passive!r}")
        if self.head_weights is not None and len(self.head_weights) != self.ensemble_size:
            raise SettingsError(
                f"head_weights needs {self.ensemble_size} values (one per head), got {len(self.head_weights)}"
            )


def _plain(value: object) -> object:
    """``value`` as plain data: numpy numbers become Python numbers, arrays and lists lists, tuples stay tuples."""
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, tuple):
        return tuple(_plain(v) for v in value)
    if isinstance(value, list):
        return [_plain(v) for v in value]
    if hasattr(value, "tolist") and hasattr(value, "dtype"):  # a numpy array or number
        return _plain(value.tolist())
    return value


def _tuples(value: object) -> object:
    """Lists (and tuples) as tuples, nested: the form of the settings' sequence fields."""
    return tuple(_tuples(v) for v in value) if isinstance(value, list | tuple) else value


def settings_to_plain(settings: LearnerSettings) -> dict[str, object]:
    """The settings as plain data (dicts, tuples, numbers, strings, None) for a weights-only save.

    ``settings_from_plain`` rebuilds them exactly, nested dataclasses (architecture, response time) included.
    """
    return {name: _plain(value) for name, value in asdict(settings).items()}


def settings_from_plain(plain: Mapping[str, object]) -> LearnerSettings:
    """The settings that ``settings_to_plain`` gave ``plain``; an unknown or malformed field is named."""
    if not isinstance(plain, Mapping):
        raise SettingsError(f"expected learner settings as a mapping of field names, got {type(plain).__name__}")
    values = dict(plain)
    nested = {"architecture": Architecture, "response_time": ResponseTimeModel}
    for name, kind in nested.items():
        value = values.get(name)
        if value is None or isinstance(value, kind):
            continue
        if not isinstance(value, Mapping):
            raise SettingsError(f"learner setting {name}: expected a mapping of {kind.__name__} fields, got {value!r}")
        known = {f.name for f in fields(kind)}
        if set(value) - known:
            raise SettingsError(
                f"learner setting {name}: unknown fields {sorted(set(value) - known)}; expected {sorted(known)}"
            )
        values[name] = kind(**{k: _tuples(v) for k, v in value.items()})
    if values.get("head_weights") is not None:
        values["head_weights"] = _tuples(values["head_weights"])
    return make_settings(**values)


def make_settings(**overrides) -> LearnerSettings:
    """LearnerSettings from keyword overrides, naming any unknown keyword and the valid ones."""
    valid = {f.name for f in fields(LearnerSettings)}
    unknown = sorted(set(overrides) - valid)
    if unknown:
        raise SettingsError(f"unknown learner settings {unknown}; valid settings are: {', '.join(sorted(valid))}")
    return LearnerSettings(**overrides)


LEARNER_PROFILES: Mapping[str, Mapping[str, object]] = MappingProxyType(
    {
        "regularised": MappingProxyType({}),
        "expressive": MappingProxyType({"weight_decay": 0.0}),
        "calibrated-skiing": MappingProxyType(
            {
                "weight_decay": 0.0,
                "epistemic_threshold": 0.2681845751329329,
                "aleatoric_threshold": 0.07213727215782961,
            }
        ),
    }
)
"""Named learner profiles of the reproduction (``docs/results/protocol.md``), as overrides of the defaults.

* ``regularised``: the defaults (tanh heads, L2 1e-2). Robust to 40% wrong labels, but a policy that
  cannot fit contradictory labels leaves A(s) (Eq. 6-7) near the noise rate wherever noise is.
* ``expressive``: the same network without the L2 penalty, closer to Sect. 3.2.2's heads "expressive
  enough to imitate all the demonstrated actions" (the authors' code had none), so that the policy
  follows consistent labels closely and A(s) is high where the feedback contradicts itself.

Only the regularisation differs, so the two profiles compare that one choice.

* ``calibrated-skiing``: protocol version 2's choice (``docs/results/protocol.md``, change 1 of version 2:
  the screening's ``v1-calibrated``): the expressive learner with th_e and th_a set by the calibration rule
  for the study's setting on Skiing (15 decisions/s, an update every 10 s, ten-minute sessions:
  ``docs/results/v2/screening/calibration/v1-calibrated.json``). The study's profile. Its thresholds are
  Skiing's: for another task or setting, calibrate (``bench/informative_queries.py``) and pass them.
"""


def profile_settings(profile: str, **overrides) -> dict[str, object]:
    """The learner settings of ``profile`` with ``overrides`` on top, naming the valid profiles if unknown."""
    if profile not in LEARNER_PROFILES:
        raise SettingsError(f"unknown learner profile {profile!r}; expected one of: {', '.join(LEARNER_PROFILES)}")
    return dict(LEARNER_PROFILES[profile]) | overrides
