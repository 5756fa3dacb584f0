"""The demographics summary: how many participants gave each answer to each item of the demographics form.

The input is long: one row per participant x item with the answer as stored
(a choice's label, a number, or free text). A participant who answered an item
more than once (a form redone) counts with the last answer only. Counts are of
participants, shares of those who answered that item; items keep the order in
which they first appear, answers are sorted by count (most first), then by answer.
"""

from __future__ import annotations

import pandas as pd

from data.analysis.errors import AnalysisError

DEMOGRAPHICS_INSTRUMENT = "demographics"
"""Instrument id of the demographics / prior-experience form."""
LONG_COLUMNS = ("participant_id", "item", "answer")
SUMMARY_COLUMNS = ["item", "answer", "count", "share", "answered"]


def _check_long(table: pd.DataFrame, what: str, columns: tuple[str, ...]) -> None:
    missing = [c for c in columns if c not in table.columns]
    if missing:
        raise AnalysisError(f"{what}: expected the columns {list(columns)}, got {list(table.columns)}")


def demographics_summary(answers: pd.DataFrame) -> pd.DataFrame:
    """One row per item x answer: item, answer, count (participants), share (of ``answered``), answered (item)."""
    _check_long(answers, "demographics summary", LONG_COLUMNS)
    present = answers.dropna(subset=["answer"])
    present = present[present["answer"].astype(str).str.strip() != ""]
    if present.empty:
        return pd.DataFrame(columns=SUMMARY_COLUMNS)
    latest = present.drop_duplicates(["participant_id", "item"], keep="last").copy()
    latest["answer"] = latest["answer"].astype(str).str.strip()
    records = []
    for item in dict.fromkeys(latest["item"]):
        mine = latest[latest["item"] == item]
        answered = int(mine["participant_id"].nunique())
        counts = mine.groupby("answer").size().reset_index(name="count")
        counts = counts.sort_values(["count", "answer"], ascending=[False, True], kind="stable")
        for answer, count in zip(counts["answer"], counts["count"], strict=True):
            records.append(
                {"item": item, "answer": answer, "count": int(count), "share": count / answered, "answered": answered}
            )
    return pd.DataFrame(records, columns=SUMMARY_COLUMNS)
