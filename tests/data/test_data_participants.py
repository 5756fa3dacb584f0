"""Participant kinds, the experimenter's records (withdraw, exclude, note, erase) and the upgrade of a version-1 store."""

import sqlite3

import pytest

from data import RecordError, StepRecord, StoreStateError, StudyLedger, StudyStore
from data.exports import scores_table
from data.ledger import STUDY_KINDS
from study_protocol import default_config

V1_PARTICIPANTS = """CREATE TABLE participants (
    participant_id    TEXT PRIMARY KEY NOT NULL COLLATE NOCASE,
    kind              TEXT NOT NULL CHECK (kind IN ('human','simulated')),
    participant_index INTEGER UNIQUE,
    order_id          INTEGER,
    practice_seed     INTEGER,
    status            TEXT NOT NULL DEFAULT 'active' CHECK (status IN ('active','withdrawn','finished')),
    created_wall      REAL NOT NULL,
    CHECK ((kind = 'human') = (participant_index IS NOT NULL))
)"""


def test_pilots_and_scripted_participants_are_numbered_apart_and_take_no_persons_order(ledger, store):
    pilot = ledger.add_participant("PILOT001", kind="pilot")
    script = ledger.add_participant("SCRIPT001", kind="scripted")
    second_pilot = ledger.add_participant("PILOT002", kind="pilot")
    person = ledger.add_participant("P001")
    assert [(p.participant_index, p.order_id) for p in (pilot, script, second_pilot, person)] == [
        (0, 0),
        (0, 0),
        (1, 1),
        (0, 0),
    ]
    # a pilot rehearses exactly what the person with the same index meets
    assert store.schedule("PILOT001") == store.schedule("P001")
    assert ledger.next_schedule().participant_index == 1 and ledger.next_schedule("pilot").participant_index == 2
    assert [p.kind for p in store.participants()] == ["human", "pilot", "pilot", "scripted"]
    assert set(scores_table(store)["participant_id"]) == {"P001"}  # only people are analysed by default
    assert set(scores_table(store, kinds=STUDY_KINDS)["participant_id"]) == {"P001", "PILOT001", "PILOT002", "SCRIPT001"}
    with pytest.raises(RecordError, match="expected a participant kind of human, pilot, scripted, got 'simulated'"):
        ledger.add_participant("S1", kind="simulated")


def test_a_withdrawal_needs_a_reason_and_happens_once(ledger, store):
    ledger.add_participant("P001")
    with pytest.raises(RecordError, match="withdraw: expected a reason"):
        ledger.withdraw("P001", reason=" ")
    ledger.withdraw("P001", reason="consent_declined")
    with pytest.raises(StoreStateError, match="'P001' is withdrawn already; nothing was changed"):
        ledger.withdraw("P001", reason="again")
    assert [e.payload["reason"] for e in store.events(kind="withdrawn")] == ["consent_declined"]


def test_exclusions_and_notes_are_events_that_keep_the_data(ledger, store, walk_plan):
    ledger.add_participant("P001")
    ledger.add_participant("P002")
    walk_plan(ledger, "P001")
    note = ledger.note("P001", "wore glasses; asked twice about the H key")
    excluded = ledger.exclude("P001", reason="did not understand the task")
    assert ledger.exclusions() == {"P001": "did not understand the task"}
    assert [n.payload["text"] for n in ledger.notes("P001")] == ["wore glasses; asked twice about the H key"]
    assert note.event_id < excluded.event_id and excluded.kind == "excluded"
    assert len(store.answers("P001")) == 5 * (10 + 6 + 9)  # excluding changes no record
    with pytest.raises(StoreStateError, match="excluded already"):
        ledger.exclude("P001", reason="twice")
    with pytest.raises(RecordError, match="expected some text"):
        ledger.note("P002", "  ")


def test_erasing_deletes_what_the_person_did_and_keeps_the_order_slot_and_an_audit_event(store_path, ledger, store):
    ledger.add_participant("P001")
    ledger.add_participant("P002")
    for pid in ("P001", "P002"):
        phase = ledger.progress(pid).current
        while phase.kind != "session":
            ledger.begin_phase(pid, phase.id)
            if phase.kind == "practice":
                store.end_session(ledger.start_phase_session(pid, phase.id))
            ledger.complete_phase(pid, phase.id)
            phase = ledger.progress(pid).current
        ledger.begin_phase(pid, phase.id)
        session = ledger.start_phase_session(pid, phase.id)
        store.append_steps(
            StepRecord(session, i, 0, i, float(i), 1e9 + i, policy_action=1, executed_action=1) for i in range(20)
        )
    secret = "a remark only P001's record holds: zebra-quartz-4471"
    ledger.note("P001", secret)
    for n in range(30):  # later records on the same pages, so the freed space is not simply reused
        ledger.note("P002", f"note {n} about the other participant")
    counts = ledger.erase_counts("P001")
    assert counts["sessions"] == 2 and counts["steps"] == 20
    deleted = ledger.erase("P001", reason="the participant asked by e-mail on 2026-12-17")
    assert deleted["steps"] == 20 and deleted["sessions"] == 2 and deleted["events"] >= 1
    person = store.participant("P001")
    assert (person.status, person.participant_index, person.order_id) == ("erased", 0, 0)
    assert store.sessions("P001") == () and store.phase_history("P001") == () and store.answers("P001") == ()
    assert [e.kind for e in store.events("P001")] == ["erased"]
    audit = store.events("P001")[0].payload
    assert audit["reason"] == "the participant asked by e-mail on 2026-12-17" and audit["records"] == counts
    assert len(store.sessions("P002")) == 2 and len(store.steps(store.sessions("P002")[-1].session_id)) == 20
    assert store.schedule("P001").order_id == 0  # the slot stays: the next person gets the next order
    assert ledger.add_participant("P003").order_id == 2
    assert ledger.progress("P001").current is None
    with pytest.raises(StoreStateError, match="erased already"):
        ledger.erase("P001", reason="twice")
    store.close()
    on_disk = b"".join(path.read_bytes() for path in store_path.parent.glob("study.sqlite*") if path.is_file())
    assert secret.encode() not in on_disk  # overwritten, not left in a free page or the write-ahead log


def _make_version_1_store(path):
    """A store as version 1 of the schema made it: the old participants table, schema_version 1."""
    with StudyStore.create(path, default_config()) as store:
        ledger = StudyLedger(store)
        ledger.add_participant("P001")
        ledger.add_participant("P002")
        ledger.withdraw("P002", reason="left")
        ledger.add_simulated_participant("sim")
    connection = sqlite3.connect(path, isolation_level=None)
    connection.execute("PRAGMA foreign_keys = OFF")
    connection.execute("BEGIN")
    connection.execute(V1_PARTICIPANTS.replace("CREATE TABLE participants", "CREATE TABLE old", 1))
    connection.execute("INSERT INTO old SELECT * FROM participants")
    connection.execute("DROP TABLE participants")
    connection.execute("ALTER TABLE old RENAME TO participants")
    connection.execute("UPDATE metadata SET value = '1' WHERE key = 'schema_version'")
    connection.execute("COMMIT")
    connection.close()


def test_a_version_1_store_is_read_as_it_is_and_upgraded_when_opened_for_writing(tmp_path):
    path = tmp_path / "old.sqlite"
    _make_version_1_store(path)
    with StudyStore.open(path, read_only=True) as reader:
        before = reader.participants()
        assert reader.metadata()["schema_version"] == "1"
    with StudyStore.open(path) as store:
        assert store.participants() == before  # every row as it was
        assert store.metadata()["schema_version"] == "2"
        assert store.events(kind="store_opened")[-1].payload["schema_upgraded"] == [1, 2]
        assert StudyLedger(store).add_participant("PILOT001", kind="pilot").participant_index == 0
        assert store.connection.execute("PRAGMA foreign_key_check").fetchall() == []
        assert store.connection.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
    with StudyStore.open(path) as again:  # the second opening upgrades nothing
        assert "schema_upgraded" not in again.events(kind="store_opened")[-1].payload
