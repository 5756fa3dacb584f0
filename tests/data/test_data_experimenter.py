"""``icreate participants`` and ``icreate export`` through the command line, and who ``icreate analyze`` leaves out."""

import io
import json

import pandas as pd
import pytest

from app.cli import main
from data import StudyLedger, StudyStore
from data.analysis.study import load_study
from data.experimenter import run_participants
from data.export_records import TABLE_NAMES


@pytest.fixture
def study(store_path, walk_plan):
    """A closed store: P001 finished, P002 at the practice, a pilot and a scripted participant finished."""
    from study_protocol import default_config

    with StudyStore.create(store_path, default_config()) as store:
        ledger = StudyLedger(store)
        for pid, kind in (("P001", "human"), ("P002", "human"), ("PILOT001", "pilot"), ("SCRIPT001", "scripted")):
            ledger.add_participant(pid, kind=kind)
        for pid in ("P001", "PILOT001", "SCRIPT001"):
            walk_plan(ledger, pid)
        walk_plan(ledger, "P002", until="practice")
    return store_path


def test_the_list_shows_kind_status_order_and_progress(study, capsys):
    assert main(["participants", str(study)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].split()[:5] == ["id", "kind", "status", "order", "progress"]
    rows = {line.split()[0]: line.split() for line in lines[1:]}
    assert rows["P001"][:5] == ["P001", "human", "finished", "#0", "32/32"]
    assert rows["P002"][:6] == ["P002", "human", "active", "#1", "3/32", "practice"]
    assert rows["PILOT001"][1:4] == ["pilot", "finished", "#0"]
    assert rows["SCRIPT001"][1] == "scripted"


def test_withdraw_exclude_and_note_keep_the_reason_and_are_listed(study, capsys):
    assert main(["participants", str(study), "--withdraw", "p002", "--reason", "felt unwell"]) == 0
    assert main(["participants", str(study), "--exclude", "P001", "--reason", "knew the agent from a pilot"]) == 0
    assert main(["participants", str(study), "--note", "P001", "asked about the smiley twice"]) == 0
    out = capsys.readouterr().out
    assert "P002 withdrawn (felt unwell)" in out and "P001 excluded from the analysis" in out
    assert main(["participants", str(study)]) == 0
    rows = {line.split()[0]: line for line in capsys.readouterr().out.splitlines()[1:]}
    assert "withdrawn: felt unwell" in rows["P002"] and "excluded: knew the agent from a pilot" in rows["P001"]
    with StudyStore.open(study, read_only=True) as store:
        assert [e.payload["text"] for e in store.events(kind="experimenter_note")] == ["asked about the smiley twice"]


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--withdraw", "P001"], "--withdraw: expected --reason TEXT"),
        (["--erase", "P001", "--reason", "asked"], "asks for confirmation at a terminal; add --yes"),
        (["--note", "P001", "x", "--reason", "y"], "--reason goes with"),
        (["--exclude", "P009", "--reason", "x"], "no participant 'P009'"),
        (["--yes"], "--reason and --yes go with"),
        (["--exclude", "P002", "--reason", "again"], "'P002' is excluded already"),
    ],
)
def test_refused_changes_say_why_and_change_nothing(study, capsys, monkeypatch, args, message):
    monkeypatch.setattr("sys.stdin", io.StringIO("P001\n"))  # not a terminal
    assert main(["participants", str(study), "--exclude", "P002", "--reason", "first"]) == 0
    with StudyStore.open(study, read_only=True) as store:
        before = len(store.events())
    assert main(["participants", str(study), *args]) == 2
    assert message in capsys.readouterr().err
    with StudyStore.open(study, read_only=True) as store:
        assert store.participant("P001").status == "finished" and len(store.events()) == before


def test_erasing_asks_to_type_the_id(study, capsys):
    from app.cli import build_parser

    args = build_parser().parse_args(["participants", str(study), "--erase", "P001", "--reason", "asked by e-mail"])
    prompts = []
    with pytest.raises(ValueError, match="not confirmed"):
        run_participants(args, ask=lambda prompt: prompts.append(prompt) or "P002")
    assert "This cannot be undone" in prompts[0] and "Type P001 to erase" in prompts[0]
    with StudyStore.open(study, read_only=True) as store:
        assert store.participant("P001").status == "finished"
    assert run_participants(args, ask=lambda prompt: "P001") == 0
    assert "P001 erased (" in capsys.readouterr().out
    with StudyStore.open(study, read_only=True) as store:
        assert store.participant("P001").status == "erased" and store.answers("P001") == ()
    assert main(["participants", str(study), "--erase", "P002", "--reason", "asked", "--yes"]) == 0


def test_the_export_writes_every_table_as_csv_and_parquet_and_never_overwrites(study, tmp_path, capsys):
    out = tmp_path / "export"
    assert main(["export", str(study), "--out", str(out)]) == 0
    for name in TABLE_NAMES:
        csv, parquet = pd.read_csv(out / f"{name}.csv"), pd.read_parquet(out / f"{name}.parquet")
        assert len(csv) == len(parquet)
    answers = pd.read_parquet(out / "answers.parquet")
    # every form of everyone, with the kind, the item text and the instrument version
    assert set(answers["participant_kind"]) == {"human", "pilot", "scripted"}
    assert len(answers) == 3 * 5 * (10 + 6 + 9)
    sus_q1 = answers[(answers["instrument"] == "sus") & (answers["item"] == "q1")].iloc[0]
    assert sus_q1["item_text"] == "I think that I would like to use this system frequently."
    assert sus_q1["version"] and sus_q1["position"] >= 1
    acceptance = answers[answers["instrument"] == "acceptance"]["item_text"]
    assert acceptance.str.contains(" - ").all()  # bipolar items read as their anchors
    participants = pd.read_csv(out / "participants.csv")
    assert list(participants["participant_id"]) == ["P001", "P002", "PILOT001", "SCRIPT001"]
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["schema_version"] == "2" and manifest["rows"]["forms"] == 45
    assert "observation" not in pd.read_csv(out / "steps.csv").columns
    assert main(["export", str(study), "--out", str(out)]) == 2
    assert "never overwrites files" in capsys.readouterr().err


def test_analyze_leaves_out_pilots_scripted_and_excluded_participants_and_says_so(study, tmp_path):
    with StudyStore.open(study) as store:
        StudyLedger(store).exclude("P002", reason="the wrong glasses")
    with StudyStore.open(study, read_only=True) as store:
        default = load_study(store)
        included = load_study(store, include=("pilot", "scripted"))
    assert set(default.scores["participant_id"]) == {"P001"}
    reasons = dict(zip(default.exclusions["participant_id"], default.exclusions["reason"], strict=True))
    assert reasons["PILOT001"].startswith("a pilot: not analysed unless asked for (icreate analyze --include pilot)")
    assert reasons["SCRIPT001"].startswith("a scripted participant (a dry run)")
    assert reasons["P002"] == "excluded by the experimenter: the wrong glasses"
    assert set(included.scores["participant_id"]) == {"P001", "PILOT001", "SCRIPT001"}
    assert set(included.exclusions["participant_id"]) >= {"P002"}
    assert not included.exclusions["reason"].str.startswith(("a pilot", "a scripted")).any()
    out = tmp_path / "report"
    assert main(["analyze", str(study), "--out", str(out)]) == 0
    report = (out / "report.md").read_text()
    assert "a pilot: not analysed unless asked for" in report and "excluded by the experimenter" in report
    with pytest.raises(SystemExit) as refused:
        main(["analyze", str(study), "--include", "robots"])
    assert refused.value.code == 2
