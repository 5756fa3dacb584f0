"""Read instrument data files (TOML or JSON) into frozen ``Instrument`` values, with schema checks.

File layout (``schema = 1``): top-level ``id``, ``version``, ``title``, ``source``,
``instructions``, ``stem``; a default ``[response]`` (``kind`` = ``"likert"`` with
``n_boxes`` and ``labelled``, ``"tick_scale"`` with ``minimum``/``maximum``/``step``,
or ``"bipolar"`` with ``n_boxes`` and ``mirrored``); optional ``[defaults]`` anchors;
``[[items]]`` with ``id``, ``text``, ``label``, anchors, a ``response`` table that
overrides fields of the default response, and the name of a ``transform``;
``[scoring.transforms]`` (name -> ``{factor, offset}``) and ``[[scoring.subscales]]``
(``id``, ``label``, ``items``, ``aggregate`` = sum | mean, ``multiplier``, ``range``).

The forms a study needs beside the rating scales use four more response kinds
(anchors are optional for them, and ``[scoring]`` may be left out when nothing is scored):

- ``"single_choice"`` with ``options`` = a list of at least two distinct labels;
- ``"number"`` with integer ``minimum`` < ``maximum``;
- ``"free_text"`` with ``max_length`` (1-5000, default 500), ``optional`` (may be
  left empty) and ``decline_label`` (e.g. "Prefer not to say"); never scored;
- ``"ranking"`` with either ``options`` = a list of ``{id, label}`` tables or
  ``options_from = "conditions"`` (filled at run time); never scored by a subscale.

Every problem raises ``InstrumentFileError`` naming the file and the field, e.g.
``sus-1.toml: field 'items[3].transform': unknown transform 'postive'``. The
declared range of each subscale must equal the range its items can produce, so a
miscoded transform is caught when the file is loaded rather than in the results.
"""

from __future__ import annotations

import json
import tomllib
from collections.abc import Mapping
from dataclasses import replace
from pathlib import Path
from typing import Any

from common.checks import kind_of
from questionnaires.errors import InstrumentFileError
from questionnaires.instrument import (
    IDENTITY,
    INTEGER_KINDS,
    RANKING_SOURCES,
    RESPONSE_KINDS,
    SCALE_KINDS,
    BipolarResponse,
    FreeTextResponse,
    Instrument,
    Item,
    ItemTransform,
    LikertResponse,
    NumberResponse,
    RankingResponse,
    RankOption,
    Response,
    SingleChoiceResponse,
    Subscale,
    TickScaleResponse,
)
from questionnaires.scoring import score_bounds

SCHEMA_VERSION = 1
_MISSING = object()
MAX_TEXT_LENGTH = 5000


class _Table:
    """A view of one table of the file that hands out checked fields and rejects unknown ones."""

    def __init__(self, data: Any, where: str, file: str) -> None:
        if not isinstance(data, Mapping):
            raise InstrumentFileError(file, where or "<top level>", f"expected a table, got {kind_of(data)}")
        self.data = data
        self.where = where
        self.file = file
        self.used: set[str] = set()

    def path(self, key: str) -> str:
        return f"{self.where}.{key}" if self.where else key

    def error(self, key: str, problem: str) -> InstrumentFileError:
        return InstrumentFileError(self.file, self.path(key), problem)

    def get(self, key: str, kind: type | tuple[type, ...], default: Any = _MISSING) -> Any:
        self.used.add(key)
        if key not in self.data:
            if default is _MISSING:
                raise self.error(key, "missing (required)")
            return default
        value = self.data[key]
        if isinstance(value, bool) and bool not in _as_tuple(kind):
            raise self.error(key, f"expected {_names(kind)}, got {value!r}")
        if not isinstance(value, kind):
            raise self.error(key, f"expected {_names(kind)}, got {kind_of(value)} {value!r}")
        return value

    def text(self, key: str, default: Any = _MISSING, *, non_empty: bool = False) -> str:
        value = self.get(key, str, default)
        if non_empty and not value.strip():
            raise self.error(key, "expected a non-empty string, got an empty one")
        return value

    def table(self, key: str, default: Any = _MISSING) -> _Table:
        value = self.get(key, dict, default)
        return _Table(value, self.path(key), self.file)

    def tables(self, key: str) -> list[_Table]:
        value = self.get(key, list)
        if not value:
            raise self.error(key, "expected at least one entry, got none")
        return [_Table(entry, f"{self.path(key)}[{i}]", self.file) for i, entry in enumerate(value)]

    def done(self) -> None:
        unknown = sorted(set(self.data) - self.used)
        if unknown:
            raise self.error(unknown[0], f"unknown field (known fields: {', '.join(sorted(self.used))})")


def _as_tuple(kind: type | tuple[type, ...]) -> tuple[type, ...]:
    return kind if isinstance(kind, tuple) else (kind,)


def _names(kind: type | tuple[type, ...]) -> str:
    words = {
        str: "a string",
        int: "an integer",
        float: "a number",
        bool: "true or false",
        dict: "a table",
        list: "a list",
    }
    return " or ".join(words.get(k, k.__name__) for k in _as_tuple(kind))


def _positive_int(table: _Table, key: str, default: Any = _MISSING, minimum: int = 1) -> int:
    value = table.get(key, int, default)
    if value < minimum:
        raise table.error(key, f"expected an integer >= {minimum}, got {value}")
    return value


def _response(fields: Mapping[str, Any], where: str, file: str) -> Response:
    table = _Table(fields, where, file)
    kind = table.text("kind")
    if kind not in RESPONSE_KINDS:
        raise table.error("kind", f"expected one of {', '.join(sorted(RESPONSE_KINDS))}, got {kind!r}")
    response: Response
    if kind == LikertResponse.kind:
        n_boxes = _positive_int(table, "n_boxes", minimum=2)
        labelled = table.get("labelled", list, ["left", "right"])
        for end in labelled:
            if end not in ("left", "right"):
                raise table.error("labelled", f"expected a list of 'left' and/or 'right', got {end!r}")
        response = LikertResponse(n_boxes=n_boxes, labelled=tuple(labelled))
    elif kind == TickScaleResponse.kind:
        minimum = table.get("minimum", int, 0)
        maximum = table.get("maximum", int, 100)
        step = _positive_int(table, "step", 5)
        if maximum <= minimum or (maximum - minimum) % step:
            raise table.error(
                "maximum",
                f"expected maximum > minimum with (maximum - minimum) a multiple of step {step}, "
                f"got minimum {minimum}, maximum {maximum}",
            )
        response = TickScaleResponse(minimum=minimum, maximum=maximum, step=step)
    elif kind == BipolarResponse.kind:
        response = BipolarResponse(
            n_boxes=_positive_int(table, "n_boxes", 5, minimum=2), mirrored=table.get("mirrored", bool, False)
        )
    elif kind == SingleChoiceResponse.kind:
        response = SingleChoiceResponse(options=_labels(table, "options"))
    elif kind == NumberResponse.kind:
        minimum, maximum = table.get("minimum", int), table.get("maximum", int)
        if maximum <= minimum:
            raise table.error("maximum", f"expected maximum > minimum, got minimum {minimum}, maximum {maximum}")
        response = NumberResponse(minimum=minimum, maximum=maximum)
    elif kind == FreeTextResponse.kind:
        max_length = table.get("max_length", int, 500)
        if not 1 <= max_length <= MAX_TEXT_LENGTH:
            raise table.error("max_length", f"expected an integer between 1 and {MAX_TEXT_LENGTH}, got {max_length}")
        response = FreeTextResponse(
            max_length=max_length,
            optional=table.get("optional", bool, False),
            decline_label=table.text("decline_label", ""),
        )
    else:
        response = _ranking(table)
    table.done()
    return response


def _labels(table: _Table, key: str) -> tuple[str, ...]:
    """A list of at least two distinct, non-empty labels."""
    labels = table.get(key, list)
    if len(labels) < 2 or not all(isinstance(label, str) and label.strip() for label in labels):
        raise table.error(key, f"expected a list of at least two non-empty labels, got {labels!r}")
    if len(set(labels)) != len(labels):
        raise table.error(key, f"expected distinct labels, got {labels!r}")
    return tuple(labels)


def _ranking(table: _Table) -> RankingResponse:
    """A ranking's options: named in the file, or filled at run time (``options_from``), not both."""
    source = table.text("options_from", "")
    entries = table.get("options", list, [])
    if bool(source) == bool(entries):
        raise table.error(
            "options", "expected either options (a list of {id, label}) or options_from, exactly one of them"
        )
    if source:
        if source not in RANKING_SOURCES:
            raise table.error("options_from", f"expected one of {', '.join(RANKING_SOURCES)}, got {source!r}")
        return RankingResponse(options_from=source)
    options = []
    for index, entry in enumerate(entries):
        option = _Table(entry, table.path(f"options[{index}]"), table.file)
        options.append(RankOption(option.text("id", non_empty=True), option.text("label", non_empty=True)))
        option.done()
    ids = [option.id for option in options]
    if len(options) < 2 or len(set(ids)) != len(ids):
        raise table.error("options", f"expected at least two options with distinct ids, got {ids}")
    return RankingResponse(options=tuple(options))


def _transforms(scoring: _Table) -> dict[str, ItemTransform]:
    transforms = {IDENTITY.name: IDENTITY}
    table = scoring.table("transforms", {})
    for name in table.data:
        entry = table.table(name)
        factor = entry.get("factor", (int, float))
        offset = entry.get("offset", (int, float), 0)
        entry.done()
        transforms[name] = ItemTransform(name, float(factor), float(offset))
    table.done()
    return transforms


def _item(
    table: _Table,
    number: int,
    default_response: Mapping[str, Any],
    defaults: Mapping[str, str],
    transforms: Mapping[str, ItemTransform],
) -> Item:
    item_id = table.text("id", non_empty=True)
    overrides = table.get("response", dict, {})
    # An item of another kind replaces the default response; one of the same kind overrides its fields.
    same_kind = overrides.get("kind", default_response.get("kind")) == default_response.get("kind")
    merged = {**default_response, **overrides} if same_kind else dict(overrides)
    if not merged:
        raise table.error("response", "missing: neither the item nor the file's [response] gives one")
    response = _response(merged, table.path("response"), table.file)
    transform_name = table.text("transform", IDENTITY.name)
    if transform_name not in transforms:
        raise table.error(
            "transform", f"unknown transform {transform_name!r} (defined: {', '.join(sorted(transforms))})"
        )
    text = table.text("text", "")
    if not text.strip() and not isinstance(response, BipolarResponse):
        raise table.error("text", f"expected a non-empty string for a {response.kind} item, got none")
    scale = response.kind in SCALE_KINDS  # the rating scales need both anchors; the other kinds may have none
    if not scale and transform_name != IDENTITY.name and response.kind not in INTEGER_KINDS:
        raise table.error("transform", f"a {response.kind} item has no score, so no transform; got {transform_name!r}")
    item = Item(
        id=item_id,
        number=number,
        text=text,
        left_anchor=table.text("left_anchor", defaults.get("left_anchor", _MISSING if scale else ""), non_empty=scale),
        right_anchor=table.text(
            "right_anchor", defaults.get("right_anchor", _MISSING if scale else ""), non_empty=scale
        ),
        response=response,
        transform=transforms[transform_name],
        label=table.text("label", ""),
    )
    table.done()
    return item


def _subscale(table: _Table, items: Mapping[str, Item]) -> Subscale:
    subscale_id = table.text("id", non_empty=True)
    item_ids = table.get("items", list)
    if not item_ids:
        raise table.error("items", "expected at least one item id, got none")
    for item_id in item_ids:
        if item_id not in items:
            raise table.error("items", f"unknown item {item_id!r} (items: {', '.join(items)})")
        if items[item_id].kind not in INTEGER_KINDS:
            raise table.error("items", f"item {item_id!r} is a {items[item_id].kind} item, which has no score")
    if len(set(item_ids)) != len(item_ids):
        raise table.error("items", f"expected distinct item ids, got {item_ids}")
    aggregate = table.text("aggregate")
    if aggregate not in ("sum", "mean"):
        raise table.error("aggregate", f"expected 'sum' or 'mean', got {aggregate!r}")
    declared = table.get("range", list)
    if len(declared) != 2 or not all(isinstance(v, int | float) and not isinstance(v, bool) for v in declared):
        raise table.error("range", f"expected [lowest, highest] as two numbers, got {declared!r}")
    subscale = Subscale(
        id=subscale_id,
        label=table.text("label", subscale_id),
        items=tuple(item_ids),
        aggregate=aggregate,
        multiplier=float(table.get("multiplier", (int, float), 1.0)),
        range=(float(declared[0]), float(declared[1])),
    )
    table.done()
    produced = score_bounds(subscale, items)
    if produced != subscale.range:
        raise table.error(
            "range",
            f"the items and transforms produce scores from {produced[0]:g} to {produced[1]:g}, "
            f"but the file declares {declared[0]:g} to {declared[1]:g} (a miscoded transform?)",
        )
    return subscale


def instrument_from_mapping(data: Mapping[str, Any], file: str = "<memory>") -> Instrument:
    """Build an ``Instrument`` from the parsed content of a data file, checking every field."""
    top = _Table(data, "", file)
    schema = top.get("schema", int)
    if schema != SCHEMA_VERSION:
        raise top.error("schema", f"expected schema {SCHEMA_VERSION}, got {schema}")
    instrument_id = top.text("id", non_empty=True)
    version = top.text("version", non_empty=True)
    for key, value in (("id", instrument_id), ("version", version)):
        if not all(c.isalnum() or c in "_." for c in value):
            raise top.error(key, f"expected letters, digits, '_' or '.', got {value!r}")
    default_response = dict(top.get("response", dict, {}))
    defaults = top.table("defaults", {})
    anchors = {key: defaults.text(key) for key in ("left_anchor", "right_anchor") if key in defaults.data}
    defaults.done()
    scoring = top.table("scoring", {})
    transforms = _transforms(scoring)
    items = [
        _item(entry, number, default_response, anchors, transforms)
        for number, entry in enumerate(top.tables("items"), start=1)
    ]
    by_id: dict[str, Item] = {}
    for item in items:
        if item.id in by_id:
            raise InstrumentFileError(file, f"items[{item.number - 1}].id", f"duplicate item id {item.id!r}")
        by_id[item.id] = item
    subscales = (
        [_subscale(entry, by_id) for entry in scoring.tables("subscales")] if "subscales" in scoring.data else []
    )
    if len({s.id for s in subscales}) != len(subscales):
        raise scoring.error("subscales", f"expected distinct subscale ids, got {[s.id for s in subscales]}")
    scoring.done()
    instrument = Instrument(
        id=instrument_id,
        version=version,
        title=top.text("title", non_empty=True),
        source=top.text("source", ""),
        instructions=top.text("instructions", ""),
        stem=top.text("stem", ""),
        items=tuple(items),
        subscales=tuple(subscales),
        file=file,
    )
    top.done()
    return instrument


def parse_instrument(text: str, file: str = "<memory>", source_format: str = "toml") -> Instrument:
    """Parse the text of a data file (``source_format`` ``"toml"`` or ``"json"``)."""
    try:
        if source_format == "toml":
            data = tomllib.loads(text)
        elif source_format == "json":
            data = json.loads(text)
        else:
            raise InstrumentFileError(file, "<format>", f"expected 'toml' or 'json', got {source_format!r}")
    except (tomllib.TOMLDecodeError, json.JSONDecodeError) as error:
        raise InstrumentFileError(file, "<syntax>", f"not valid {source_format.upper()}: {error}") from error
    return replace(instrument_from_mapping(data, file), source_text=text, source_format=source_format)


def load_instrument(path: str | Path) -> Instrument:
    """Read one ``<id>-<version>.toml`` (or ``.json``) file; its name must match its id and version."""
    path = Path(path)
    source_format = {".toml": "toml", ".json": "json"}.get(path.suffix)
    if source_format is None:
        raise InstrumentFileError(str(path), "<file name>", f"expected a .toml or .json file, got {path.name!r}")
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as error:
        raise InstrumentFileError(str(path), "<file>", f"cannot be read: {error.strerror or error}") from error
    instrument = parse_instrument(text, str(path), source_format)
    if path.stem != instrument.key:
        raise InstrumentFileError(
            str(path),
            "id",
            f"the file must be named {instrument.key}{path.suffix} after its id and version, got {path.name!r}",
        )
    return instrument
