"""Collections of instruments read from data files; the built-in SUS, raw TLX and acceptance forms.

A new instrument is a new data file: drop ``<id>-<version>.toml`` (or ``.json``)
into ``questionnaires/instruments`` (or any directory given to
``InstrumentLibrary.from_directory``) and it can be looked up, drawn, validated and
scored without a code change.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from questionnaires.errors import InstrumentFileError, UnknownInstrumentError
from questionnaires.instrument import Instrument
from questionnaires.loading import load_instrument, parse_instrument

DATA_SUFFIXES = (".toml", ".json")


def version_key(version: str) -> tuple[tuple[int, int | str], ...]:
    """Order versions numerically part by part ("2" < "10", "1.2" < "1.10"), text after numbers."""
    return tuple((0, int(part)) if part.isdigit() else (1, part) for part in version.split("."))


@dataclass(frozen=True, slots=True)
class InstrumentLibrary:
    """A set of instruments, at most one per (id, version)."""

    instruments: tuple[Instrument, ...]

    def __post_init__(self) -> None:
        seen: dict[str, Instrument] = {}
        for instrument in self.instruments:
            if instrument.key in seen:
                raise InstrumentFileError(
                    instrument.file, "id", f"{instrument.key} is defined twice (also in {seen[instrument.key].file})"
                )
            seen[instrument.key] = instrument

    @classmethod
    def from_directory(cls, directory: str | Path) -> InstrumentLibrary:
        """Every ``*.toml`` and ``*.json`` instrument file of ``directory``."""
        directory = Path(directory)
        if not directory.is_dir():
            raise InstrumentFileError(str(directory), "<directory>", "expected a directory of instrument files")
        paths = sorted(p for p in directory.iterdir() if p.suffix in DATA_SUFFIXES)
        return cls(tuple(load_instrument(path) for path in paths))

    @classmethod
    def builtin(cls) -> InstrumentLibrary:
        """The instruments shipped in ``questionnaires/instruments`` (SUS, raw TLX, acceptance)."""
        return _builtin_library()

    def merged(self, other: InstrumentLibrary) -> InstrumentLibrary:
        """This library plus ``other`` (an (id, version) defined in both is an error)."""
        return InstrumentLibrary(self.instruments + other.instruments)

    def ids(self) -> frozenset[str]:
        """The instrument ids available."""
        return frozenset(instrument.id for instrument in self.instruments)

    def versions(self, instrument_id: str) -> tuple[str, ...]:
        """The versions of ``instrument_id``, oldest first."""
        found = [i.version for i in self.instruments if i.id == instrument_id]
        return tuple(sorted(found, key=version_key))

    def get(self, instrument_id: str, version: str | None = None) -> Instrument:
        """The instrument ``instrument_id`` at ``version`` (the newest version when None)."""
        versions = self.versions(instrument_id)
        if not versions:
            known = ", ".join(sorted(self.ids())) or "none"
            raise UnknownInstrumentError(f"unknown instrument {instrument_id!r} (known: {known})")
        wanted = versions[-1] if version is None else str(version)
        for instrument in self.instruments:
            if instrument.id == instrument_id and instrument.version == wanted:
                return instrument
        raise UnknownInstrumentError(
            f"instrument {instrument_id!r} has no version {wanted!r} (versions: {', '.join(versions)})"
        )


@functools.cache
def _builtin_library() -> InstrumentLibrary:
    folder = resources.files("questionnaires") / "instruments"
    instruments = []
    for entry in sorted(folder.iterdir(), key=lambda e: e.name):
        suffix = Path(entry.name).suffix
        if suffix not in DATA_SUFFIXES:
            continue
        file = f"questionnaires/instruments/{entry.name}"
        instrument = parse_instrument(entry.read_text(encoding="utf-8"), file, suffix[1:])
        if Path(entry.name).stem != instrument.key:
            raise InstrumentFileError(file, "id", f"the file must be named {instrument.key}{suffix}")
        instruments.append(instrument)
    return InstrumentLibrary(tuple(instruments))


def builtin_instrument(instrument_id: str, version: str | None = None) -> Instrument:
    """A built-in instrument (the newest version when ``version`` is None)."""
    return InstrumentLibrary.builtin().get(instrument_id, version)
