"""The study configuration: a TOML file parsed once, at the entry point, into a frozen ``StudyConfig``.

Defaults are the paper's user study (Sect. 4.1.2): the five conditions PL, EQ,
AQ, EAQ and EAQPR on Atari Skiing, five minutes of practice, ten-minute teaching
sessions, SUS, raw TLX and the acceptance scale after every session. The file
holds one ``[study]`` table::

    [study]
    name = "icreate-user-study"
    seed = 20240611
    conditions = ["PL", "EQ", "AQ", "EAQ", "EAQPR"]
    task = "skiing"
    practice_minutes = 5
    session_minutes = 10
    questionnaires = ["sus", "tlx", "acceptance"]
    break_minutes = 0
    # decision_rate_hz = 10   (omit to use the task's own rate)

Condition and task names are checked against sets the caller injects (the
learner and tasks packages own the real lists; this package must not import
them, so the defaults below are the paper's names).
"""

from __future__ import annotations

import hashlib
import json
import math
import tomllib
from collections.abc import Collection, Mapping
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import Any

from common.checks import kind_of
from study_protocol.errors import ConfigError

PAPER_CONDITIONS = ("PL", "EQ", "AQ", "EAQ", "EAQPR")
"""The five systems of the user study (Sect. 4.1.2), in the paper's order."""
DEFAULT_CONDITIONS = frozenset(PAPER_CONDITIONS)
DEFAULT_TASKS = frozenset({"cartpole", "skiing", "pong", "enduro"})
DEFAULT_QUESTIONNAIRES = ("sus", "tlx", "acceptance")
DEFAULT_SEED = 20240611


@dataclass(frozen=True, slots=True)
class StudyConfig:
    """One user study, fixed before the first participant arrives."""

    name: str = "icreate-user-study"
    """A short name of the study, stored with every record set."""
    seed: int = DEFAULT_SEED
    """Root of every random seed of the study (non-negative); sessions derive theirs from it."""
    conditions: tuple[str, ...] = PAPER_CONDITIONS
    """The systems every participant teaches with, one session each, counterbalanced."""
    task: str = "skiing"
    """The environment taught in every session (the paper uses Atari Skiing)."""
    practice_minutes: float = 5.0
    """Free play with the environment before the first session (0 = no practice phase)."""
    session_minutes: float = 10.0
    """Length of each teaching session."""
    questionnaires: tuple[str, ...] = DEFAULT_QUESTIONNAIRES
    """Instrument ids answered after each session, in this order."""
    break_minutes: float = 0.0
    """A break between one condition's questionnaires and the next session (0 = none)."""
    decision_rate_hz: float | None = None
    """Agent decisions per second; None keeps the task's own rate."""

    @property
    def n_conditions(self) -> int:
        """How many conditions each participant goes through."""
        return len(self.conditions)


FIELD_NAMES = tuple(f.name for f in fields(StudyConfig))


def default_config() -> StudyConfig:
    """The paper's user study with the default seed."""
    return StudyConfig()


def _number(file: str, key: str, value: Any, *, minimum: float, strict: bool) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise ConfigError(file, key, f"expected a number, got {kind_of(value)} {value!r}")
    if value < minimum or (strict and value == minimum):
        relation = ">" if strict else ">="
        raise ConfigError(file, key, f"expected a number {relation} {minimum:g}, got {value!r}")
    return float(value)


def _names(file: str, key: str, value: Any, known: Collection[str], what: str) -> tuple[str, ...]:
    if not isinstance(value, list) or not value:
        raise ConfigError(file, key, f"expected a non-empty list of {what} names, got {kind_of(value)} {value!r}")
    for name in value:
        if not isinstance(name, str):
            raise ConfigError(file, key, f"expected {what} names as strings, got {kind_of(name)} {name!r}")
        if name not in known:
            raise ConfigError(file, key, f"unknown {what} {name!r} (known: {', '.join(sorted(known))})")
    duplicates = sorted({name for name in value if value.count(name) > 1})
    if duplicates:
        raise ConfigError(file, key, f"expected each {what} once, got {', '.join(duplicates)} more than once")
    return tuple(value)


def config_from_mapping(
    data: Mapping[str, Any],
    file: str = "<memory>",
    *,
    known_conditions: Collection[str] | None = None,
    known_tasks: Collection[str] | None = None,
    known_questionnaires: Collection[str] | None = None,
) -> StudyConfig:
    """Check the ``[study]`` table's fields and build the configuration (missing fields take defaults).

    ``known_conditions`` extends the paper's five conditions (pass
    ``learner.CONDITIONS`` from the entry point); ``known_tasks`` replaces the
    default task names; ``known_questionnaires`` defaults to the built-in instruments.
    """
    unknown_top = sorted(set(data) - {"study"})
    if unknown_top:
        raise ConfigError(file, unknown_top[0], "unknown table (the file holds one [study] table)")
    if "study" not in data:
        raise ConfigError(file, "study", "missing (required): the file must hold a [study] table")
    study = data["study"]
    if not isinstance(study, Mapping):
        raise ConfigError(file, "study", f"expected a table, got {kind_of(study)}")
    unknown = sorted(set(study) - set(FIELD_NAMES))
    if unknown:
        raise ConfigError(file, f"study.{unknown[0]}", f"unknown field (known fields: {', '.join(FIELD_NAMES)})")

    conditions_known = DEFAULT_CONDITIONS | frozenset(known_conditions or ())
    tasks_known = frozenset(known_tasks) if known_tasks is not None else DEFAULT_TASKS
    if known_questionnaires is None:
        from questionnaires import InstrumentLibrary

        known_questionnaires = InstrumentLibrary.builtin().ids()
    defaults = default_config()
    values: dict[str, Any] = {}

    def key(name: str) -> str:
        return f"study.{name}"

    name = study.get("name", defaults.name)
    if not isinstance(name, str) or not name.strip():
        raise ConfigError(file, key("name"), f"expected a non-empty string, got {kind_of(name)} {name!r}")
    values["name"] = name
    seed = study.get("seed", defaults.seed)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ConfigError(file, key("seed"), f"expected a non-negative integer, got {kind_of(seed)} {seed!r}")
    values["seed"] = seed
    values["conditions"] = _names(
        file, key("conditions"), study.get("conditions", list(defaults.conditions)), conditions_known, "condition"
    )
    task = study.get("task", defaults.task)
    if not isinstance(task, str) or task not in tasks_known:
        raise ConfigError(file, key("task"), f"unknown task {task!r} (known: {', '.join(sorted(tasks_known))})")
    values["task"] = task
    values["practice_minutes"] = _number(
        file, key("practice_minutes"), study.get("practice_minutes", defaults.practice_minutes), minimum=0, strict=False
    )
    values["session_minutes"] = _number(
        file, key("session_minutes"), study.get("session_minutes", defaults.session_minutes), minimum=0, strict=True
    )
    values["questionnaires"] = _names(
        file,
        key("questionnaires"),
        study.get("questionnaires", list(defaults.questionnaires)),
        known_questionnaires,
        "questionnaire",
    )
    values["break_minutes"] = _number(
        file, key("break_minutes"), study.get("break_minutes", defaults.break_minutes), minimum=0, strict=False
    )
    rate = study.get("decision_rate_hz")
    values["decision_rate_hz"] = (
        None if rate is None else _number(file, key("decision_rate_hz"), rate, minimum=0, strict=True)
    )
    return StudyConfig(**values)


def parse_config(text: str, file: str = "<memory>", **known: Collection[str] | None) -> StudyConfig:
    """Parse the TOML text of a study configuration (see ``config_from_mapping`` for ``known``)."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise ConfigError(file, "<syntax>", f"not valid TOML: {error}") from error
    return config_from_mapping(data, file, **known)


def load_config(path: str | Path, **known: Collection[str] | None) -> StudyConfig:
    """Read and check a study configuration file."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as error:
        raise ConfigError(str(path), "<file>", f"cannot be read: {error.strerror or error}") from error
    return parse_config(text, str(path), **known)


def _toml_value(value: Any) -> str:
    if isinstance(value, tuple | list):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, str):
        return json.dumps(value)  # a JSON string is a valid TOML basic string
    if isinstance(value, float) and value.is_integer():
        return str(int(value))
    return repr(value)


def config_to_toml(config: StudyConfig) -> str:
    """The configuration as a ``[study]`` TOML table that ``parse_config`` reads back unchanged."""
    lines = ["# ICREATe user study configuration (read by study_protocol.load_config).", "[study]"]
    for name in FIELD_NAMES:
        value = getattr(config, name)
        if value is None:
            lines.append(f"# {name} = ...  (omitted: use the task's own rate)")
        else:
            lines.append(f"{name} = {_toml_value(value)}")
    return "\n".join(lines) + "\n"


def write_config(config: StudyConfig, path: str | Path) -> Path:
    """Write ``config`` to a new file; an existing file is never overwritten (``FileExistsError``)."""
    path = Path(path)
    with path.open("x", encoding="utf-8") as handle:
        handle.write(config_to_toml(config))
    return path


def write_default_config(path: str | Path) -> Path:
    """Write the default configuration to a new file for the experimenter to edit."""
    return write_config(default_config(), path)


def config_as_dict(config: StudyConfig) -> dict[str, Any]:
    """The fields as plain JSON-ready values (tuples become lists)."""
    return {name: list(v) if isinstance(v, tuple) else v for name, v in asdict(config).items()}


def config_hash(config: StudyConfig) -> str:
    """SHA-256 of the canonical JSON of the fields: equal configurations hash equal."""
    canonical = json.dumps(config_as_dict(config), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(canonical.encode("utf-8")).hexdigest()


def check_config(config: StudyConfig, file: str = "<memory>", **known: Collection[str] | None) -> StudyConfig:
    """Apply the file checks to a configuration built in code (e.g. ``replace(default_config(), ...)``)."""
    data = {name: value for name, value in config_as_dict(config).items() if value is not None}
    return config_from_mapping({"study": data}, file, **known)
