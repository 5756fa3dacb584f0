"""The study store: creation and opening rules, the schema, and records stored and read back as written."""

import sqlite3
from dataclasses import replace

import numpy as np
import pytest

from data import (
    EpisodeRecord,
    EventRecord,
    NotAStoreError,
    ParticipantRecord,
    PhaseAttempt,
    RecordError,
    SessionRecord,
    StoreExistsError,
    StoreLockedError,
    StoreNotFoundError,
    StoreStateError,
    StudyLedger,
    StudyStore,
    UnknownRecordError,
    decode_observation,
    encode_observation,
    identity_lock_path_for,
    lock_path_for,
)
from study_protocol import NO_FORMS, DuplicateParticipantError, ParticipantIdError, config_hash, default_config

TABLES = {
    "metadata",
    "study",
    "condition_orders",
    "participants",
    "assignments",
    "phases",
    "sessions",
    "steps",
    "episodes",
    "instruments",
    "forms",
    "answers",
    "text_answers",
    "step_audits",
    "events",
}


def test_a_new_store_holds_the_schema_config_orders_and_provenance(store, store_path):
    names = {r[0] for r in store.connection.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}
    assert names == TABLES
    assert store.connection.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
    assert store.config == replace(default_config(), forms=NO_FORMS)  # the store fixture's: the paper's protocol
    assert store.allocation.n_orders == 10
    metadata = store.metadata()
    assert metadata["schema_version"] == "2"
    assert metadata["config_hash"] == config_hash(store.config)
    assert metadata["package_version"] == "0.1.0"
    assert len(metadata["git_commit"]) in (0, 40)
    orders = store.connection.execute(
        "SELECT condition FROM condition_orders WHERE order_id = 5 ORDER BY position"
    ).fetchall()
    assert [r[0] for r in orders] == ["EAQ", "AQ", "EAQPR", "EQ", "PL"]
    assert lock_path_for(store_path).read_text().strip().isdigit()


def test_a_study_file_is_never_overwritten(store, ledger, store_path):
    ledger.add_participant("P001")
    store.close()
    with pytest.raises(StoreExistsError, match="exists already; a study file is never overwritten"):
        StudyStore.create(store_path, default_config())
    with StudyStore.open(store_path) as reopened:
        assert [p.participant_id for p in reopened.participants()] == ["P001"]


def test_opening_requires_an_existing_store(tmp_path):
    with pytest.raises(StoreNotFoundError, match="no study store at"):
        StudyStore.open(tmp_path / "missing.sqlite")
    assert not (tmp_path / "missing.sqlite").exists()
    other = tmp_path / "other.sqlite"
    sqlite3.connect(other).execute("CREATE TABLE t (x)").connection.close()
    with pytest.raises(NotAStoreError, match="is not a study store"):
        StudyStore.open(other)
    text = tmp_path / "notes.sqlite"
    text.write_text("not a database at all, just some text that is long enough" * 20)
    with pytest.raises(NotAStoreError):
        StudyStore.open(text)
    assert text.read_text().startswith("not a database")


def test_a_second_writer_is_refused_naming_the_holder_pid_and_readers_are_welcome(store, ledger, store_path):
    import os

    with pytest.raises(StoreLockedError, match=f"open for writing by process {os.getpid()}") as caught:
        StudyStore.open(store_path)
    assert caught.value.pid == os.getpid()
    ledger.add_participant("P001")
    with StudyStore.open(store_path, read_only=True) as reader:
        assert reader.read_only and reader.participant("P001").order_id == 0
        with pytest.raises(StoreStateError, match="open read-only"):
            StudyLedger(reader).add_participant("P002")
    store.close()
    with StudyStore.open(store_path) as writer:
        assert writer.participant("p001").participant_id == "P001"


def test_participants_get_consecutive_indices_orders_and_seeds(store, ledger):
    records = [ledger.add_participant(f"P{i:03d}") for i in range(12)]
    assert [r.participant_index for r in records] == list(range(12))
    assert [r.order_id for r in records] == [*range(10), 0, 1]
    schedule = store.schedule("P003")
    assert schedule.conditions == ("EAQ", "EAQPR", "AQ", "PL", "EQ")
    assert schedule.seed("EAQ") == schedule.seed("PL") == 3891623322  # paired seeds (a new study's default)
    assert store.participant("P003").practice_seed == 281775722
    with pytest.raises(DuplicateParticipantError, match="participant 'P003' exists already"):
        ledger.add_participant("P003")
    with pytest.raises(DuplicateParticipantError, match="exists already as 'P003'"):
        ledger.add_participant("p003")
    with pytest.raises(ParticipantIdError):
        ledger.add_participant("P 3")
    assert len(store.participants()) == 12
    with pytest.raises(UnknownRecordError, match="no participant 'P999'"):
        store.participant("P999")


def test_steps_and_episodes_read_back_as_written(store, ledger, make_step):
    ledger.add_simulated_participant("sim")
    session_id = store.start_session(
        SessionRecord("sim", "simulated", "skiing", 1.0, condition="ICREATe", seed=11, settings={"mistake_rate": 0.1})
    )
    ram = np.arange(128, dtype=np.uint8)
    written = [
        make_step(
            session_id,
            0,
            observation=encode_observation(ram),
            env_reward=-1.5,
            feedback_kind="correction",
            feedback_label=2,
            executed_action=2,
            epistemic_uncertainty=0.4,
            aleatoric_uncertainty=0.05,
            query=True,
            query_cause="epistemic",
            updated=True,
        ),
        make_step(session_id, 1, feedback_kind="reward", feedback_label=1, passive=False),
        make_step(session_id, 2, passive=True, observation=None),
    ]
    store.append_step(written[0])
    store.append_steps(written[1:])
    episode = EpisodeRecord(
        session_id,
        0,
        -1.5,
        3,
        corrections=1,
        rewards=1,
        passive_rewards=1,
        queries_epistemic=1,
        queries_total=1,
        uncertain_ratio_epistemic=1 / 3,
        uncertain_ratio_any=1 / 3,
        wall_time=4.0,
    )
    store.append_episode(episode)
    read = store.steps(session_id)
    assert read == tuple(written)
    np.testing.assert_array_equal(decode_observation(read[0].observation), ram)
    assert store.episodes(session_id) == (episode,)
    session = store.session(session_id)
    assert (session.condition, session.seed, session.status, dict(session.settings)) == (
        "ICREATe",
        11,
        "running",
        {"mistake_rate": 0.1},
    )


def test_records_only_go_to_running_sessions_and_duplicates_are_refused(store, ledger, make_step):
    ledger.add_simulated_participant("sim")
    session_id = store.start_session(SessionRecord("sim", "simulated", "pong", 1.0, condition="EAQ"))
    store.append_step(make_step(session_id, 0))
    with pytest.raises(RecordError, match="step 0 of session 1 cannot be stored: UNIQUE constraint failed"):
        store.append_step(make_step(session_id, 0, policy_action=2))
    with pytest.raises(RecordError):
        store.append_steps([make_step(session_id, 1), make_step(session_id, 0)])
    assert [s.step_index for s in store.steps(session_id)] == [0]  # the failed batch left nothing behind
    store.end_session(session_id)
    with pytest.raises(StoreStateError, match="session 1 is completed; records go to running sessions only"):
        store.append_step(make_step(session_id, 1))
    with pytest.raises(StoreStateError, match="session 42 does not exist"):
        store.append_episode(EpisodeRecord(42, 0, 0.0, 0))
    assert store.steps(session_id)[0].policy_action == 1


def test_simulated_teacher_runs_share_the_store_without_a_study_config(tmp_path):
    with StudyStore.create(tmp_path / "sim.sqlite") as store:
        ledger = StudyLedger(store)
        assert store.config is None and "config_hash" not in store.metadata()
        with pytest.raises(StoreStateError, match="no study configuration"):
            ledger.add_participant("P001")
        first = ledger.add_simulated_participant("sim")
        assert ledger.add_simulated_participant("sim", exist_ok=True) == first
        with pytest.raises(DuplicateParticipantError):
            ledger.add_simulated_participant("sim")
        for seed in (1, 2):
            sid = store.start_session(
                SessionRecord("sim", "simulated", "enduro", 0.0, condition="HG-DAgger", seed=seed)
            )
            for episode in range(3):
                store.append_episode(EpisodeRecord(sid, episode, 10.0 * episode + seed, 100))
            store.end_session(sid)
        runs = store.sessions("sim")
        assert [(s.condition, s.seed, s.status) for s in runs] == [
            ("HG-DAgger", 1, "completed"),
            ("HG-DAgger", 2, "completed"),
        ]
        assert [e.episode_return for e in store.episodes(runs[1].session_id)] == [2.0, 12.0, 22.0]


def test_events_keep_their_payload(store, ledger):
    ledger.add_participant("P001")
    event_id = store.log_event(
        EventRecord("pause", 12.5, participant_id="P001", monotonic_time=3.0, payload={"reason": "participant asked"})
    )
    store.log_event(EventRecord("window_close", 13.0, participant_id="P001"))
    events = store.events(participant_id="P001")
    assert [e.kind for e in events] == ["pause", "window_close"]
    assert events[0] == EventRecord("pause", 12.5, "P001", None, 3.0, {"reason": "participant asked"}, event_id)
    assert store.events(kind="window_close")[0].wall_time == 13.0
    with pytest.raises(RecordError, match="cannot be stored: FOREIGN KEY"):
        store.log_event(EventRecord("pause", 1.0, participant_id="nobody"))


def test_metadata_can_be_extended_but_not_overridden(tmp_path):
    with StudyStore.create(tmp_path / "a.sqlite", metadata={"app_version": "0.3"}) as store:
        assert store.metadata()["app_version"] == "0.3"
    with pytest.raises(RecordError, match="'schema_version' is written by the store itself"):
        StudyStore.create(tmp_path / "b.sqlite", metadata={"schema_version": "9"})
    assert not (tmp_path / "b.sqlite").exists()


def test_a_closed_store_refuses_work(store):
    store.close()
    store.close()
    with pytest.raises(StoreStateError, match="is closed"):
        store.participants()


def test_the_stored_configuration_is_the_one_given(tmp_path):
    config = replace(default_config(), conditions=("AQ", "PL", "EQ"), seed=5, decision_rate_hz=12.0)
    with StudyStore.create(tmp_path / "c.sqlite", config):
        pass
    with StudyStore.open(tmp_path / "c.sqlite", read_only=True) as store:
        assert store.config == config
        assert store.allocation.n_orders == 6


def test_paths_with_uri_characters_work(tmp_path):
    path = tmp_path / "pilot #1? 100%.sqlite"
    with StudyStore.create(path, default_config()) as store:
        StudyLedger(store).add_participant("P001")
    with StudyStore.open(path) as store:
        assert store.participant("P001").order_id == 0
    identity_lock = identity_lock_path_for(path).name  # the lock of the file's identity (hard links)
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        [identity_lock, "pilot #1? 100%.sqlite", "pilot #1? 100%.sqlite.lock"]
    )


def test_the_store_keeps_participants_and_phase_attempts_as_given(store, ledger):
    schedule = ledger.next_schedule()
    person = ParticipantRecord("P001", "human", 5.0, 0, schedule.order_id, schedule.practice_seed)
    with pytest.raises(RecordError, match="a pilot or a scripted participant and none for a simulated one"):
        store.append_participant(person)
    with pytest.raises(RecordError, match=r"expected a schedule with \(index, order id, practice seed\)"):
        store.append_participant(replace(person, practice_seed=1), schedule)
    assert store.append_participant(person, schedule) == person == store.participant("p001")
    assert store.schedule("P001") == schedule
    with pytest.raises(RecordError, match="participant 'P001' cannot be stored: UNIQUE constraint failed"):
        store.append_participant(replace(person, participant_index=1), replace(schedule, participant_index=1))
    store.start_phase_attempt(PhaseAttempt("P001", "consent", 1, "consent", 6.0, "started"))
    with pytest.raises(RecordError, match="attempt 1 at phase 'consent' of participant 'P001' cannot be stored"):
        store.start_phase_attempt(PhaseAttempt("P001", "consent", 1, "consent", 7.0, "started"))
    with pytest.raises(StoreStateError, match="session 9 does not exist; records go to running sessions only"):
        store.start_phase_attempt(
            PhaseAttempt("P001", "consent", 2, "consent", 7.0, "started"), interrupted_sessions=[9]
        )
    with pytest.raises(StoreStateError, match="has no begun attempt 2 at phase 'consent' to complete"):
        store.complete_phase_attempt("P001", "consent", 2)
    store.complete_phase_attempt("P001", "consent", 1, wall_time=8.0)
    assert store.phase_history("P001") == (PhaseAttempt("P001", "consent", 1, "consent", 6.0, "completed", 8.0),)
    store.set_participant_status("P001", "withdrawn", event=EventRecord("withdrawn", 9.0, participant_id="P001"))
    assert store.participant("P001").status == "withdrawn" and store.events(kind="withdrawn")[0].wall_time == 9.0
    with pytest.raises(RecordError, match="status 'gone' cannot be stored"):
        store.set_participant_status("P001", "gone")
