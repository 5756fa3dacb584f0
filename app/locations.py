"""Where studies live, and opening or creating a study's store with its configuration.

With no arguments ``icreate study`` uses the embedded default: the paper's study
configuration in ``studies/default.toml`` and its store ``studies/default.sqlite``
(relative to the working directory), each created if missing, so a newcomer's
one command opens the study app. A scripted run (``--script``) uses the same
configuration with its own store, ``studies/dry-run.sqlite``, and is refused the
default store: the default study only ever holds people.

A store keeps the configuration it was created with; a configuration file given
for an existing store must be the same study (same configuration hash), so that
every participant of a study runs the same protocol.

Nothing is written before a start is accepted: an existing store is first opened
read-only, for the configuration and the caller's ``check`` (the participant
asked for, the task); only then is it opened for writing, which records
``store_opened`` and marks the sessions a crash left running as interrupted. A new
study's store and default configuration file are created after the check.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from app.errors import SetupError
from data import ParticipantRecord, StudyStore
from learner import CONDITIONS, LEARNER_PROFILES
from study_protocol import StudyConfig, check_config, config_hash, default_config, load_config, write_config
from tasks import TASKS

STUDY_DIRECTORY = Path("studies")
DEFAULT_CONFIG = STUDY_DIRECTORY / "default.toml"
DEFAULT_STORE = STUDY_DIRECTORY / "default.sqlite"
DRY_RUN_STORE = STUDY_DIRECTORY / "dry-run.sqlite"
"""Where scripted runs go by default: the default study's configuration, never its people's store."""
PLAY_STORE = STUDY_DIRECTORY / "play.sqlite"


def study_store_path(store_path: Path | None, kind: str) -> Path:
    """The store a run of ``kind`` uses: the one given, else the default study's (``DRY_RUN_STORE`` for a script).

    A scripted participant is refused the default study's store (``SetupError``): a
    dry run of the README's first command never puts anyone there.
    """
    if store_path is None:
        return DRY_RUN_STORE if kind == "scripted" else DEFAULT_STORE
    path = Path(store_path)
    if kind == "scripted" and path.resolve() == DEFAULT_STORE.resolve():
        raise SetupError(
            f"{path} is the default study's store, which takes people only; a scripted run goes to "
            f"{DRY_RUN_STORE} (the default with --script) or another --store"
        )
    return path


def check_store_folder(path: Path) -> None:
    """Refuse (``SetupError``) a new store in a folder that does not exist, except the app's own ``studies/``.

    A mistyped folder would otherwise become a new study somewhere unexpected; the
    default folder is created, as a newcomer's first command needs it.
    """
    folder = Path(path).parent
    if folder.is_dir() or folder == STUDY_DIRECTORY:
        return
    what = "is not a folder" if folder.exists() else "does not exist"
    raise SetupError(
        f"cannot create the store {path}: the folder {folder} {what}; create it first (mkdir -p {folder}) "
        "or give a --store path in an existing folder"
    )


def known_names() -> dict[str, frozenset[str]]:
    """The condition, task and learner-profile names a configuration may use (from the learner and tasks packages)."""
    return {
        "known_conditions": frozenset(CONDITIONS),
        "known_tasks": frozenset(TASKS),
        "known_profiles": frozenset(LEARNER_PROFILES),
    }


def read_config(path: Path) -> StudyConfig:
    """A study configuration file, checked against the real condition and task names."""
    return load_config(path, **known_names())


def _config_or_default(path: Path) -> tuple[StudyConfig, bool]:
    """The configuration at ``path``, or the paper's defaults (checked) when the file is missing; (config, missing)."""
    if path.exists():
        return read_config(path), False
    return check_config(default_config(), str(path), **known_names()), True


def _write_default_config(config: StudyConfig, path: Path) -> StudyConfig:
    path.parent.mkdir(parents=True, exist_ok=True)
    write_config(config, path)
    return read_config(path)


def ensure_default_config(path: Path = DEFAULT_CONFIG) -> tuple[StudyConfig, bool]:
    """The configuration at ``path``, written from the paper's defaults first if missing; (config, created)."""
    config, missing = _config_or_default(path)
    return (_write_default_config(config, path) if missing else config), missing


StartCheck = Callable[[Path, StudyConfig, tuple[ParticipantRecord, ...]], None]
"""Refuses a start by raising, given the store's path, the study's configuration and its participants (none
for a new study); it runs before anything is written."""


@dataclass(frozen=True)
class OpenedStudy:
    """A store open for writing, with its configuration."""

    store: StudyStore
    config: StudyConfig
    created_store: bool
    config_path: Path | None
    """The configuration file used (None when an existing store's own configuration was used)."""
    created_config: bool


def _stored_study_config(reader: StudyStore, config: StudyConfig | None, config_path: Path | None) -> StudyConfig:
    """The configuration of the store open in ``reader``, which ``config`` (if given) must equal."""
    stored = reader.config
    if stored is None:
        raise SetupError(
            f"{reader.path} is a store of simulated-teacher runs, not of a user study; give another --store"
        )
    if config is not None and config_hash(config) != config_hash(stored):
        raise SetupError(
            f"the configuration {config_path} differs from the one {reader.path} was created with "
            f"(stored: task {stored.task}, conditions {list(stored.conditions)}, {stored.session_minutes} min "
            f"sessions); a study keeps its configuration: use a new --store for a new configuration"
        )
    return stored


def open_study(
    store_path: Path | None,
    config_path: Path | None,
    *,
    app_metadata: dict[str, str],
    check: StartCheck | None = None,
) -> OpenedStudy:
    """Open the study's store for writing, creating it (and the default configuration) when missing.

    - existing store, no configuration file: the store's own configuration;
    - existing store and a configuration file: they must be the same study;
    - new store: the configuration file given, else the default one (created if missing).

    These rules and ``check`` are applied before anything is written (on a
    read-only open of an existing store), so a refused start changes no file.
    """
    store_path = Path(store_path) if store_path is not None else DEFAULT_STORE
    config = None
    if config_path is not None:
        config = read_config(Path(config_path))
    if store_path.exists():
        with StudyStore.open(store_path, read_only=True) as reader:
            stored = _stored_study_config(reader, config, config_path)
            if check is not None:
                check(store_path, stored, reader.participants())
        return OpenedStudy(StudyStore.open(store_path), stored, False, config_path, False)
    missing = False
    if config is None:
        same_study = store_path in (DEFAULT_STORE, DRY_RUN_STORE)  # a dry run rehearses the default study
        config_path = DEFAULT_CONFIG if same_study else store_path.with_suffix(".toml")
        config, missing = _config_or_default(config_path)
    check_store_folder(store_path)
    if check is not None:
        check(store_path, config, ())
    if missing:
        config = _write_default_config(config, config_path)
    store_path.parent.mkdir(parents=True, exist_ok=True)
    store = StudyStore.create(store_path, config, metadata=app_metadata)
    return OpenedStudy(store, config, True, config_path, missing)
