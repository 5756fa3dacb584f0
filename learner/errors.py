"""The learner's exception hierarchy: every error says what was expected and what came."""


class LearnerError(Exception):
    """Base class of the learner's errors."""


class FeedbackError(LearnerError, ValueError):
    """A feedback value is malformed (an h not in {+1, -1}, an action out of range...)."""


class ConditionError(LearnerError, ValueError):
    """An unknown condition preset or an inconsistent set of condition flags."""


class ObservationError(LearnerError, ValueError):
    """An observation whose shape or type differs from the one the agent was built for."""


class SettingsError(LearnerError, ValueError):
    """An invalid learner setting (a negative learning rate, an unknown model kind...)."""


class AgentStateError(SettingsError):
    """A saved agent that cannot be loaded: another format, missing parts, or Python objects a weights-only load refuses."""


class UpdateCancelled(LearnerError):
    """A background update was abandoned by ``Agent.cancel_update`` (to leave at once); its weights are discarded."""
