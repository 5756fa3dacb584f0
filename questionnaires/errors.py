"""The questionnaires' exception hierarchy: every error says what was expected and what came."""

from __future__ import annotations


class QuestionnaireError(ValueError):
    """Base class of the questionnaires' errors."""


class InstrumentFileError(QuestionnaireError):
    """An instrument data file is malformed; the message names the file and the field."""

    def __init__(self, file: str, field: str, problem: str) -> None:
        self.file = file
        self.field = field
        self.problem = problem
        super().__init__(f"{file}: field '{field}': {problem}")


class UnknownInstrumentError(QuestionnaireError, LookupError):
    """An instrument id (or id and version) that no loaded data file defines."""


class AnswerError(QuestionnaireError):
    """A set of answers that does not fit its form (missing, unknown or out-of-range items).

    ``problems`` holds one ``(item_id, message)`` pair per offending item so that a
    form can point at each of them; the message lists them all.
    """

    def __init__(self, instrument: str, problems: tuple[tuple[str, str], ...]) -> None:
        self.instrument = instrument
        self.problems = problems
        lines = "; ".join(f"item '{item}': {message}" for item, message in problems)
        super().__init__(f"{instrument}: {lines}")
