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
    decision_rate_hz = 15
    update_interval_s = 10
    learner_profile = "calibrated-skiing"
    paired_seeds = true
    forms = { after_consent = [], before_practice = ["demographics"], after_session = ["session_comment"], end = ["ranking", "open_question"] }

``decision_rate_hz`` is the agent's decisions per second (omitted: the task's own
rate for people). ``update_interval_s`` is the session time between the starts of
the agent's updates within an episode (omitted: updates at episode ends only; a
Skiing episode lasts about a minute, so a ten-minute session would learn 6-9
times). ``learner_profile`` names the learner's settings (the learner's
``LEARNER_PROFILES``: "regularised", the defaults; "expressive", without the
L2 penalty; "calibrated-skiing", the expressive learner with the query thresholds
calibrated for this study's setting on Skiing, reproduction protocol version 2's choice;
omitted: "regularised"). ``paired_seeds`` gives each participant one session seed
for all conditions (the same agent, the same games, the same final evaluation), so
that a difference between two of a participant's conditions is the conditions'
and not the seeds' (omitted: false, a seed per condition as before).

``forms`` places the study's other forms (instrument ids, in order) at four
positions of the plan (``FORM_POSITIONS``): after the consent, before the
practice (after the instructions), after each session (after its
questionnaires) and at the end. A file without ``forms`` (written before forms
existed) runs none, so a store made from it keeps its plan; the defaults (and so
a newly written default file) run the four forms above. A ranking of the
conditions runs only at the end, when every condition has been met.

The learning settings follow the same rule: the defaults (and so a newly written
default file) are the values above, but a file without ``decision_rate_hz``,
``update_interval_s``, ``learner_profile`` or ``paired_seeds`` (written before they
existed) keeps the behaviour of then: the task's rate, updates at episode ends only,
the regularised learner, a seed per condition. Such a file's configuration also hashes
as it did then (``config_hash`` leaves the later fields out while they hold the values
of a file without them), so an existing store keeps its configuration hash.

Condition, task and learner-profile names are checked against sets the caller
injects (the learner and tasks packages own the real lists; this package must
not import them, so the defaults below are the paper's and the learner's names).
"""

from __future__ import annotations

import hashlib
import json
import math
import tomllib
from collections.abc import Collection, Mapping
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from types import MappingProxyType
from typing import Any

from common.checks import kind_of
from study_protocol.errors import ConfigError

PAPER_CONDITIONS = ("PL", "EQ", "AQ", "EAQ", "EAQPR")
"""The five systems of the user study (Sect. 4.1.2), in the paper's order."""
DEFAULT_CONDITIONS = frozenset(PAPER_CONDITIONS)
DEFAULT_TASKS = frozenset({"cartpole", "skiing", "pong", "enduro"})
DEFAULT_QUESTIONNAIRES = ("sus", "tlx", "acceptance")
DEFAULT_SEED = 20240611
DEFAULT_PROFILES = frozenset({"regularised", "expressive", "calibrated-skiing"})
"""The learner's profile names (``learner.LEARNER_PROFILES``; the entry point injects the real set)."""
LEGACY_VALUES: Mapping[str, Any] = MappingProxyType(
    {"decision_rate_hz": None, "update_interval_s": None, "learner_profile": "regularised", "paired_seeds": False}
)
"""What a file without these keys (written before they existed) runs: the task's rate, updates at
episode ends only, the regularised learner (the defaults of a new study differ, see ``StudyConfig``)."""
FIELDS_ADDED_LATER = ("update_interval_s", "learner_profile", "paired_seeds")
"""Fields added after stores existed: ``config_hash`` includes them only when they differ from
``LEGACY_VALUES``, so the configuration of an existing store hashes as it did when it was created."""
FORM_POSITIONS = ("after_consent", "before_practice", "after_session", "end")
"""Where in the plan a form may run (see ``FormPlan``)."""


@dataclass(frozen=True, slots=True)
class FormPlan:
    """Which forms (instrument ids, in order) run where in every participant's plan."""

    after_consent: tuple[str, ...] = ()
    """Right after the consent, before the instructions."""
    before_practice: tuple[str, ...] = ()
    """After the instructions, before the practice (before the first session when there is no practice)."""
    after_session: tuple[str, ...] = ()
    """After each teaching session's questionnaires, about that session's condition."""
    end: tuple[str, ...] = ()
    """After the last session, before the end screen."""

    def at(self, position: str) -> tuple[str, ...]:
        """The forms of ``position`` (one of ``FORM_POSITIONS``)."""
        if position not in FORM_POSITIONS:
            raise ValueError(f"unknown form position {position!r} (known: {', '.join(FORM_POSITIONS)})")
        return getattr(self, position)

    @property
    def all(self) -> tuple[str, ...]:
        """Every form of the plan, by position."""
        return tuple(form for position in FORM_POSITIONS for form in self.at(position))


NO_FORMS = FormPlan()
"""What a configuration file without ``forms`` runs: none (the plan of stores made before forms existed)."""
DEFAULT_FORMS = FormPlan(
    before_practice=("demographics",),
    after_session=("session_comment",),
    end=("ranking", "open_question"),
)
"""The forms of a new study: demographics and prior experience, a comment after each session, the final
ranking of the conditions and an open question."""
RANKING_POSITIONS = ("end",)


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
    decision_rate_hz: float | None = 15.0
    """Agent decisions per second; None keeps the task's own rate (a file without it: None)."""
    update_interval_s: float | None = 10.0
    """Seconds of session time between the starts of the agent's updates within an episode; None updates at
    episode ends only (a file without it: None)."""
    learner_profile: str = "calibrated-skiing"
    """The learner's settings by name (``learner.LEARNER_PROFILES``), with the app's ``--learner`` overrides on
    top (a file without it: "regularised", the learner's defaults)."""
    paired_seeds: bool = True
    """One session seed per participant for all its conditions (``study_protocol.participants``): the same agent
    initialisation, games and final evaluation in every condition (a file without it: False, a seed per condition)."""
    forms: FormPlan = DEFAULT_FORMS
    """The other forms and where they run (a file without ``forms`` runs none: ``NO_FORMS``)."""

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
    known_forms: Collection[str] | None = None,
    known_profiles: Collection[str] | None = None,
) -> StudyConfig:
    """Check the ``[study]`` table's fields and build the configuration (missing fields take defaults).

    ``known_conditions`` extends the paper's five conditions (pass
    ``learner.CONDITIONS`` from the entry point); ``known_tasks`` replaces the
    default task names and ``known_profiles`` the default learner-profile names
    (pass ``learner.LEARNER_PROFILES``); ``known_questionnaires`` defaults to the
    built-in scored instruments and ``known_forms`` to every built-in one. A
    missing ``forms`` table means no forms, and a missing ``decision_rate_hz``,
    ``update_interval_s`` or ``learner_profile`` the values of a file written
    before they existed (``LEGACY_VALUES``; see the module docstring).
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

        library = InstrumentLibrary.builtin()  # the scored ones; the other forms go under ``forms``
        known_questionnaires = frozenset(i for i in library.ids() if library.get(i).scored)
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
    for name in ("decision_rate_hz", "update_interval_s"):  # absent: LEGACY_VALUES (None), as a file of before
        number = study.get(name)
        values[name] = None if number is None else _number(file, key(name), number, minimum=0, strict=True)
    profiles_known = frozenset(known_profiles) if known_profiles is not None else DEFAULT_PROFILES
    profile = study.get("learner_profile", LEGACY_VALUES["learner_profile"])
    if "learner_profile" in study and (not isinstance(profile, str) or profile not in profiles_known):
        raise ConfigError(
            file,
            key("learner_profile"),
            f"expected a learner profile name (one of: {', '.join(sorted(profiles_known))}), "
            f"got {kind_of(profile)} {profile!r}",
        )
    values["learner_profile"] = profile
    paired = study.get("paired_seeds", LEGACY_VALUES["paired_seeds"])
    if not isinstance(paired, bool):
        raise ConfigError(file, key("paired_seeds"), f"expected true or false, got {kind_of(paired)} {paired!r}")
    values["paired_seeds"] = paired
    values["forms"] = _forms(file, key("forms"), study.get("forms"), values["questionnaires"], known_forms)
    return StudyConfig(**values)


def _forms(file: str, key: str, value: Any, questionnaires: tuple[str, ...], known: Collection[str] | None) -> FormPlan:
    """The ``forms`` table: a list of instrument ids per position; absent: no forms (``NO_FORMS``)."""
    if value is None:
        return NO_FORMS
    if not isinstance(value, Mapping):
        raise ConfigError(
            file, key, f"expected a table of positions ({', '.join(FORM_POSITIONS)}), got {kind_of(value)} {value!r}"
        )
    unknown = sorted(set(value) - set(FORM_POSITIONS))
    if unknown:
        raise ConfigError(
            file, f"{key}.{unknown[0]}", f"unknown position (known positions: {', '.join(FORM_POSITIONS)})"
        )
    library = None
    if known is None:
        from questionnaires import InstrumentLibrary

        library = InstrumentLibrary.builtin()
        known = library.ids()
    placed: dict[str, tuple[str, ...]] = {}
    for position in FORM_POSITIONS:
        names = value.get(position, [])
        if isinstance(names, list) and not names:
            placed[position] = ()
            continue
        where = f"{key}.{position}"
        placed[position] = _names(file, where, names, known, "form")
        if position == "after_session":
            both = [name for name in placed[position] if name in questionnaires]
            if both:
                raise ConfigError(
                    file,
                    where,
                    f"{', '.join(both)} runs after each session already (study.questionnaires); list it once",
                )
        if library is not None and position not in RANKING_POSITIONS:
            ranked = [name for name in placed[position] if _ranks_conditions(library.get(name))]
            if ranked:
                raise ConfigError(
                    file,
                    where,
                    f"{', '.join(ranked)} ranks the conditions met, so it runs only at "
                    f"{' or '.join(RANKING_POSITIONS)}, not at {position!r}",
                )
    return FormPlan(**placed)


def _ranks_conditions(instrument: Any) -> bool:
    return any(getattr(item.response, "options_from", "") == "conditions" for item in instrument.items)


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
    if isinstance(value, FormPlan):
        return "{ " + ", ".join(f"{p} = {_toml_value(value.at(p))}" for p in FORM_POSITIONS) + " }"
    if isinstance(value, tuple | list):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return json.dumps(value)  # a JSON string is a valid TOML basic string
    if isinstance(value, float) and value.is_integer():
        return str(int(value))
    return repr(value)


OMITTED = {"decision_rate_hz": "use the task's own rate", "update_interval_s": "update at episode ends only"}
"""What an omitted optional field means, in the comment that ``config_to_toml`` writes in its place."""


def config_to_toml(config: StudyConfig) -> str:
    """The configuration as a ``[study]`` TOML table that ``parse_config`` reads back unchanged."""
    lines = ["# ICREATe user study configuration (read by study_protocol.load_config).", "[study]"]
    for name in FIELD_NAMES:
        value = getattr(config, name)
        if value is None:
            lines.append(f"# {name} = ...  (omitted: {OMITTED[name]})")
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
    values = {name: list(v) if isinstance(v, tuple) else v for name, v in asdict(config).items()}
    values["forms"] = {position: list(config.forms.at(position)) for position in FORM_POSITIONS}
    return values


def config_hash(config: StudyConfig) -> str:
    """SHA-256 of the canonical JSON of the fields: equal configurations hash equal.

    The fields of ``FIELDS_ADDED_LATER`` are left out while they hold ``LEGACY_VALUES``
    (as in a file written before they existed), so such a configuration hashes as then.
    """
    values = config_as_dict(config)
    for name in FIELDS_ADDED_LATER:
        if values[name] == LEGACY_VALUES[name]:
            del values[name]
    canonical = json.dumps(values, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(canonical.encode("utf-8")).hexdigest()


def check_config(config: StudyConfig, file: str = "<memory>", **known: Collection[str] | None) -> StudyConfig:
    """Apply the file checks to a configuration built in code (e.g. ``replace(default_config(), ...)``)."""
    data = {name: value for name, value in config_as_dict(config).items() if value is not None}
    return config_from_mapping({"study": data}, file, **known)
