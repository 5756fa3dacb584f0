"""Reliability: SIGKILL mid-session, a second writer process, unusable locations, bad inputs, durability.

Tests run as root, and root writes through any permission bits, so a read-only
directory cannot be made with chmod. The store therefore checks ``os.access``
and reports a failing create itself; the tests use a path under /proc (where
nobody can create files), a missing parent directory, and ``os.access``
answering no.
"""

import contextlib
import errno
import gc
import os
import signal
import sqlite3
import textwrap
import threading
import time

import pytest

import data.store.connection
import data.store.durability
from data import (
    EpisodeRecord,
    EventRecord,
    NotAStoreError,
    SessionRecord,
    StoreExistsError,
    StoreIOError,
    StoreLocationError,
    StoreLockedError,
    StudyLedger,
    StudyStore,
    lock_path_for,
)
from questionnaires import AnswerError
from study_protocol import ConfigError, DuplicateParticipantError, default_config, load_config

WRITER = textwrap.dedent("""
    import sys, time
    import numpy as np
    from data import EpisodeRecord, StepRecord, StudyLedger, StudyStore, encode_observation

    store = StudyStore.open(sys.argv[1])
    session = StudyLedger(store).start_phase_session("P001", "session-1-PL")
    ram = np.zeros(128, dtype=np.uint8)
    index = 0
    while True:
        ram[index % 128] += 1
        store.append_step(StepRecord(session, index, index // 100, index % 100, time.monotonic(), time.time(),
                                     1, 1, observation=encode_observation(ram)))
        if index % 100 == 99:
            store.append_episode(EpisodeRecord(session, index // 100, -1.0, 100))
        if index == 0:
            print("writing", session, flush=True)
        index += 1
        time.sleep(0.002)
""")

HOLDER = textwrap.dedent("""
    import sys
    from data import StudyStore

    store = StudyStore.open(sys.argv[1])
    print("holding", flush=True)
    sys.stdin.read()  # until the test closes our stdin
    store.close()
""")


@pytest.fixture
def spawn(python_child):
    """``spawn(script, path)``: a second process on the store, once it has said its first line; it and that line's words."""

    def start(script, path):
        child = python_child(script, path)
        line = child.stdout.readline()
        if not line:
            child.kill()
            raise AssertionError(f"child failed to start: {child.stderr.read()}")
        return child, line.split()

    return start


def snapshot(path):
    with StudyStore.open(path, read_only=True) as reader:
        return [line for line in reader.connection.iterdump()]


def test_sigkill_mid_session_loses_at_most_the_last_second_and_the_participant_resumes(
    store, ledger, store_path, walk_plan, spawn
):
    ledger.add_participant("P001")
    walk_plan(ledger, "P001", until="session-1-PL")
    ledger.begin_phase("P001", "session-1-PL")
    store.close()

    child, (_, session) = spawn(WRITER, store_path)
    session_id = int(session)
    time.sleep(1.5)
    killed_at = time.time()
    child.send_signal(signal.SIGKILL)
    child.communicate(timeout=10)
    assert child.returncode == -signal.SIGKILL

    with StudyStore.open(store_path) as reopened:
        assert reopened.connection.execute("PRAGMA integrity_check").fetchall() == [("ok",)]
        steps = reopened.steps(session_id)
        assert len(steps) > 100
        assert [s.step_index for s in steps] == list(range(len(steps)))  # nothing missing in between
        assert steps[-1].wall_time >= killed_at - 1.0  # everything up to the last second is there
        assert len(reopened.episodes(session_id)) == len(steps) // 100
        assert reopened.session(session_id).status == "interrupted"
        again = StudyLedger(reopened)
        progress = again.progress("P001")
        assert progress.current.id == "session-1-PL" and progress.redoing
        assert again.begin_phase("P001", "session-1-PL") == 2
        assert reopened.events(kind="phase_redone")[0].payload["phase_id"] == "session-1-PL"
        assert lock_path_for(store_path).read_text().strip() == str(os.getpid())  # the lock changed hands


def test_a_store_held_by_another_process_is_refused_and_left_intact(store, ledger, store_path, walk_plan, spawn):
    ledger.add_participant("P001")
    walk_plan(ledger, "P001", until="practice")
    store.close()
    before = snapshot(store_path)
    child, _ = spawn(HOLDER, store_path)
    try:
        with pytest.raises(StoreLockedError, match=f"open for writing by process {child.pid}") as caught:
            StudyStore.open(store_path)
        assert caught.value.pid == child.pid
        with StudyStore.open(store_path, read_only=True) as reader:
            assert StudyLedger(reader).progress("P001").current.id == "practice"
    finally:
        child.communicate("", timeout=10)
    after = snapshot(store_path)
    assert [line for line in after if "store_opened" not in line] == [
        line for line in before if "store_opened" not in line
    ]
    with StudyStore.open(store_path) as writer:
        assert StudyLedger(writer).progress("P001").current.id == "practice"


@pytest.mark.parametrize(
    ("where", "message"),
    [
        ("/proc/icreate-study.sqlite", "cannot create the lock file /proc/icreate-study.sqlite.lock"),
        ("{tmp}/no/such/dir/study.sqlite", "the directory {tmp}/no/such/dir does not exist"),
    ],
)
def test_unusable_locations_give_clear_errors(tmp_path, where, message):
    path = where.format(tmp=tmp_path)
    with pytest.raises(StoreLocationError, match=message.format(tmp=tmp_path)):
        StudyStore.create(path, default_config())
    assert not os.path.exists(path)


def test_a_directory_that_is_not_writable_is_refused_before_anything_is_created(tmp_path, monkeypatch):
    real_access = os.access
    monkeypatch.setattr(
        data.store.connection.os, "access", lambda p, mode: False if str(p) == str(tmp_path) else real_access(p, mode)
    )
    with pytest.raises(StoreLocationError, match=f"the directory {tmp_path} is not writable"):
        StudyStore.create(tmp_path / "study.sqlite", default_config())
    assert list(tmp_path.iterdir()) == []


def test_bad_inputs_leave_existing_data_intact(store, ledger, store_path, forms, tmp_path, begin_at):
    phase = begin_at("questionnaire-1-PL-tlx")
    store.flush()
    before = list(store.connection.iterdump())
    bad_config = tmp_path / "bad.toml"
    bad_config.write_text('[study]\nconditions = ["PL", "XQ"]\n')
    with pytest.raises(ConfigError, match="field 'study.conditions': unknown condition 'XQ'"):
        load_config(bad_config)
    bad_config.write_text("[study\n")
    with pytest.raises(ConfigError, match="not valid TOML"):
        load_config(bad_config)
    with pytest.raises(DuplicateParticipantError):
        ledger.add_participant("P001")
    with pytest.raises(AnswerError, match="expected a multiple of 5 between 0 and 100, got 101"):
        ledger.record_questionnaire("P001", "tlx", {**forms["tlx"], "mental_demand": 101}, phase_id=phase.id)
    with pytest.raises(StoreExistsError):
        StudyStore.create(store_path, default_config())
    with pytest.raises(StoreLockedError):
        StudyStore.open(store_path)
    assert list(store.connection.iterdump()) == before
    assert store.connection.execute("PRAGMA integrity_check").fetchone() == ("ok",)


def wait_for(condition, seconds=3.0):
    deadline = time.monotonic() + seconds
    while not condition():
        assert time.monotonic() < deadline, "not within the time"
        time.sleep(0.005)


@pytest.fixture
def fsyncs(monkeypatch):
    """Every fsync of the store's WAL: (thread name, monotonic time)."""
    calls = []
    real = data.store.durability._fsync

    def fsync(fd):
        calls.append((threading.current_thread().name, time.monotonic()))
        real(fd)

    monkeypatch.setattr(data.store.durability, "_fsync", fsync)
    return calls


def test_a_worker_syncs_steps_within_the_interval_other_records_at_once_never_the_caller(store_path, make_step, fsyncs):
    store = StudyStore.create(store_path, sync_interval_s=1.5)
    assert [who for who, _ in fsyncs] == ["MainThread"]  # the new file, before create returns
    StudyLedger(store).add_simulated_participant("sim")
    session_id = store.start_session(SessionRecord("sim", "simulated", "skiing", 0.0, condition="EAQ"))
    wait_for(lambda: not store.unsynced, 1.0)  # at once, by the worker (well within its 1.5 s)
    synced_at = fsyncs[-1][1]
    for index in range(10):
        store.append_step(make_step(session_id, index))
    assert store.unsynced and fsyncs[-1][1] == synced_at  # steps wait for the interval
    wait_for(lambda: not store.unsynced, 3.0)
    assert fsyncs[-1][1] - synced_at >= 1.4  # one interval after the worker's last fsync
    store.append_step(make_step(session_id, 10))
    store.log_event(EventRecord("pause", 1.0))  # an event: synced at once, with the step before it
    wait_for(lambda: not store.unsynced, 1.0)
    store.append_step(make_step(session_id, 11))
    before = len(fsyncs)
    store.close()  # closing syncs what is pending, in the caller, and stops the worker
    assert fsyncs[before:] and fsyncs[-1][0] == "MainThread"
    assert {who for who, _ in fsyncs[1:before]} == {"icreate-store-fsync"}
    assert not any(t.name == "icreate-store-fsync" for t in threading.enumerate())


def test_a_failed_background_fsync_stops_the_writing_in_one_line_and_what_was_stored_stays(
    store_path, make_step, monkeypatch
):
    store = StudyStore.create(store_path, sync_interval_s=0.2)
    StudyLedger(store).add_simulated_participant("sim")
    session_id = store.start_session(SessionRecord("sim", "simulated", "skiing", 0.0, condition="EAQ"))

    def failing(fd):
        raise OSError(errno.EIO, "Input/output error")

    monkeypatch.setattr(data.store.durability, "_fsync", failing)
    store.append_step(make_step(session_id, 0))
    wait_for(lambda: store.fault is not None)
    assert isinstance(store.fault, StoreIOError) and "while syncing the records to the disk" in str(store.fault)
    with pytest.raises(StoreIOError, match="after a fault"):
        store.append_step(make_step(session_id, 1))
    store.close()  # without the final sync
    with StudyStore.open(store_path, read_only=True) as reader:
        assert [s.step_index for s in reader.steps(session_id)] == [0]


def test_the_caller_never_waits_for_a_slow_disk(store_path, make_step, monkeypatch):
    real = data.store.durability._fsync

    def slow(fd):  # a busy disk: one fsync took 261 ms on a loaded machine
        time.sleep(0.3)
        real(fd)

    store = StudyStore.create(store_path, sync_interval_s=0.05)
    StudyLedger(store).add_simulated_participant("sim")
    session_id = store.start_session(SessionRecord("sim", "simulated", "skiing", 0.0, condition="EAQ"))
    monkeypatch.setattr(data.store.durability, "_fsync", slow)
    longest = 0.0
    for index in range(40):
        start = time.perf_counter()
        store.append_step(make_step(session_id, index))
        if index % 10 == 9:
            store.append_episode(EpisodeRecord(session_id, index // 10, -1.0, 10))
        longest = max(longest, time.perf_counter() - start)
        time.sleep(0.01)
    assert longest < 0.2, f"an append waited {longest:.3f} s"
    store.close()


def test_a_file_refused_as_not_a_store_is_closed_at_once(tmp_path):
    """Not left to the garbage collector: an open reader would keep a writer's -wal from being removed at its close."""
    path = tmp_path / "other.sqlite"
    with contextlib.closing(sqlite3.connect(path)) as other:
        other.execute("CREATE TABLE x (a)")
    descriptors = len(os.listdir("/proc/self/fd"))
    gc.disable()
    try:
        for _ in range(3):
            with pytest.raises(NotAStoreError):
                StudyStore.open(path, read_only=True)
        assert len(os.listdir("/proc/self/fd")) == descriptors
    finally:
        gc.enable()
