"""What produced a store: package version, git commit (if available), configuration hash, platform."""

from __future__ import annotations

import platform
import sqlite3
import subprocess
import sys
from importlib import metadata
from pathlib import Path

from study_protocol import StudyConfig, config_hash

PACKAGE = "icreate"


def package_version() -> str:
    """The installed version of the project, or "unknown" when it is not installed."""
    try:
        return metadata.version(PACKAGE)
    except metadata.PackageNotFoundError:
        return "unknown"


def git_commit(directory: str | Path | None = None) -> str | None:
    """The commit checked out in ``directory`` (default: this source tree), or None outside git."""
    where = Path(directory) if directory is not None else Path(__file__).resolve().parent
    try:
        result = subprocess.run(
            ["git", "-C", str(where), "rev-parse", "HEAD"], capture_output=True, text=True, timeout=5, check=False
        )
    except (OSError, subprocess.SubprocessError):
        return None
    commit = result.stdout.strip()
    return commit if result.returncode == 0 and len(commit) == 40 else None


def store_metadata(config: StudyConfig | None) -> dict[str, str]:
    """The metadata rows written when a store is created."""
    rows = {
        "package_version": package_version(),
        "git_commit": git_commit() or "",
        "python_version": sys.version.split()[0],
        "sqlite_version": sqlite3.sqlite_version,
        "platform": platform.platform(),
    }
    if config is not None:
        rows["config_hash"] = config_hash(config)
    return rows
