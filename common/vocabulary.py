"""The project's vocabulary: the kinds and statuses every floor speaks, and one type of episode counts.

The enums are ``StrEnum``: a member equals its string (``FeedbackKind.REWARD == "reward"``),
so the store, the exports and old files keep the same text, while code names the
member instead of spelling the string. ``EpisodeCounts`` is the one set of an
episode's counters (Tables 1-5's feedback counts, Fig. 6's uncertain ratios),
written by the agent (``EpisodeSummary.counts``), by the store's episode records
(``data.EpisodeRecord``) and by the simulated runs' episode rows, under one name each.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from enum import StrEnum


class FeedbackKind(StrEnum):
    """The kind of a step's feedback; its label is the action, h = +1 / -1, or hold on (1) / off (0)."""

    CORRECTION = "correction"
    REWARD = "reward"
    PUNISHMENT = "punishment"
    HOLD = "hold"
    UNSURE = "unsure"


class QueryCause(StrEnum):
    """Why the agent asked: u_e > th_e, u_a > th_a, or both (Algorithm 3, lines 8-13)."""

    EPISTEMIC = "epistemic"
    ALEATORIC = "aleatoric"
    BOTH = "both"


class SessionKind(StrEnum):
    """A practice session (the participant plays), a teaching session, or a simulated-teacher run."""

    PRACTICE = "practice"
    TEACHING = "teaching"
    SIMULATED = "simulated"


class SessionStatus(StrEnum):
    """Where a stored session is."""

    RUNNING = "running"
    COMPLETED = "completed"
    INTERRUPTED = "interrupted"


class ParticipantKind(StrEnum):
    """Who a participant is: a person of the study, a pilot, the app's scripted participant, or a simulated teacher.

    Only people (``human``) are analysed by default; pilots and scripted runs follow
    the same protocol but are numbered apart, so they take no person's order slot.
    """

    HUMAN = "human"
    PILOT = "pilot"
    SCRIPTED = "scripted"
    SIMULATED = "simulated"


class ParticipantStatus(StrEnum):
    """Where a participant is in the study."""

    ACTIVE = "active"
    WITHDRAWN = "withdrawn"
    FINISHED = "finished"
    ERASED = "erased"
    """Their data were erased on request (only the order slot and the audit event remain)."""


class PhaseStatus(StrEnum):
    """A phase attempt of the protocol, begun or done."""

    STARTED = "started"
    COMPLETED = "completed"


@dataclass(frozen=True, slots=True)
class EpisodeCounts:
    """One episode's counters: the paper's feedback counts (Tables 1-5) and uncertain ratios (Fig. 6)."""

    length: int = 0
    """Decisions in the episode."""
    corrections: int = 0
    rewards: int = 0
    punishments: int = 0
    passive_rewards: int = 0
    """(s_t, a_t, +1) aggregated by passive rewarding (Eq. 8)."""
    queries_epistemic: int = 0
    """Queries caused by epistemic uncertainty (cause 'epistemic' or 'both')."""
    queries_aleatoric: int = 0
    """Queries caused by aleatoric uncertainty (cause 'aleatoric' or 'both')."""
    queries_total: int = 0
    """Steps with a query (a 'both' query counts once)."""
    uncertain_ratio_epistemic: float = 0.0
    """Share of the steps with u_e above th_e, whether or not EQ is on."""
    uncertain_ratio_aleatoric: float = 0.0
    """Share of the steps with u_a above th_a, whether or not AQ is on."""
    uncertain_ratio_any: float = 0.0
    """Share of the steps above either threshold."""

    @classmethod
    def from_tallies(
        cls,
        length: int,
        *,
        uncertain_epistemic: int,
        uncertain_aleatoric: int,
        uncertain_any: int,
        **counts: int,
    ) -> EpisodeCounts:
        """Counts from numbers of steps; the ratios divide by the length (by 1 for an empty episode)."""
        steps = max(length, 1)
        return cls(
            length=length,
            uncertain_ratio_epistemic=uncertain_epistemic / steps,
            uncertain_ratio_aleatoric=uncertain_aleatoric / steps,
            uncertain_ratio_any=uncertain_any / steps,
            **counts,
        )

    def as_dict(self) -> dict[str, int | float]:
        """Field name -> value, in the order above."""
        return asdict(self)


EPISODE_COUNT_FIELDS: tuple[str, ...] = tuple(EpisodeCounts.__dataclass_fields__)
"""The names of ``EpisodeCounts``' fields, in order."""
