"""Step audits of simulated runs in the store: stored beside the steps, read back, exported, erased, and added
to a store made before them when it is opened for writing (every earlier record kept)."""

import sqlite3

import pytest

from data import EventRecord, RecordError, SessionRecord, StepAuditRecord, StepRecord, StudyLedger, StudyStore


def _steps(session_id, n):
    return [
        StepRecord(session_id, i, 0, i, float(i), 1e9 + i, policy_action=i % 3, executed_action=i % 3, env_reward=1.0)
        for i in range(n)
    ]


def _simulated_session(store):
    StudyLedger(store).add_simulated_participant("sim", exist_ok=True, wall_time=1e9)
    return store.start_session(SessionRecord("sim", "simulated", "cartpole", 1e9, condition="ICREATe", seed=0))


def test_audits_are_stored_beside_their_steps_and_read_back(tmp_path):
    with StudyStore.create(tmp_path / "s.sqlite") as store:
        session = _simulated_session(store)
        store.append_steps(_steps(session, 3))
        audits = [
            StepAuditRecord(session, 0, oracle_action=0, label_right=True, in_region=False),
            StepAuditRecord(session, 1, oracle_action=2),
            StepAuditRecord(session, 2),
        ]
        for audit in audits:
            store.append_step_audit(audit)
        assert store.step_audits(session) == tuple(audits)
        steps = store.steps(session)
        assert [a.agent_right(s) for a, s in zip(audits, steps, strict=True)] == [True, False, None]
        with pytest.raises(RecordError, match="expected a stored step without an audit"):
            store.append_step_audit(StepAuditRecord(session, 0))  # twice
        with pytest.raises(RecordError, match="expected a stored step without an audit"):
            store.append_step_audit(StepAuditRecord(session, 7))  # no such step
        with pytest.raises(RecordError, match="expected that step"):
            audits[0].agent_right(steps[1])
    with pytest.raises(RecordError, match="label_right: expected True or False"):
        StepAuditRecord(1, 0, label_right=1)


def test_the_steps_export_carries_the_audits_and_is_empty_where_none_was_made(tmp_path):
    from data.export_records import record_tables

    with StudyStore.create(tmp_path / "s.sqlite") as store:
        audited, unaudited = _simulated_session(store), _simulated_session(store)
        store.append_steps(_steps(audited, 2) + _steps(unaudited, 1))
        store.append_step_audit(StepAuditRecord(audited, 0, oracle_action=0, label_right=False, in_region=True))
        store.append_step_audit(StepAuditRecord(audited, 1, oracle_action=0))
        steps = record_tables(store)["steps"]
    assert steps["oracle_action"].isna().tolist() == [False, False, True]  # the unaudited session's step
    assert steps["oracle_action"].tolist()[:2] == [0, 0]
    assert steps["agent_right"].tolist()[:2] == [True, False]  # policy actions 0 and 1 against the oracle's 0
    assert steps["label_right"].isna().tolist() == [False, True, True] and not steps["label_right"][0]
    assert steps["in_region"].isna().tolist() == [False, True, True] and steps["in_region"][0]


def test_a_store_made_before_audits_gets_their_table_when_opened_for_writing_and_keeps_every_record(tmp_path):
    from data.export_records import record_tables

    path = tmp_path / "old.sqlite"
    with StudyStore.create(path) as store:
        session = _simulated_session(store)
        store.append_steps(_steps(session, 4))
        store.end_session(session)
    old = sqlite3.connect(path)
    with old:
        old.execute("DROP TABLE step_audits")  # the current schema version as it was before audits
    old.close()
    with StudyStore.open(path, read_only=True) as reader:
        before = reader.steps(session)
        assert reader.step_audits(session) == () and not reader.has_step_audits_table()
        exported = record_tables(reader)["steps"]
        assert exported["oracle_action"].isna().all() and exported["agent_right"].isna().all()
        assert len(exported) == 4
    with StudyStore.open(path) as store:
        assert store.has_step_audits_table() and store.metadata()["schema_version"] == "2"
        assert store.steps(session) == before  # every step as it was
        assert store.step_audits(session) == ()
        assert store.connection.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
        assert store.connection.execute("PRAGMA foreign_key_check").fetchall() == []
        again = _simulated_session(store)
        store.append_steps(_steps(again, 1))
        store.append_step_audit(StepAuditRecord(again, 0, oracle_action=1))
        assert store.step_audits(again) == (StepAuditRecord(again, 0, oracle_action=1),)


def test_erasing_a_participant_deletes_the_audits_of_their_steps(tmp_path):
    with StudyStore.create(tmp_path / "s.sqlite") as store:
        session = _simulated_session(store)
        store.append_steps(_steps(session, 2))
        store.append_step_audit(StepAuditRecord(session, 0, oracle_action=0))
        deleted = store.erase_participant("sim", event=EventRecord("erased", 1e9, participant_id="sim"))
        assert deleted["step_audits"] == 1 and deleted["steps"] == 2
        assert store.step_audits(session) == ()
