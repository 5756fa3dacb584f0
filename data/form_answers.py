"""Tables of the forms that are not scored: rankings, free text, and single choices with their labels.

- ``ranking_table``: one row per ranked option of every ranking form:
  participant_id, form_id, instrument, version, item, phase_id, attempt,
  condition (the option id: the condition code), label (what the participant saw),
  rank (1 = best), wall_time. The report ranks conditions from it (mean rank,
  Friedman on ranks); only the latest form of a participant's ranking item counts
  (``latest`` is True there), as a redone phase keeps its earlier form.
- ``text_answers_table``: one row per free-text answer: participant_id, form_id,
  instrument, version, item, condition (the condition the form was about, or
  empty), phase_id, attempt, text ('' left empty), declined (True for "prefer not
  to say", text then empty), wall_time.
- ``choice_answers_table``: one row per single-choice answer, with the option's
  label beside its stored position (the demographics summary).

All read the store only (``StudyStore.text_answers`` and ``answers``).
"""

from __future__ import annotations

import pandas as pd

from data.records import AnswerRecord, TextAnswerRecord
from data.store import StudyStore
from questionnaires import SingleChoiceResponse

RANKING_COLUMNS = (
    "participant_id",
    "form_id",
    "instrument",
    "version",
    "item",
    "phase_id",
    "attempt",
    "condition",
    "label",
    "rank",
    "wall_time",
    "latest",
)
TEXT_COLUMNS = (
    "participant_id",
    "form_id",
    "instrument",
    "version",
    "item",
    "condition",
    "phase_id",
    "attempt",
    "text",
    "declined",
    "wall_time",
)
CHOICE_COLUMNS = ("participant_id", "form_id", "instrument", "version", "item", "condition", "value", "label")


def _where(answer: AnswerRecord | TextAnswerRecord) -> dict[str, object]:
    """Whose answer it is and to which item of which form: the first columns of every table here."""
    return {
        "participant_id": answer.participant_id,
        "form_id": answer.form_id,
        "instrument": answer.instrument,
        "version": answer.version,
        "item": answer.item,
    }


def ranking_table(store: StudyStore) -> pd.DataFrame:
    """Every ranked option of every ranking form (see the module docstring)."""
    rows = [
        {
            **_where(answer),
            "phase_id": answer.phase_id,
            "attempt": answer.attempt,
            "condition": option,
            "label": label,
            "rank": rank,
            "wall_time": answer.wall_time,
        }
        for answer in store.text_answers()
        if answer.kind == "ranking"
        for rank, (option, label) in enumerate(answer.ranking, start=1)
    ]
    table = pd.DataFrame(rows, columns=list(RANKING_COLUMNS[:-1]))
    latest = table.groupby(["participant_id", "instrument", "item"])["form_id"].transform("max")
    table["latest"] = table["form_id"] == latest
    return table.astype({"form_id": "int64", "attempt": "int64", "rank": "int64"})


def text_answers_table(store: StudyStore) -> pd.DataFrame:
    """Every free-text answer (see the module docstring)."""
    rows = [
        {
            **_where(answer),
            "condition": answer.condition,
            "phase_id": answer.phase_id,
            "attempt": answer.attempt,
            "text": answer.text or "",
            "declined": answer.text is None,
            "wall_time": answer.wall_time,
        }
        for answer in store.text_answers()
        if answer.kind == "free_text"
    ]
    return pd.DataFrame(rows, columns=list(TEXT_COLUMNS))


def choice_answers_table(store: StudyStore) -> pd.DataFrame:
    """Every single-choice answer with the label of the option chosen (see the module docstring)."""
    library = store.stored_instruments()
    rows = []
    for answer in store.answers():
        response = library.get(answer.instrument, answer.version).item(answer.item).response
        if isinstance(response, SingleChoiceResponse):
            rows.append(
                {
                    **_where(answer),
                    "condition": answer.condition,
                    "value": answer.value,
                    "label": response.label(answer.value),
                }
            )
    return pd.DataFrame(rows, columns=list(CHOICE_COLUMNS))
