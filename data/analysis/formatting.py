"""How the report writes numbers: decimals, p-values, mean ± SD, median [Q1, Q3] and time bins; '–' when missing."""

from __future__ import annotations

import math

import pandas as pd


def fmt(value: object, digits: int = 2) -> str:
    """A number with ``digits`` decimals; '–' for a missing value."""
    if value is None or value is pd.NA:
        return "–"
    number = float(value)  # type: ignore[arg-type]
    return "–" if math.isnan(number) else f"{number:.{digits}f}"


def fmt_p(p: object) -> str:
    """A p-value with three decimals, '< 0.001' below that; '–' when missing."""
    if p is None or p is pd.NA or math.isnan(float(p)):  # type: ignore[arg-type]
        return "–"
    return "< 0.001" if float(p) < 0.001 else f"{float(p):.3f}"  # type: ignore[arg-type]


def duration(seconds: float) -> str:
    """'2 min' for whole minutes, else '45 s' (or '7.5 s')."""
    return f"{seconds / 60:g} min" if seconds % 60 == 0 else f"{seconds:g} s"


def fmt_mean_sd(mean: float, sd: float, digits: int = 2) -> str:
    """'mean ± SD' ('mean' alone without an SD; '–' without a mean)."""
    if math.isnan(mean):
        return "–"
    return fmt(mean, digits) if math.isnan(sd) else f"{fmt(mean, digits)} ± {fmt(sd, digits)}"


def fmt_median_iqr(median: float, q1: float, q3: float, digits: int = 2) -> str:
    """'median [Q1, Q3]'; '–' without a median."""
    if math.isnan(median):
        return "–"
    return f"{fmt(median, digits)} [{fmt(q1, digits)}, {fmt(q3, digits)}]"
