"""Faults of the disk and the files, made with real files: each is one clear error, and what was stored is kept.

A full disk is a small tmpfs (or SQLite's ``max_page_count``, which makes the same
"database or disk is full" happen without root); a read-only file is ``chmod`` as
a user and ``chattr +i`` as root; a read-only folder is a tmpfs remounted
read-only; an I/O error is a write to a ``-wal`` file made immutable under the
open store. See the fixtures in ``conftest.py``.
"""

import errno
import math
import os
import shutil
import sqlite3
import subprocess

import numpy as np
import pytest

from data import (
    RecordError,
    SessionRecord,
    StoreFaultError,
    StoreFullError,
    StoreIOError,
    StoreReadOnlyError,
    StudyLedger,
    StudyStore,
    encode_observation,
)
from data.faults import fault_kind, is_fault, store_fault
from questionnaires import builtin_instrument, check_answers
from study_protocol import default_config


def simulated_session(store):
    StudyLedger(store).add_simulated_participant("sim")
    return store.start_session(SessionRecord("sim", "simulated", "skiing", 0.0, condition="EAQ"))


def noisy_step(make_step, session_id, index):
    """A step with an incompressible 2 kB observation, so that a small disk fills after a few."""
    noise = np.random.default_rng(index).integers(0, 256, 2000, dtype=np.uint8)
    return make_step(session_id, index, observation=encode_observation(noise))


def fill(store, make_step, session_id, limit=5000):
    """Append steps until the store refuses one; the number stored and the error."""
    for index in range(limit):
        try:
            store.append_step(noisy_step(make_step, session_id, index))
        except StoreFaultError as error:
            return index, error
    raise AssertionError(f"the disk did not fill in {limit} steps")


def copy_store(path, folder):
    """What the message asks for: with the program closed, copy the file and its -wal (if any)."""
    folder.mkdir()
    for name in (path.name, f"{path.name}-wal"):
        if (path.parent / name).exists():
            shutil.copy2(path.parent / name, folder / name)
    return folder / path.name


def dump(path):
    with StudyStore.open(path, read_only=True) as reader:
        return list(reader.connection.iterdump())


# ------------------------------------------------------------------ the pure mapping


@pytest.mark.parametrize(
    ("code", "kind", "error_type"),
    [
        (errno.ENOSPC, "full", StoreFullError),
        (errno.EDQUOT, "full", StoreFullError),
        (errno.EROFS, "read-only", StoreReadOnlyError),
        (errno.EACCES, "read-only", StoreReadOnlyError),
        (errno.EIO, "io", StoreIOError),
        (errno.ENAMETOOLONG, "other", StoreFaultError),
    ],
)
def test_os_errors_map_to_the_fault_types(code, kind, error_type, tmp_path):
    error = OSError(code, "what the system said", str(tmp_path / "s.sqlite-wal"))
    assert is_fault(error) and fault_kind(error) == kind
    fault = store_fault(error, tmp_path / "s.sqlite", "syncing the records")
    assert type(fault) is error_type
    assert "what the system said" in str(fault) and "\n" not in str(fault)
    if kind != "other":
        assert f"everything stored before is safe in {tmp_path / 's.sqlite'}" in str(fault)


def test_bad_records_and_misuse_are_not_faults():
    assert not is_fault(sqlite3.IntegrityError("UNIQUE constraint failed"))
    assert not is_fault(sqlite3.ProgrammingError("Cannot operate on a closed database."))
    assert not is_fault(ValueError("a bug"))
    assert is_fault(sqlite3.OperationalError("database or disk is full"))


# ------------------------------------------------------------------ a full disk


def test_a_transaction_on_a_full_database_keeps_the_real_error(store, ledger, make_step):
    """SQLite rolls back by itself when the disk is full; the store must not hide that under its own ROLLBACK."""
    session_id = simulated_session(store)
    pages = store.connection.execute("PRAGMA page_count").fetchone()[0]
    store.connection.execute(f"PRAGMA max_page_count = {pages + 2}")
    with pytest.raises(
        StoreFullError, match="is full \\(database or disk is full, SQLITE_FULL\\) while storing 50 steps"
    ):
        store.append_steps([noisy_step(make_step, session_id, i) for i in range(50)])
    caught = store.fault
    assert isinstance(caught.__cause__, sqlite3.OperationalError)
    assert "cannot rollback" not in str(caught) and not store.connection.in_transaction
    assert store.steps(session_id) == ()  # all or none
    with pytest.raises(StoreFullError, match="nothing more is written to .* after a fault: the disk holding"):
        store.append_step(make_step(session_id, 0))
    store.close()  # no sync after a fault, no error
    with StudyStore.open(store.path) as reopened:  # the limit was this connection's: the store goes on
        assert reopened.session(session_id).status == "interrupted"


def test_a_full_disk_stops_the_writing_keeps_every_step_and_the_copy_goes_on(small_disk, make_step, tmp_path):
    path = small_disk(320) / "study.sqlite"
    store = StudyStore.create(path, default_config())
    session_id = simulated_session(store)
    stored, error = fill(store, make_step, session_id)
    assert isinstance(error, StoreFullError) and stored > 5
    message = str(error)
    assert f"the disk holding {path} is full" in message and f"storing step {stored} of session {session_id}" in message
    assert f"everything stored before is safe in {path}" in message
    assert f"copy {path} and {path}-wal (if there is one) to a disk with room and go on from the copy" in message
    with pytest.raises(StoreFullError, match="nothing more is written"):
        store.end_session(session_id)
    store.close()
    with StudyStore.open(path, read_only=True) as reader:  # on the full disk itself, for reading
        assert len(reader.steps(session_id)) == stored
    copy = copy_store(path, tmp_path / "other-disk")
    with StudyStore.open(copy) as moved:
        assert [s.step_index for s in moved.steps(session_id)] == list(range(stored))
        assert moved.session(session_id).status == "interrupted"  # the session stopped; resuming redoes it
        assert moved.connection.execute("PRAGMA integrity_check").fetchone() == ("ok",)
        again = moved.start_session(SessionRecord("sim", "simulated", "skiing", 1.0, condition="EAQ"))
        moved.append_step(noisy_step(make_step, again, 0))  # the copy has room


def test_a_store_cannot_be_created_on_a_full_disk_and_leaves_nothing(small_disk):
    disk = small_disk(64)
    fd = os.open(disk / "filler", os.O_WRONLY | os.O_CREAT)
    try:
        with pytest.raises(OSError, match="No space left"):
            while True:
                os.write(fd, b"\0" * 4096)
    finally:
        os.close(fd)
    with pytest.raises(StoreFullError, match="is full .*; nothing was stored. Free some space, or create the store on"):
        StudyStore.create(disk / "study.sqlite", default_config())
    assert not (disk / "study.sqlite").exists()


# ------------------------------------------------------------------ read-only file and folder


def test_a_read_only_store_file_is_refused_for_writing_in_one_line_and_left_as_it_was(
    store, ledger, store_path, read_only_file
):
    ledger.add_participant("P001")
    store.close()
    before = dump(store_path)
    how = read_only_file(store_path)
    with pytest.raises(StoreReadOnlyError) as caught:
        StudyStore.open(store_path)
    message = str(caught.value)
    assert f"{store_path} cannot be written: the file or its folder is read-only" in message, how
    assert "attempt to write a readonly database" in message and "everything stored before is safe" in message
    assert "\n" not in message
    with StudyStore.open(store_path, read_only=True) as reader:  # the lock was released, readers still read
        assert reader.participant("P001").order_id == 0
    assert dump(store_path) == before


def test_a_read_only_folder_is_refused_for_writing_and_can_still_be_read(small_disk, tmp_path):
    disk = small_disk(2048)
    path = disk / "study.sqlite"
    with StudyStore.create(path, default_config()) as store:
        StudyLedger(store).add_participant("P001")
    assert subprocess.run(["mount", "-o", "remount,ro", str(disk)]).returncode == 0
    with pytest.raises(StoreReadOnlyError, match=f"the folder {disk} is read-only, so {path} cannot be written"):
        StudyStore.open(path)
    with StudyStore.open(path, read_only=True) as reader:  # an immutable file: the WAL was checkpointed at close
        assert reader.participant("P001").order_id == 0
    with pytest.raises(StoreFaultError):
        StudyStore.create(disk / "new.sqlite", default_config())


# ------------------------------------------------------------------ an I/O error


def test_an_io_error_while_writing_is_one_clear_line_and_what_was_stored_stays(store_path, make_step, immutable):
    store = StudyStore.create(store_path, default_config())
    session_id = simulated_session(store)
    for index in range(20):
        store.append_step(make_step(session_id, index))
    immutable(store_path.with_name(store_path.name + "-wal"))  # the kernel now refuses every write to it
    with pytest.raises(StoreIOError) as caught:
        for index in range(20, 2000):
            store.append_step(noisy_step(make_step, session_id, index))
    message = str(caught.value)
    assert f"reading or writing {store_path} failed (disk I/O error" in message
    assert "the disk may be failing or was removed; everything stored before is safe" in message
    immutable.undo()
    store.close()
    with StudyStore.open(store_path) as reopened:
        steps = reopened.steps(session_id)
        assert len(steps) >= 20 and [s.step_index for s in steps] == list(range(len(steps)))
        assert reopened.connection.execute("PRAGMA integrity_check").fetchone() == ("ok",)


# ------------------------------------------------------------------ answer times


@pytest.mark.parametrize(
    ("item_times", "message"),
    [
        ({"q1": math.nan}, r"item_times\['q1'\]: expected a finite number of seconds >= 0 \(a Unix time\), got nan"),
        ({"q2": "abc"}, r"item_times\['q2'\]: expected a finite number .*, got 'abc'"),
        ({"q3": -1.0}, r"item_times\['q3'\]: .* got -1.0"),
        ({"q4": math.inf}, r"item_times\['q4'\]: .* got inf"),
        ({"q5": True}, r"item_times\['q5'\]: .* got True"),
        ({"q99": 1.0}, r"item_times: expected times of items of the sus-1 form \(q1, q2, .*\), got \['q99'\]"),
    ],
)
def test_answer_times_are_checked_before_anything_is_written(store, ledger, forms, item_times, message, begin_at):
    phase = begin_at("questionnaire-1-PL-sus")
    store.flush()
    before = list(store.connection.iterdump())
    with pytest.raises(RecordError, match=message):
        ledger.record_questionnaire("P001", "sus", forms["sus"], phase_id=phase.id, item_times=item_times)
    with pytest.raises(RecordError, match="wall_time: expected a finite number .* got 'abc'"):
        ledger.record_questionnaire("P001", "sus", forms["sus"], phase_id=phase.id, wall_time="abc")
    checked = check_answers(builtin_instrument("sus"), forms["sus"])
    with pytest.raises(RecordError, match="wall_time: expected a finite number .* got nan"):
        store.append_form(checked, participant_id="P001", wall_time=math.nan)
    assert list(store.connection.iterdump()) == before
    answers = ledger.record_questionnaire(
        "P001", "sus", forms["sus"], phase_id=phase.id, item_times={"q1": np.float64(5.0)}, wall_time=9.0
    )
    assert {a.item: a.wall_time for a in answers}["q1"] == 5.0 and answers[1].wall_time == 9.0
