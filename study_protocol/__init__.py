"""Study configuration, counterbalanced condition orders, the phase plan and resuming.

Pure logic only (no files except the configuration, no clock, no store): the
``data`` package records what happens, and the app renders ``Progress.current``.
"""

from study_protocol.config import (
    DEFAULT_CONDITIONS,
    DEFAULT_QUESTIONNAIRES,
    DEFAULT_TASKS,
    PAPER_CONDITIONS,
    StudyConfig,
    check_config,
    config_as_dict,
    config_from_mapping,
    config_hash,
    config_to_toml,
    default_config,
    load_config,
    parse_config,
    write_config,
    write_default_config,
)
from study_protocol.errors import (
    ConfigError,
    DuplicateParticipantError,
    ParticipantIdError,
    PhaseError,
    ProtocolError,
)
from study_protocol.orders import (
    AllocationTable,
    balanced_latin_square,
    carryover_counts,
    position_counts,
    williams_design,
    williams_first_row,
)
from study_protocol.participants import (
    PARTICIPANT_ID_RULE,
    ParticipantSchedule,
    check_new_participant_id,
    participant_schedule,
    practice_seed,
    session_seed,
    validate_participant_id,
)
from study_protocol.phases import Phase, PhaseKind, find_phase, phase_plan
from study_protocol.progress import Progress, advance, resume_point, start_progress, withdraw

__all__ = [
    "DEFAULT_CONDITIONS",
    "DEFAULT_QUESTIONNAIRES",
    "DEFAULT_TASKS",
    "PAPER_CONDITIONS",
    "PARTICIPANT_ID_RULE",
    "AllocationTable",
    "ConfigError",
    "DuplicateParticipantError",
    "ParticipantIdError",
    "ParticipantSchedule",
    "Phase",
    "PhaseError",
    "PhaseKind",
    "Progress",
    "ProtocolError",
    "StudyConfig",
    "advance",
    "balanced_latin_square",
    "carryover_counts",
    "check_config",
    "check_new_participant_id",
    "config_as_dict",
    "config_from_mapping",
    "config_hash",
    "config_to_toml",
    "default_config",
    "find_phase",
    "load_config",
    "parse_config",
    "participant_schedule",
    "phase_plan",
    "position_counts",
    "practice_seed",
    "resume_point",
    "session_seed",
    "start_progress",
    "validate_participant_id",
    "williams_design",
    "williams_first_row",
    "withdraw",
    "write_config",
    "write_default_config",
]
