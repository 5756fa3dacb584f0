"""The study protocol's exception hierarchy: every error says what was expected and what came."""

from __future__ import annotations


class ProtocolError(ValueError):
    """Base class of the study protocol's errors."""


class ConfigError(ProtocolError):
    """A study configuration that cannot be used; the message names the file and the field."""

    def __init__(self, file: str, field: str, problem: str) -> None:
        self.file = file
        self.field = field
        self.problem = problem
        super().__init__(f"{file}: field '{field}': {problem}")


class ParticipantIdError(ProtocolError):
    """A participant id that does not follow the id rule (see ``study_protocol.participants``)."""


class DuplicateParticipantError(ProtocolError):
    """A new participant id that exists already (ids are compared ignoring case)."""


class PhaseError(ProtocolError):
    """A phase completed out of order, redone after completion, or not part of the plan."""
