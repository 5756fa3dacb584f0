"""The rows of the paper's Tables 1-4, with the published Return and Episodes of each.

A row is a method (a ``learner.CONDITIONS`` preset) plus the oracle variables of
its teacher: the share of corrections (50% corrections / 50% evaluations, 100%
corrections, or 0% for the evaluation-only D-TAMER), "no mistakes in AQ", and
CEILing 3x's tripled feedback rate. Table 1 (CartPole, row 17) lost its
"Corrections" mark in the published text; by the pattern of rows 9-12 it is the
100%-corrections twin of row 18, and so it is defined here.
"""

from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType


@dataclass(frozen=True)
class TableRow:
    """One row of a results table."""

    number: int
    method: str
    """Condition preset name."""
    correction_share: float
    """1.0 = corrections only, 0.5 = half corrections, 0.0 = evaluations only."""
    no_mistakes_in_aq: bool
    rate_multiplier: float
    paper_return: float
    paper_episodes: float
    display: str = ""
    """The name printed in the table (e.g. 'CEILing 3x'); defaults to the method."""

    @property
    def name(self) -> str:
        return self.display or self.method

    @property
    def feedback(self) -> str:
        """'C+E', 'C' or 'E'."""
        return {1.0: "C", 0.0: "E"}.get(self.correction_share, "C+E")


@dataclass(frozen=True)
class Table:
    """A table of the paper: its task and rows."""

    name: str
    task: str
    rows: tuple[TableRow, ...]
    aleatoric_threshold: float
    """th_a of the table's runs: the authors' configuration (CartPole 0.3, Skiing 0.4; Pong and Enduro,
    which they did not publish, take their Atari (Skiing) value). Fixed in ``docs/results/protocol.md``."""


def _r(n, method, share, nm, ret, eps, mult=1.0, display=""):
    return TableRow(n, method, share, nm, mult, ret, eps, display)


TABLE1 = Table(
    "table1",
    "cartpole",
    (
        _r(1, "D-TAMER", 0.0, False, 24.4, 175),
        _r(2, "D-TAMER V.1", 0.0, False, 19.25, 85),
        _r(3, "D-TAMER V.2", 0.0, False, 82.7, 170),
        _r(4, "D-TAMER V.3", 0.0, True, 169.45, 145),
        _r(5, "D-TAMER V.4", 0.0, False, 98.15, 175),
        _r(6, "D-TAMER V.5", 0.0, True, 111.05, 135),
        _r(7, "HG-DAgger", 1.0, False, 107.6, 175),
        _r(8, "HG-DAgger V.1", 1.0, False, 83, 135),
        _r(9, "ICREATe V.1", 0.5, True, 193.85, 75),
        _r(10, "ICREATe V.1", 0.5, False, 122.9, 135),
        _r(11, "ICREATe V.1", 1.0, True, 198.15, 40),
        _r(12, "ICREATe V.1", 1.0, False, 129.3, 165),
        _r(13, "ICREATe V.2", 0.5, True, 173.6, 125),
        _r(14, "ICREATe V.2", 0.5, False, 114.75, 165),
        _r(15, "ICREATe", 0.5, True, 199.5, 30),
        _r(16, "ICREATe", 0.5, False, 193, 105),
        _r(17, "ICREATe", 1.0, True, 196.5, 40),
        _r(18, "ICREATe", 1.0, False, 188.65, 175),
        _r(19, "CEILing", 0.5, False, 17.85, 25),
        _r(20, "CEILing", 0.5, False, 19.7, 15, mult=3.0, display="CEILing 3x"),
    ),
    0.3,
)


def _feedback_and_aq_rows(method: str) -> tuple[tuple[str, float, bool, float, str], ...]:
    """The four rows of ``method`` in the paper's order: C+E, then C, each with and without "no mistakes in AQ"."""
    return tuple((method, share, nm, 1.0, "") for share in (0.5, 1.0) for nm in (True, False))


def _atari_rows(values: tuple[tuple[float, float], ...]) -> tuple[TableRow, ...]:
    layout = (
        ("D-TAMER", 0.0, False, 1.0, ""),
        ("HG-DAgger", 1.0, False, 1.0, ""),
        *_feedback_and_aq_rows("ICREATe V.1"),
        *_feedback_and_aq_rows("ICREATe"),
        ("CEILing", 0.5, False, 1.0, ""),
        ("CEILing", 0.5, False, 3.0, "CEILing 3x"),
    )
    return tuple(
        TableRow(i + 1, m, share, nm, mult, ret, eps, display)
        for i, ((m, share, nm, mult, display), (ret, eps)) in enumerate(zip(layout, values, strict=True))
    )


TABLE2 = Table(
    "table2",
    "skiing",
    _atari_rows(
        (
            (-11364.25, 60),
            (-9539.7, 35),
            (-10200, 45),
            (-10354.5, 55),
            (-8324.7, 70),
            (-8609.3, 70),
            (-6178.8, 45),
            (-9307.75, 55),
            (-5417.4, 40),
            (-6622.6, 70),
            (-28179.85, 3),
            (-27172.5, 40),
        )
    ),
    0.4,
)
TABLE3 = Table(
    "table3",
    "pong",
    _atari_rows(
        (
            (-16.6, 120),
            (4.8, 130),
            (8.15, 120),
            (5.5, 135),
            (13.85, 105),
            (12.45, 115),
            (7.6, 135),
            (4.9, 110),
            (15.2, 65),
            (16.4, 90),
            (-17.65, 100),
            (-13.25, 115),
        )
    ),
    0.4,
)
TABLE4 = Table(
    "table4",
    "enduro",
    _atari_rows(
        (
            (25.4, 75),
            (79.3, 45),
            (52.2, 120),
            (46.8, 85),
            (93.3, 115),
            (84.9, 55),
            (69.1, 100),
            (57.7, 80),
            (114.2, 105),
            (99.5, 120),
            (11.4, 55),
            (36.9, 80),
        )
    ),
    0.4,
)

TABLES: MappingProxyType[str, Table] = MappingProxyType({t.name: t for t in (TABLE1, TABLE2, TABLE3, TABLE4)})
