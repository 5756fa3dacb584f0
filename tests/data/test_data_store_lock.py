"""One writer per store file, whatever the path: symlinks and hard links lead to the same lock.

Each second writer is refused with ``StoreLockedError`` naming the holder's pid
(this process, or a real second process), while the first keeps writing.
"""

import os
import textwrap

import pytest

from data import (
    StoreLocationError,
    StoreLockedError,
    StudyStore,
    identity_lock_path_for,
    lock_path_for,
)

WRITER_ON_REQUEST = textwrap.dedent("""
    import sys
    from data import StudyLedger, StudyStore

    store = StudyStore.open(sys.argv[1])
    print("holding", flush=True)
    for line in sys.stdin:  # each line: a participant id to register
        StudyLedger(store).add_participant(line.strip())
        print("added", line.strip(), flush=True)
    store.close()
""")


def other_name(store_path, how):
    """Another path to the same store file: a symlink to it, a symlink to its folder, or a hard link beside it."""
    if how == "symlink to the file":
        alias = store_path.with_name("alias.sqlite")
        alias.symlink_to(store_path)
    elif how == "symlink to its folder":
        folder = store_path.parent.parent / f"{store_path.parent.name}-alias"
        folder.symlink_to(store_path.parent, target_is_directory=True)
        alias = folder / store_path.name
    else:
        alias = store_path.with_name("linked.sqlite")
        os.link(store_path, alias)
    return alias


NAMES = ("symlink to the file", "symlink to its folder", "hard link")


@pytest.mark.parametrize("how", NAMES)
def test_a_second_writer_through_another_name_is_refused_and_the_first_keeps_writing(store, ledger, store_path, how):
    alias = other_name(store_path, how)
    with pytest.raises(StoreLockedError, match=f"open for writing by process {os.getpid()}") as caught:
        StudyStore.open(alias)
    assert caught.value.pid == os.getpid()
    if how == "hard link":
        assert "through another name of the same file (a hard link)" in str(caught.value)
    ledger.add_participant("P001")  # the first writer goes on
    assert store.connection.execute("PRAGMA integrity_check").fetchone() == ("ok",)
    # Readers are welcome, through a symlink too (a reader through a hard link in this process would meet
    # SQLite's "disk I/O error": it keeps a -wal per name).
    with StudyStore.open(store_path if how == "hard link" else alias, read_only=True) as reader:
        assert [p.participant_id for p in reader.participants()] == ["P001"]


def test_a_reader_through_a_hard_link_of_a_store_being_written_is_refused_naming_the_writer(store, ledger, store_path):
    ledger.add_participant("P001")  # in the writer's -wal: the hard link's own -wal would not show it
    alias = other_name(store_path, "hard link")
    with pytest.raises(StoreLockedError, match=f"open for writing by process {os.getpid()} through another name"):
        StudyStore.open(alias, read_only=True)
    assert not any(alias.with_name(f"{alias.name}{suffix}").exists() for suffix in ("-wal", "-shm"))
    with StudyStore.open(store_path, read_only=True) as reader:  # through the name being written: welcome
        assert [p.participant_id for p in reader.participants()] == ["P001"]
    store.close()
    with StudyStore.open(alias, read_only=True) as reader:  # once the writer has closed (and checkpointed)
        assert [p.participant_id for p in reader.participants()] == ["P001"]


def test_writers_in_other_processes_are_refused_through_symlinks_and_hard_links(store, store_path, python_child):
    store.close()
    child = python_child(WRITER_ON_REQUEST, store_path)
    try:
        assert child.stdout.readline() == "holding\n", child.stderr.read()
        for how in NAMES:
            with pytest.raises(StoreLockedError, match=f"open for writing by process {child.pid}") as caught:
                StudyStore.open(other_name(store_path, how))
            assert caught.value.pid == child.pid
        child.stdin.write("P001\n")
        child.stdin.flush()
        assert child.stdout.readline() == "added P001\n"  # the holder kept writing
    finally:
        child.stdin.close()
        child.wait(timeout=30)
    assert child.returncode == 0, child.stderr.read()
    with StudyStore.open(store_path, read_only=True) as reader:
        assert [p.participant_id for p in reader.participants()] == ["P001"]
        assert reader.connection.execute("PRAGMA integrity_check").fetchone() == ("ok",)


def test_a_store_with_a_second_name_in_another_folder_is_not_opened_for_writing(store, ledger, store_path, tmp_path):
    ledger.add_participant("P001")
    store.close()
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    linked = elsewhere / "linked.sqlite"
    os.link(store_path, linked)
    for name in (store_path, linked):
        with pytest.raises(StoreLocationError, match=r"has 2 names \(hard links to one file\).*corrupts the study"):
            StudyStore.open(name)
    with StudyStore.open(linked, read_only=True) as reader:
        assert reader.participant("P001").order_id == 0
    linked.unlink()
    with StudyStore.open(store_path) as writer:  # one name again: writable
        assert writer.participant("P001").order_id == 0


def test_the_locks_sit_next_to_the_real_path_and_name_the_holder(store, store_path, tmp_path):
    alias = other_name(store_path, "symlink to its folder")
    assert lock_path_for(alias) == lock_path_for(store_path) == store_path.with_name("study.sqlite.lock")
    assert identity_lock_path_for(alias) == identity_lock_path_for(store_path)
    info = os.stat(store_path)
    assert identity_lock_path_for(store_path).name == f".icreate-writer-{info.st_dev}-{info.st_ino}.lock"
    for lock in (lock_path_for(store_path), identity_lock_path_for(store_path)):
        assert lock.read_text().strip() == str(os.getpid())
    store.close()
    with StudyStore.open(alias) as writer:  # through the symlink once the first writer closed
        assert writer.path == alias
