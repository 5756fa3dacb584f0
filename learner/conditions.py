"""Conditions: the algorithmic features of Sect. 4.1.1 as a frozen dataclass, and presets.

A condition says which of ICREATe's features a learner uses. Every method row of
the paper's Tables 1-5 is a preset in ``CONDITIONS``. Oracle variables (the split
between corrections and evaluations offered by a simulated teacher, "no mistakes
in AQ", CEILing's 3x feedback) belong to the teacher, not to the condition.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from enum import StrEnum
from types import MappingProxyType

from learner.errors import ConditionError


class ModelKind(StrEnum):
    """Which output the ensemble heads have."""

    POLICY = "policy"
    """Softmax heads pi_{E,k}(a|s) trained with CCE on Eq. (1) labels (ICREATe, HG-DAgger, CEILing)."""
    HUMAN_REWARD = "human_reward"
    """Linear heads H_k(s, a) regressing h with MSE, greedy arg max (Deep TAMER, Alg. 1)."""


@dataclass(frozen=True)
class Condition:
    """The feature flags of one learner (Sect. 4.1.1, 'Ablations')."""

    name: str
    """The preset's name as the paper writes it."""
    aleatoric_queries: bool
    """AQ: query when the predicted mistake probability u_a = A(s) exceeds th_a."""
    epistemic_queries: bool
    """EQ: query when the ensemble disagreement u_e = G(s) exceeds th_e."""
    episodic_update: bool
    """Update only at episode ends; otherwise also every b steps (Alg. 3, line 32)."""
    passive_reward: bool
    """Passive rewarding after a grace period of silent queries (Sect. 3.3)."""
    corrections: bool
    """Learn from corrective demonstrations (Sect. 3.1.1)."""
    evaluations: bool
    """Learn from evaluative feedback (Sect. 3.1.2)."""
    model: ModelKind = ModelKind.POLICY
    """The output of the heads (softmax policy, or Deep TAMER's human-reward model)."""
    negative_evaluations: bool = True
    """Learn from punishments too; CEILing uses only positive evaluations (Chisari et al.)."""

    def __post_init__(self) -> None:
        if not isinstance(self.model, ModelKind):
            try:
                object.__setattr__(self, "model", ModelKind(self.model))
            except ValueError:
                raise ConditionError(
                    f"condition {self.name!r}: model must be one of {[m.value for m in ModelKind]}, got {self.model!r}"
                ) from None
        for f in fields(self):
            if f.type == "bool" and not isinstance(getattr(self, f.name), bool):
                raise ConditionError(f"condition {self.name!r}: {f.name} must be a bool, got {getattr(self, f.name)!r}")
        if not (self.corrections or self.evaluations):
            raise ConditionError(f"condition {self.name!r} learns from neither corrections nor evaluations")
        if self.passive_reward and not (self.aleatoric_queries or self.epistemic_queries):
            raise ConditionError(
                f"condition {self.name!r}: passive rewarding needs queries (AQ or EQ), since it rewards silent queries"
            )
        if self.model is ModelKind.HUMAN_REWARD and self.corrections:
            raise ConditionError(
                f"condition {self.name!r}: a human-reward model (Deep TAMER) learns from evaluations only"
            )

    @property
    def queries(self) -> bool:
        """Whether the learner ever queries the teacher."""
        return self.aleatoric_queries or self.epistemic_queries

    @property
    def needs_mistake_model(self) -> bool:
        """A(s) is trained whenever AQ is on (and always computed for reporting)."""
        return self.aleatoric_queries


def _c(name: str, aq: bool, eq: bool, episodic: bool, passive: bool, corr: bool, ev: bool, **kw) -> Condition:
    return Condition(name, aq, eq, episodic, passive, corr, ev, **kw)


_TAMER = {"model": ModelKind.HUMAN_REWARD}

_PRESETS: tuple[Condition, ...] = (
    # The user study (Sect. 4.1.2, Table 5): corrections and evaluations, episodic updates.
    _c("PL", False, False, True, False, True, True),
    _c("EQ", False, True, True, False, True, True),
    _c("AQ", True, False, True, False, True, True),
    _c("EAQ", True, True, True, False, True, True),
    _c("EAQPR", True, True, True, True, True, True),
    # ICREATe and its variations (Table 1 rows 9-18).
    _c("ICREATe", True, True, True, True, True, True),
    _c("ICREATe V.1", True, True, True, False, True, True),
    _c("ICREATe V.2", True, True, False, False, True, True),
    # HG-DAgger (rows 7-8): corrections only, epistemic warnings.
    _c("HG-DAgger", False, True, True, False, True, False),
    _c("HG-DAgger V.1", False, True, False, False, True, False),
    # Deep TAMER and its variations (rows 1-6): evaluations only, human-reward model.
    _c("D-TAMER", False, False, False, False, False, True, **_TAMER),
    _c("D-TAMER V.1", False, False, True, False, False, True, **_TAMER),
    _c("D-TAMER V.2", False, True, False, False, False, True, **_TAMER),
    _c("D-TAMER V.3", True, True, False, False, False, True, **_TAMER),
    _c("D-TAMER V.4", True, True, False, False, False, True, **_TAMER),
    _c("D-TAMER V.5", True, True, True, False, False, True, **_TAMER),
    # CEILing (rows 19-20): corrections and positive evaluations only.
    _c("CEILing", False, False, True, False, True, True, negative_evaluations=False),
)

CONDITIONS: MappingProxyType[str, Condition] = MappingProxyType({c.name: c for c in _PRESETS})
"""Every preset by name. D-TAMER V.3 and V.4 share flags: they differ in the teacher ("no mistakes in AQ")."""


def get_condition(name: str | Condition) -> Condition:
    """The preset called ``name`` (a Condition passes through), or a clear error listing the presets."""
    if isinstance(name, Condition):
        return name
    try:
        return CONDITIONS[name]
    except KeyError:
        raise ConditionError(f"unknown condition {name!r}; expected one of: {', '.join(CONDITIONS)}") from None
