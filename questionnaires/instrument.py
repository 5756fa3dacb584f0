"""The form of a questionnaire as frozen data: items, anchors, response formats and scoring rule.

Everything a front end needs to draw a form (instrument id and version, title,
instructions, the stem, each item's text, its left/right anchors and response
kind) and everything the generic scorer needs (a per-item affine transform and
subscales that sum or average item scores) lives in these types. They are built
from the data files in ``questionnaires/instruments`` by ``questionnaires.loading``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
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


Response = LikertResponse | TickScaleResponse | BipolarResponse
RESPONSE_KINDS: dict[str, type] = {
    LikertResponse.kind: LikertResponse,
    TickScaleResponse.kind: TickScaleResponse,
    BipolarResponse.kind: BipolarResponse,
}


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

    def subscale(self, subscale_id: str) -> Subscale:
        """The subscale with id ``subscale_id``."""
        for subscale in self.subscales:
            if subscale.id == subscale_id:
                return subscale
        ids = ", ".join(s.id for s in self.subscales)
        raise KeyError(f"{self.key} has no subscale {subscale_id!r}; subscales are {ids}")
