"""One form per phase attempt: the schema's unique index, and a form stored with its phase's completion.

A kill between a submit and the next screen must never make the participant
answer the same form again: the form and the completion of its phase are one
transaction (``StudyStore.atomic``), tried here with a real SIGKILL inside it.
"""

import os
import signal
import sqlite3
import subprocess
import sys
import textwrap

import pytest

from data import SessionRecord, StoreStateError, StudyLedger, StudyStore
from data.schema import FORMS_INDEX_NAME
from study_protocol import default_config

SUS = "questionnaire-1-PL-sus"

SUBMIT_AND_DIE = textwrap.dedent("""
    import os, signal, sys
    from data import StudyLedger, StudyStore

    path, phase_id, where = sys.argv[1:]
    answers = {f"q{i}": 3 for i in range(1, 11)}
    store = StudyStore.open(path)
    ledger = StudyLedger(store)
    with store.atomic("submitting a form"):
        ledger.record_questionnaire("P001", "sus", answers, phase_id=phase_id)
        if where == "inside":  # killed between storing the form and completing its phase
            os.kill(os.getpid(), signal.SIGKILL)
        ledger.complete_phase("P001", phase_id)
    os.kill(os.getpid(), signal.SIGKILL)  # killed before the next screen begins its phase
""")


def at_sus(store, ledger, walk_plan):
    ledger.add_participant("P001")
    walk_plan(ledger, "P001", until=SUS)
    ledger.begin_phase("P001", SUS)


def forms_of(path, phase_id):
    with StudyStore.open(path, read_only=True) as reader:
        return reader.connection.execute(
            "SELECT form_id, attempt FROM forms WHERE phase_id = ? ORDER BY form_id", (phase_id,)
        ).fetchall()


def test_a_phase_attempt_takes_one_form(store, ledger, walk_plan, forms):
    at_sus(store, ledger, walk_plan)
    ledger.record_questionnaire("P001", "sus", forms["sus"], phase_id=SUS)
    with pytest.raises(StoreStateError, match=f"has a form for attempt 1 at phase '{SUS}' already"):
        ledger.record_questionnaire("P001", "sus", forms["sus"], phase_id=SUS)
    with pytest.raises(sqlite3.IntegrityError, match="UNIQUE constraint failed"):  # the schema says so too
        store.connection.execute(
            "INSERT INTO forms (participant_id, phase_id, attempt, instrument, version, wall_time) "
            "SELECT participant_id, phase_id, attempt, instrument, version, wall_time FROM forms"
        )
    assert len(store.answers("P001")) == 10


@pytest.mark.parametrize("where", ["inside", "after"])
def test_a_kill_at_a_submit_never_asks_the_same_form_again(store, ledger, store_path, walk_plan, forms, where):
    at_sus(store, ledger, walk_plan)
    store.close()
    child = subprocess.run(
        [sys.executable, "-c", SUBMIT_AND_DIE, str(store_path), SUS, where],
        capture_output=True,
        text=True,
        env={**os.environ, "OMP_NUM_THREADS": "1"},
    )
    assert child.returncode == -signal.SIGKILL, child.stderr
    with StudyStore.open(store_path) as reopened:
        assert reopened.connection.execute("PRAGMA integrity_check").fetchone() == ("ok",)
        again = StudyLedger(reopened)
        progress = again.progress("P001")
        if where == "inside":  # nothing of the submit was stored: the form is asked again, and stored once
            assert forms_of(store_path, SUS) == [] and progress.current.id == SUS and progress.redoing
            assert again.begin_phase("P001", SUS) == 2
            again.record_questionnaire("P001", "sus", forms["sus"], phase_id=SUS)
            again.complete_phase("P001", SUS)
        else:  # the form and its phase's completion were stored together: the next phase comes
            assert progress.current.id != SUS
    assert len(forms_of(store_path, SUS)) == 1
    with StudyStore.open(store_path, read_only=True) as reader:
        assert StudyLedger(reader).progress("P001").current.id != SUS


def test_an_atomic_block_stores_all_or_nothing(store, ledger, walk_plan, forms):
    at_sus(store, ledger, walk_plan)
    before = list(store.connection.iterdump())
    started = []
    with pytest.raises(KeyboardInterrupt), store.atomic("submitting a form"):
        ledger.record_questionnaire("P001", "sus", forms["sus"], phase_id=SUS)
        started.append(store.start_session(SessionRecord("P001", "practice", "skiing", 1.0)))
        raise KeyboardInterrupt  # as a kill would, between the form and its phase's completion
    assert list(store.connection.iterdump()) == before
    with pytest.raises(StoreStateError, match=f"session {started[0]} does not exist"):
        store.end_session(started[0])  # the session started in the block went with it
    assert not store.connection.in_transaction and ledger.progress("P001").current.id == SUS
    with store.atomic("submitting a form"):
        ledger.record_questionnaire("P001", "sus", forms["sus"], phase_id=SUS)
        ledger.complete_phase("P001", SUS)
    assert ledger.progress("P001").current.id != SUS and len(store.answers("P001")) == 10


def test_a_store_made_before_the_index_gets_it_and_keeps_forms_stored_twice(tmp_path, walk_plan, forms):
    path = tmp_path / "old.sqlite"
    with StudyStore.create(path, default_config()) as store:
        at_sus(store, StudyLedger(store), walk_plan)
        StudyLedger(store).record_questionnaire("P001", "sus", forms["sus"], phase_id=SUS)
    old = sqlite3.connect(path)  # as a store of version 1 before the index, where a form was stored twice
    with old:
        old.execute(f"DROP INDEX {FORMS_INDEX_NAME}")
        old.execute(
            "INSERT INTO forms (participant_id, phase_id, attempt, instrument, version, wall_time) "
            "SELECT participant_id, phase_id, attempt, instrument, version, wall_time FROM forms"
        )
    old.close()
    with StudyStore.open(path, read_only=True) as reader:  # readable as it is
        assert len(reader.connection.execute("SELECT * FROM forms").fetchall()) == 2
    with StudyStore.open(path) as store:  # written: the copy is kept and named, no further copy is taken
        (opened,) = store.events(kind="store_opened")[-1:]
        assert opened.payload["forms_stored_twice"] == [2]
        with pytest.raises(StoreStateError, match="a phase attempt stores one form"):
            StudyLedger(store).record_questionnaire("P001", "sus", forms["sus"], phase_id=SUS)
    with sqlite3.connect(path) as old:
        old.execute("DELETE FROM answers WHERE form_id = 2")
        old.execute("DELETE FROM forms WHERE form_id = 2")
    with StudyStore.open(path) as store:  # without the copy the index is made
        indexes = store.connection.execute("SELECT name FROM sqlite_master WHERE type = 'index'").fetchall()
        assert (FORMS_INDEX_NAME,) in indexes
        assert "forms_stored_twice" not in store.events(kind="store_opened")[-1].payload
