"""A refused start writes nothing: every table of the store, row for row, and its file, byte for byte, stay as they were.

The store has a participant and a session a crash left running. Each refusal
(an id against the id rule, a taken id in either case, resuming an unknown id, a
configuration that is not the store's) exits with status 2 and one line, before
the store is opened for writing; so no ``store_opened`` or ``app_exit`` event is
written and the crashed session is not marked interrupted. An accepted start
afterwards does recover it.
"""

import contextlib
import sqlite3

import pytest

from app.cli import main
from app.locations import read_config
from data import SessionRecord, StudyLedger, StudyStore

CONFIG = '[study]\nname = "refusals"\ntask = "cartpole"\n'
OTHER_CONFIG = '[study]\nname = "other"\ntask = "cartpole"\nsession_minutes = 3\n'


def every_row(path):
    """The rows of every table of the store at ``path`` (read through a read-only connection)."""
    with contextlib.closing(sqlite3.connect(f"file:{path}?mode=ro", uri=True)) as connection:
        tables = [row[0] for row in connection.execute("SELECT name FROM sqlite_master WHERE type = 'table'")]
        return {table: sorted(connection.execute(f'SELECT * FROM "{table}"').fetchall(), key=repr) for table in tables}


@pytest.fixture
def crashed_study(tmp_path):
    """A study store with participant P001 whose teaching session is still 'running', as a crash leaves it."""
    config_path, store_path = tmp_path / "study.toml", tmp_path / "study.sqlite"
    config_path.write_text(CONFIG, encoding="utf-8")
    (tmp_path / "other.toml").write_text(OTHER_CONFIG, encoding="utf-8")
    with StudyStore.create(store_path, read_config(config_path)) as store:
        StudyLedger(store).add_participant("P001", wall_time=1.7e9)
        session_id = store.start_session(SessionRecord("P001", "teaching", "cartpole", 1.7e9, condition="PL", seed=1))
    with StudyStore.open(store_path, read_only=True) as reader:
        assert reader.session(session_id).status == "running"
    return store_path, session_id


REFUSALS = [
    (["--participant", "bad id!"], "expected a participant id of 1-32 ASCII letters"),
    (["--participant", "P001"], "participant 'P001' exists already; resume that participant"),
    (["--participant", "p001"], "exists already as 'P001' (ids ignore case)"),
    (["--resume", "P404"], "cannot resume 'P404': no such participant"),
    (["--config", "{other}", "--participant", "P002"], "differs from the one"),
]


@pytest.mark.parametrize(
    ("extra", "message"), REFUSALS, ids=["id-rule", "taken", "taken-other-case", "resume", "config"]
)
def test_a_refused_start_changes_nothing_in_the_store(crashed_study, extra, message, capsys):
    store_path, session_id = crashed_study
    extra = [part.format(other=store_path.parent / "other.toml") for part in extra]
    rows, content = every_row(store_path), store_path.read_bytes()
    assert main(["study", "--store", str(store_path), *extra, "--headless", "--frame-limit", "1"]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1, err
    assert every_row(store_path) == rows
    assert store_path.read_bytes() == content
    with StudyStore.open(store_path, read_only=True) as reader:
        assert reader.session(session_id).status == "running"  # not recovered by a start that did not happen
        assert not reader.events(kind="store_opened") and not reader.events(kind="app_exit")


def test_an_id_against_the_rule_is_not_offered_a_resume(crashed_study, capsys):
    assert main(["study", "--store", str(crashed_study[0]), "--participant", "P 1", "--headless"]) == 2
    assert "--resume" not in capsys.readouterr().err


def test_an_accepted_start_after_the_refusals_recovers_the_crashed_session(crashed_study):
    store_path, session_id = crashed_study
    for extra, _ in REFUSALS[:4]:
        assert main(["study", "--store", str(store_path), *extra, "--headless", "--frame-limit", "1"]) == 2
    assert main(["study", "--store", str(store_path), "--resume", "P001", "--headless", "--frame-limit", "1"]) == 0
    with StudyStore.open(store_path, read_only=True) as reader:
        assert reader.session(session_id).status == "interrupted"
        assert [e.session_id for e in reader.events(kind="session_interrupted")] == [session_id]
        assert len(reader.events(kind="store_opened")) == 1
        assert [e.payload["reason"] for e in reader.events(kind="app_exit")] == ["frame limit"]


def test_a_simulated_teacher_store_is_refused_without_being_opened_for_writing(tmp_path, capsys):
    store_path = tmp_path / "runs.sqlite"
    StudyStore.create(store_path).close()
    rows = every_row(store_path)
    assert main(["study", "--store", str(store_path), "--participant", "P001", "--frame-limit", "1"]) == 2
    assert "a store of simulated-teacher runs, not of a user study" in capsys.readouterr().err
    assert every_row(store_path) == rows


def test_a_refused_start_of_a_new_study_or_play_store_creates_no_file(tmp_path, capsys):
    new = str(tmp_path / "new.sqlite")
    assert main(["study", "--store", new, "--participant", "bad id!", "--frame-limit", "1"]) == 2
    assert "expected a participant id" in capsys.readouterr().err
    assert main(["study", "--store", new, "--resume", "P001", "--frame-limit", "1"]) == 2
    assert "cannot resume 'P001': no such participant" in capsys.readouterr().err
    play = str(tmp_path / "play.sqlite")
    assert main(["play", "--store", play, "--participant", "bad id!", "--frame-limit", "1"]) == 2
    assert "--participant: expected a participant id" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []  # no store, no lock file, no default configuration
