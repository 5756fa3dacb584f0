"""Participant ids and the participant's schedule: order, positions and seeds, all pure functions.

Id rule: 1 to 32 characters, ASCII letters, digits, '-' and '_', starting with a
letter or digit (``P001``, ``pilot-3``, ``S12_b``). Ids are compared ignoring case:
``p001`` is the same participant as ``P001``, so a new ``p001`` is refused when
``P001`` exists (two spellings of one id are a common data-entry slip).

Seeds: each teaching session's seed comes from ``numpy.random.SeedSequence`` with
the study seed as entropy and (participant index, condition) as spawn key, so it
does not depend on the position the condition lands at, nor on the other
conditions of the study. The practice seed uses a separate spawn key.
"""

from __future__ import annotations

import hashlib
import re
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from study_protocol.config import StudyConfig
from study_protocol.errors import DuplicateParticipantError, ParticipantIdError, ProtocolError
from study_protocol.orders import AllocationTable, check_participant_index

PARTICIPANT_ID_PATTERN = re.compile(r"[A-Za-z0-9][A-Za-z0-9_-]{0,31}")
PARTICIPANT_ID_RULE = "1-32 ASCII letters, digits, '-' or '_', starting with a letter or digit (e.g. P001)"

_SESSION_KEY = 0
_PRACTICE_KEY = 1


def validate_participant_id(participant_id: object) -> str:
    """The id itself if it follows the id rule; ``ParticipantIdError`` otherwise."""
    if not isinstance(participant_id, str) or not PARTICIPANT_ID_PATTERN.fullmatch(participant_id):
        raise ParticipantIdError(f"expected a participant id of {PARTICIPANT_ID_RULE}, got {participant_id!r}")
    return participant_id


def check_new_participant_id(participant_id: object, existing: Iterable[str]) -> str:
    """A valid id that is not among ``existing`` (ignoring case); the errors say which rule failed."""
    new = validate_participant_id(participant_id)
    for old in existing:
        if old.casefold() == new.casefold():
            same = "exists already" if old == new else f"exists already as {old!r} (ids ignore case)"
            raise DuplicateParticipantError(f"participant {new!r} {same}; resume that participant or choose a new id")
    return new


def _condition_key(condition: str) -> int:
    """A stable 32-bit number for a condition name (Python's ``hash`` changes between runs)."""
    return int.from_bytes(hashlib.sha256(condition.encode("utf-8")).digest()[:4], "little")


def session_seed(study_seed: int, participant_index: int, condition: str | None) -> int:
    """The seed (0 <= seed < 2**32) of a participant's teaching session with ``condition``; with ``condition``
    None the one seed of all its sessions (paired seeds: ``StudyConfig.paired_seeds``)."""
    check_participant_index(participant_index)
    spawn_key = (participant_index, _SESSION_KEY) if condition is None else (
        participant_index, _SESSION_KEY, _condition_key(condition)
    )
    sequence = np.random.SeedSequence(entropy=study_seed, spawn_key=spawn_key)
    return int(sequence.generate_state(1, dtype=np.uint32)[0])


def practice_seed(study_seed: int, participant_index: int) -> int:
    """The seed (0 <= seed < 2**32) of a participant's practice phase."""
    check_participant_index(participant_index)
    sequence = np.random.SeedSequence(entropy=study_seed, spawn_key=(participant_index, _PRACTICE_KEY))
    return int(sequence.generate_state(1, dtype=np.uint32)[0])


@dataclass(frozen=True, slots=True)
class ParticipantSchedule:
    """What is fixed for a participant before the first session: order, positions and seeds."""

    participant_index: int
    """0-based index in order of registration; it selects the order."""
    order_id: int
    """Row of the balanced Latin square (participant_index mod the number of orders)."""
    conditions: tuple[str, ...]
    """Conditions in the order the participant meets them."""
    seeds: tuple[int, ...]
    """Session seed of each condition, aligned with ``conditions``."""
    practice_seed: int
    """Seed of the practice phase."""

    def position(self, condition: str) -> int:
        """1-based position of ``condition`` in this participant's order."""
        if condition not in self.conditions:
            raise ProtocolError(f"condition {condition!r} is not in this order {list(self.conditions)}")
        return self.conditions.index(condition) + 1

    def seed(self, condition: str) -> int:
        """Session seed of ``condition``."""
        return self.seeds[self.position(condition) - 1]


def participant_schedule(config: StudyConfig, participant_index: int) -> ParticipantSchedule:
    """The schedule of the participant with 0-based ``participant_index`` (deterministic)."""
    table = AllocationTable.for_conditions(config.conditions)
    order_id = table.order_id(participant_index)
    order = table.orders[order_id]
    return ParticipantSchedule(
        participant_index=participant_index,
        order_id=order_id,
        conditions=order,
        seeds=tuple(session_seed(config.seed, participant_index, None if config.paired_seeds else c) for c in order),
        practice_seed=practice_seed(config.seed, participant_index),
    )
