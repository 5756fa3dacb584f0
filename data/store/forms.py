"""The store's questionnaire forms: the exact forms administered, and every answer with its time.

Questionnaire answers arrive checked (``questionnaires.CheckedAnswers``); the
store checks them no further. Int answers (scales, choices, numbers) go to
``answers``, free text and rankings to ``text_answers`` (``data.schema.TEXT_ANSWERS``
says how), both in the form's one transaction. A phase attempt holds at most one
form (a unique index, which a store made before it gets when first opened for
writing). Which phase, condition and session a form belongs to is the ledger's
(``StudyLedger.record_questionnaire``).
The record families (this one, ``participants``, ``sessions``, ``forms``, ``events``) are
parts of the one ``StudyStore`` (``data.store.study_store``) and call each other
through it.
"""

from __future__ import annotations

import math
import sqlite3
from collections.abc import Mapping
from numbers import Real
from typing import Any

import numpy as np

import data.errors as errors
from data.records import AnswerRecord, TextAnswerRecord
from data.store.core import StoreCore
from data.store.rows import text_answer
from questionnaires import CheckedAnswers, Instrument, InstrumentLibrary, parse_instrument
from questionnaires.instrument import INTEGER_KINDS


def _unix_time(what: str, value: Any) -> float:
    """A time in Unix seconds, checked: a finite number >= 0 (not a flag, not text)."""
    if isinstance(value, bool | np.bool_) or not isinstance(value, Real):
        raise errors.RecordError(f"{what}: expected a finite number of seconds >= 0 (a Unix time), got {value!r}")
    seconds = float(value)
    if not math.isfinite(seconds) or seconds < 0:
        raise errors.RecordError(f"{what}: expected a finite number of seconds >= 0 (a Unix time), got {value!r}")
    return seconds


def _item_times(form: str, items: tuple[str, ...], given: Mapping[str, Any], default: float) -> dict[str, float]:
    """The time each item of a form was answered: the ones given (checked), ``default`` for the others."""
    unknown = [item for item in given if item not in items]
    if unknown:
        raise errors.RecordError(
            f"item_times: expected times of items of the {form} form ({', '.join(items)}), got {unknown}"
        )
    return {item: _unix_time(f"item_times[{item!r}]", given[item]) if item in given else default for item in items}


class FormRecords(StoreCore):
    """Questionnaire forms, their instruments and their answers."""

    def _store_instrument(self, instrument: Instrument) -> None:
        """Save the form with its first answers; a later form of the same id and version must ask the same.

        "The same" is the form's content (items, anchors, texts, scoring), not its file's text: a data
        file whose comments were reworded administers the same form, and the store keeps the text it
        first saved."""
        row = self._connection.execute(
            "SELECT source_text, source_format FROM instruments WHERE instrument = ? AND version = ?",
            (instrument.id, instrument.version),
        ).fetchone()
        if row is None:
            if not instrument.source_text:
                raise errors.RecordError(
                    f"{instrument.key}: expected an instrument read from a data file (no source text)"
                )
            self._connection.execute(
                "INSERT INTO instruments (instrument, version, source_format, source_text) VALUES (?, ?, ?, ?)",
                (instrument.id, instrument.version, instrument.source_format, instrument.source_text),
            )
        elif row[0] != instrument.source_text and parse_instrument(row[0], instrument.key, row[1]) != instrument:
            raise errors.RecordError(
                f"{instrument.key}: this store administered a different form under the same id and version; "
                "a changed form needs a new version"
            )

    def stored_instruments(self) -> InstrumentLibrary:
        """The exact forms this store administered (saved with the first answers to each)."""
        self._require_open()
        rows = self._connection.execute(
            "SELECT instrument, version, source_format, source_text FROM instruments ORDER BY instrument, version"
        )
        return InstrumentLibrary(
            tuple(parse_instrument(text, f"{self.path}:instruments/{i}-{v}", fmt) for i, v, fmt, text in rows)
        )

    def append_form(
        self,
        answers: CheckedAnswers,
        *,
        participant_id: str,
        wall_time: float | None = None,
        item_times: Mapping[str, float] | None = None,
        condition: str | None = None,
        phase_id: str | None = None,
        attempt: int = 1,
        session_id: int | None = None,
    ) -> tuple[AnswerRecord | TextAnswerRecord, ...]:
        """Store a completed form, every raw answer with its time, in one transaction.

        ``answers`` were checked by ``questionnaires.check_answers`` and are trusted;
        the form itself is saved with the first answers to it. Which phase, condition
        and session the form belongs to is the ledger's (``StudyLedger.record_questionnaire``).
        ``item_times`` may give the time each item was answered (default: ``wall_time``).
        Int answers go to ``answers``, free text and rankings to ``text_answers``
        (their representation: ``data.schema.TEXT_ANSWERS``); the records come back in form order.
        """
        self._require_writable()
        if not isinstance(answers, CheckedAnswers):
            raise errors.RecordError(
                "append_form: expected questionnaires.CheckedAnswers (see questionnaires.check_answers), "
                f"got {type(answers).__name__}"
            )
        instrument = answers.instrument
        pid = self.participant(participant_id).participant_id
        now = self._clock() if wall_time is None else _unix_time("append_form: wall_time", wall_time)
        times = _item_times(instrument.key, tuple(answers), item_times or {}, now)
        with self._transaction(f"storing the {instrument.key} form of participant {pid!r}") as connection:
            self._store_instrument(instrument)
            if phase_id is not None:
                self._require_no_form(pid, phase_id, attempt, instrument.key)
            try:
                cursor = connection.execute(
                    "INSERT INTO forms (participant_id, session_id, phase_id, attempt, condition, instrument, "
                    "version, wall_time) VALUES (?, ?, ?, ?, ?, ?, ?, ?)",
                    (pid, session_id, phase_id, attempt, condition, instrument.id, instrument.version, now),
                )
            except sqlite3.IntegrityError as error:
                raise errors.RecordError(
                    f"the {instrument.key} form of participant {pid!r} cannot be stored: {error}"
                ) from error
            form_id = int(cursor.lastrowid)
            integers = {item: value for item, value in answers.items() if instrument.item(item).kind in INTEGER_KINDS}
            texts = {
                item: text_answer(instrument, item, value) for item, value in answers.items() if item not in integers
            }
            connection.executemany(
                "INSERT INTO answers (form_id, item, value, wall_time) VALUES (?, ?, ?, ?)",
                [(form_id, item, value, times[item]) for item, value in integers.items()],
            )
            connection.executemany(
                "INSERT INTO text_answers (form_id, item, kind, text, wall_time) VALUES (?, ?, ?, ?, ?)",
                [(form_id, item, kind, text, times[item]) for item, (kind, text) in texts.items()],
            )
        where = (condition, phase_id, attempt, session_id, form_id)
        return tuple(
            AnswerRecord(pid, instrument.id, instrument.version, item, value, times[item], *where)
            if item in integers
            else TextAnswerRecord(pid, instrument.id, instrument.version, item, *texts[item], times[item], *where)
            for item, value in answers.items()
        )

    def _require_no_form(self, participant_id: str, phase_id: str, attempt: int, key: str) -> None:
        row = self._connection.execute(
            "SELECT form_id FROM forms WHERE participant_id = ? AND phase_id = ? AND attempt = ?",
            (participant_id, phase_id, attempt),
        ).fetchone()
        if row is not None:
            raise errors.StoreStateError(
                f"participant {participant_id!r} has a form for attempt {attempt} at phase {phase_id!r} already "
                f"(form {row[0]}); a phase attempt stores one form, so this {key} form is not stored"
            )

    def _form_rows(self, sql: str, participant_id: str | None) -> list[tuple[Any, ...]]:
        """Rows of ``sql`` (columns participant, instrument, version, item, ..., form_id last; forms aliased ``f``),
        of one participant when given, by form then the item order of the form's instrument."""
        params: tuple[Any, ...] = ()
        if participant_id is not None:
            sql, params = sql + " WHERE f.participant_id = ?", (self.participant(participant_id).participant_id,)
        rows = self._connection.execute(sql, params).fetchall()
        item_order = {
            (instrument.id, instrument.version): {item: n for n, item in enumerate(instrument.item_ids)}
            for instrument in self.stored_instruments().instruments
        }
        rows.sort(key=lambda r: (r[-1], item_order[(r[1], r[2])][r[3]]))
        return rows

    def answers(self, participant_id: str | None = None) -> tuple[AnswerRecord, ...]:
        """Every stored answer (of one participant when given), by form then form order of items."""
        self._require_open()
        sql = (
            "SELECT f.participant_id, f.instrument, f.version, a.item, a.value, a.wall_time, f.condition, "
            "f.phase_id, f.attempt, f.session_id, f.form_id FROM answers a JOIN forms f USING (form_id)"
        )
        return tuple(AnswerRecord(*row) for row in self._form_rows(sql, participant_id))

    def text_answers(self, participant_id: str | None = None) -> tuple[TextAnswerRecord, ...]:
        """Every stored free-text and ranking answer (of one participant when given), by form then form order."""
        self._require_open()
        if not self.has_text_answers_table():  # a store made before them, read-only
            return ()
        sql = (
            "SELECT f.participant_id, f.instrument, f.version, t.item, t.kind, t.text, t.wall_time, f.condition, "
            "f.phase_id, f.attempt, f.session_id, f.form_id FROM text_answers t JOIN forms f USING (form_id)"
        )
        return tuple(TextAnswerRecord(*row) for row in self._form_rows(sql, participant_id))
