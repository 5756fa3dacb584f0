"""The form of a questionnaire as frozen data: items, anchors, response formats and scoring rule.

Everything a front end needs to draw a form (instrument id and version, title,
instructions, the stem, each item's text, its left/right anchors and response
kind) and everything the generic scorer needs (a per-item affine transform and
subscales that sum or average item scores) lives in these types. They are built
from the data files in ``questionnaires/instruments`` by ``questionnaires.loading``.

Response kinds and the answer each takes (``Answer``):

- ``likert``, ``tick_scale``, ``bipolar`` (SUS, TLX, acceptance): an int;
- ``single_choice``: an int, the 1-based position of the option chosen;
- ``number``: an int between ``minimum`` and ``maximum``;
- ``free_text``: a str (``""`` when an optional item is left empty), or None for
  "prefer not to say" where the item offers it; never scored;
- ``ranking``: a tuple of option ids in rank order (rank 1 first), each option
  exactly once; never scored by a subscale. Its options may be named in the file
  or filled at run time (``options_from = "conditions"``: the conditions the
  participant met, under the labels shown to them; ``with_ranking_options``).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import ClassVar, Literal

Aggregate = Literal["sum", "mean"]
End = Literal["left", "right"]


class _Boxes:
    """What the box responses share: the answer is a box position 1 .. ``n_boxes``."""

    __slots__ = ()
    n_boxes: int

    @property
    def values(self) -> range:
        """The answers this response accepts."""
        return range(1, self.n_boxes + 1)

    def accepts(self, value: int) -> bool:
        """Whether ``value`` (already known to be an int) is a valid answer."""
        return 1 <= value <= self.n_boxes


@dataclass(frozen=True, slots=True)
class LikertResponse(_Boxes):
    """``n_boxes`` boxes answered with their position 1 (left) .. n (right), as SUS."""

    n_boxes: int
    labelled: tuple[End, ...] = ("left", "right")
    """Which ends carry their anchor label (SUS labels only the two ends)."""

    kind: ClassVar[str] = "likert"

    def expected(self) -> str:
        """What a valid answer is, in words (for error messages)."""
        return f"an integer box position between 1 and {self.n_boxes}"


@dataclass(frozen=True, slots=True)
class TickScaleResponse:
    """A line of ticks from ``minimum`` to ``maximum`` in steps of ``step`` (TLX: 0..100 by 5)."""

    minimum: int = 0
    maximum: int = 100
    step: int = 5

    kind: ClassVar[str] = "tick_scale"

    @property
    def n_ticks(self) -> int:
        """The number of ticks drawn (21 for the TLX)."""
        return (self.maximum - self.minimum) // self.step + 1

    @property
    def values(self) -> range:
        """The answers this response accepts."""
        return range(self.minimum, self.maximum + 1, self.step)

    def expected(self) -> str:
        """What a valid answer is, in words (for error messages)."""
        return f"a multiple of {self.step} between {self.minimum} and {self.maximum}"

    def accepts(self, value: int) -> bool:
        """Whether ``value`` (already known to be an int) is a valid answer."""
        return self.minimum <= value <= self.maximum and (value - self.minimum) % self.step == 0


@dataclass(frozen=True, slots=True)
class BipolarResponse(_Boxes):
    """``n_boxes`` boxes between two opposite adjectives, answered with the box position.

    ``mirrored`` marks the items whose positive pole is on the right (acceptance
    items 3, 6 and 8), so that a form can be checked against the paper version.
    """

    n_boxes: int = 5
    mirrored: bool = False

    kind: ClassVar[str] = "bipolar"

    def expected(self) -> str:
        """What a valid answer is, in words (for error messages)."""
        return f"a box position between 1 (left) and {self.n_boxes} (right)"


@dataclass(frozen=True, slots=True)
class SingleChoiceResponse:
    """One of ``options`` (labels), answered with its 1-based position (an age band, a frequency)."""

    options: tuple[str, ...]

    kind: ClassVar[str] = "single_choice"

    @property
    def values(self) -> range:
        """The answers this response accepts."""
        return range(1, len(self.options) + 1)

    def expected(self) -> str:
        """What a valid answer is, in words (for error messages)."""
        return f"an option number between 1 and {len(self.options)}"

    def accepts(self, value: int) -> bool:
        """Whether ``value`` (already known to be an int) is a valid answer."""
        return 1 <= value <= len(self.options)

    def label(self, value: int) -> str:
        """The option chosen by answer ``value``."""
        return self.options[value - 1]


@dataclass(frozen=True, slots=True)
class NumberResponse:
    """A whole number typed in, between ``minimum`` and ``maximum`` (both included)."""

    minimum: int
    maximum: int

    kind: ClassVar[str] = "number"

    @property
    def values(self) -> range:
        """The answers this response accepts."""
        return range(self.minimum, self.maximum + 1)

    def expected(self) -> str:
        """What a valid answer is, in words (for error messages)."""
        return f"a whole number between {self.minimum} and {self.maximum}"

    def accepts(self, value: int) -> bool:
        """Whether ``value`` (already known to be an int) is a valid answer."""
        return self.minimum <= value <= self.maximum


@dataclass(frozen=True, slots=True)
class FreeTextResponse:
    """Text typed in, at most ``max_length`` characters; never scored."""

    max_length: int = 500
    optional: bool = False
    """The item may be left empty (stored as ``""``)."""
    decline_label: str = ""
    """When not empty, a choice beside the field ("Prefer not to say") that answers None instead of text."""

    kind: ClassVar[str] = "free_text"
    values: ClassVar[tuple[int, ...]] = ()
    """No box or tick to choose: free text has no integer answers."""

    def expected(self) -> str:
        """What a valid answer is, in words (for error messages)."""
        what = f"text of at most {self.max_length} characters"
        what += " (may be empty)" if self.optional else " (not empty)"
        if self.decline_label:
            what += f", or None for {self.decline_label!r}"
        return what


@dataclass(frozen=True, slots=True)
class RankOption:
    """One entry of a ranking: the id stored (a condition code) and the label the participant saw."""

    id: str
    label: str


RANKING_SOURCES = ("conditions",)
"""Where a ranking's options may come from at run time."""


@dataclass(frozen=True, slots=True)
class RankingResponse:
    """Put every option in order, each rank used exactly once; the answer is the option ids, rank 1 first."""

    options: tuple[RankOption, ...] = ()
    options_from: str = ""
    """``"conditions"``: the options are filled at run time (``with_ranking_options``); "" when the file names them."""

    kind: ClassVar[str] = "ranking"
    values: ClassVar[tuple[int, ...]] = ()

    @property
    def option_ids(self) -> tuple[str, ...]:
        """The ids of the options, in the order they are first shown."""
        return tuple(option.id for option in self.options)

    def label(self, option_id: str) -> str:
        """The label shown for ``option_id``."""
        for option in self.options:
            if option.id == option_id:
                return option.label
        raise KeyError(f"no ranking option {option_id!r} (options: {', '.join(self.option_ids)})")

    def expected(self) -> str:
        """What a valid answer is, in words (for error messages)."""
        if not self.options:
            return f"a ranking whose options are filled in first (options from {self.options_from!r})"
        return f"each of {', '.join(self.option_ids)} exactly once, in rank order (rank 1 first)"


Response = (
    LikertResponse
    | TickScaleResponse
    | BipolarResponse
    | SingleChoiceResponse
    | NumberResponse
    | FreeTextResponse
    | RankingResponse
)
RESPONSE_KINDS: dict[str, type] = {
    kind.kind: kind
    for kind in (
        LikertResponse,
        TickScaleResponse,
        BipolarResponse,
        SingleChoiceResponse,
        NumberResponse,
        FreeTextResponse,
        RankingResponse,
    )
}
INTEGER_KINDS = frozenset(
    kind.kind for kind in (LikertResponse, TickScaleResponse, BipolarResponse, SingleChoiceResponse, NumberResponse)
)
"""Kinds answered with one int: the ones a subscale can score (free text and rankings are not)."""
SCALE_KINDS = frozenset(kind.kind for kind in (LikertResponse, TickScaleResponse, BipolarResponse))
"""The published rating scales, whose items carry a left and a right anchor."""

Answer = int | str | None | tuple[str, ...]
"""One item's answer: an int (scales, choices, numbers), text or None (free text), option ids (a ranking)."""


@dataclass(frozen=True, slots=True)
class ItemTransform:
    """The score of one answer: ``offset + factor * answer`` (SUS odd items: answer - 1)."""

    name: str
    factor: float
    offset: float

    def __call__(self, answer: int) -> float:
        return self.offset + self.factor * answer


IDENTITY = ItemTransform("identity", 1.0, 0.0)


@dataclass(frozen=True, slots=True)
class Item:
    """One question of a form."""

    id: str
    """Stable key of the item; the store keeps raw answers under it."""
    number: int
    """1-based position on the form."""
    text: str
    """The statement or question (empty for bipolar items, which use the form's stem)."""
    left_anchor: str
    """Label of the left end (lowest box or tick)."""
    right_anchor: str
    """Label of the right end (highest box or tick)."""
    response: Response
    """How the item is answered and which answers are valid."""
    transform: ItemTransform = IDENTITY
    """How an answer becomes the item's score."""
    label: str = ""
    """A short heading drawn above the item (the TLX scale names); may be empty."""

    @property
    def kind(self) -> str:
        """The response kind (``"likert"``, ``"free_text"``, ``"ranking"``...)."""
        return self.response.kind


@dataclass(frozen=True, slots=True)
class Subscale:
    """A score of the instrument: ``multiplier * aggregate(item scores)``."""

    id: str
    label: str
    items: tuple[str, ...]
    aggregate: Aggregate
    multiplier: float = 1.0
    range: tuple[float, float] = (0.0, 0.0)
    """The declared lowest and highest score; checked against the items at load time."""


@dataclass(frozen=True, slots=True)
class Instrument:
    """A versioned questionnaire: what to draw and how to score it."""

    id: str
    version: str
    title: str
    source: str
    """The publication the items come from."""
    instructions: str
    stem: str
    """Text preceding every item (acceptance: "I find the system ..."); may be empty."""
    items: tuple[Item, ...]
    subscales: tuple[Subscale, ...]
    file: str = field(default="<memory>", compare=False)
    """Where the definition was read from (for messages)."""
    source_text: str = field(default="", compare=False, repr=False)
    """The data file's text, kept so a store can save the exact form it administered."""
    source_format: str = field(default="toml", compare=False, repr=False)
    """``"toml"`` or ``"json"``: the syntax of ``source_text``."""

    @property
    def key(self) -> str:
        """``"<id>-<version>"``, the data file's stem (e.g. ``"sus-1"``)."""
        return f"{self.id}-{self.version}"

    @property
    def item_ids(self) -> tuple[str, ...]:
        """Item ids in form order."""
        return tuple(item.id for item in self.items)

    def item(self, item_id: str) -> Item:
        """The item with id ``item_id``."""
        for item in self.items:
            if item.id == item_id:
                return item
        raise KeyError(f"{self.key} has no item {item_id!r}; items are {', '.join(self.item_ids)}")

    @property
    def scored(self) -> bool:
        """Whether the instrument has scores (demographics, comments and rankings have none)."""
        return bool(self.subscales)

    def subscale(self, subscale_id: str) -> Subscale:
        """The subscale with id ``subscale_id``."""
        for subscale in self.subscales:
            if subscale.id == subscale_id:
                return subscale
        ids = ", ".join(s.id for s in self.subscales)
        raise KeyError(f"{self.key} has no subscale {subscale_id!r}; subscales are {ids}")


def with_ranking_options(instrument: Instrument, options: tuple[RankOption, ...]) -> Instrument:
    """``instrument`` with the options of its run-time ranking items filled in (e.g. the conditions met).

    The data file (``source_text``) stays the same, so the store keeps one form
    for every participant; the options each participant ranked are in their answers.
    """
    if len({option.id for option in options}) != len(options) or len(options) < 2:
        raise ValueError(f"{instrument.key}: expected at least two distinct ranking options, got {options!r}")
    items = []
    filled = False
    for item in instrument.items:
        response = item.response
        if isinstance(response, RankingResponse) and response.options_from:
            item = replace(item, response=replace(response, options=tuple(options)))
            filled = True
        items.append(item)
    if not filled:
        raise ValueError(f"{instrument.key}: expected a ranking item with options_from, got none")
    return replace(instrument, items=tuple(items))
