"""The ``study`` and ``play`` commands: the embedded default study, the setup screen, free play, clear errors."""

import json

import pytest

from app.cli import build_parser, main
from data import StudyStore
from learner import profile_settings
from study_protocol import default_config


def test_with_no_arguments_the_default_study_is_created_and_the_setup_screen_opens(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["study", "--frame-limit", "3"]) == 0  # a newcomer's one command (a frame limit to stop it here)
    assert (tmp_path / "studies" / "default.toml").is_file()
    with StudyStore.open(tmp_path / "studies" / "default.sqlite", read_only=True) as store:
        assert store.config.conditions == ("PL", "EQ", "AQ", "EAQ", "EAQPR") and store.config.task == "skiing"
        assert store.participants() == ()
        assert [e.payload["reason"] for e in store.events(kind="app_exit")] == ["frame limit"]
    assert "frame limit" in capsys.readouterr().out
    assert main(["study", "--frame-limit", "2"]) == 0  # the second time the same study opens again


def test_the_setup_screen_creates_the_suggested_participant_of_a_dry_run_in_its_own_store(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    log = tmp_path / "script.json"
    assert (
        main(["study", "--headless", "--script", "--time-scale", "6", "--frame-limit", "60", "--script-log", str(log)])
        == 0
    )
    assert not (tmp_path / "studies" / "default.sqlite").exists()  # the default study stays empty of people
    with StudyStore.open(tmp_path / "studies" / "dry-run.sqlite", read_only=True) as store:
        (participant,) = store.participants()
        assert (participant.participant_id, participant.kind, participant.order_id) == ("SCRIPT001", "scripted", 0)
        assert store.phase_history("SCRIPT001")[0].phase_id == "consent"
        assert [e.kind for e in store.events("SCRIPT001")][:3] == ["participant_start", "study_texts", "consent"]
    actions = [a[2] for a in json.loads(log.read_text())["actions"]]
    assert actions[:3] == ["create the suggested participant", "click begin", "click agree"]


def test_a_scripted_run_is_refused_the_default_study_store(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    args = ["study", "--headless", "--script", "--store", "studies/default.sqlite", "--frame-limit", "3"]
    assert main(args) == 2
    assert "takes people only" in capsys.readouterr().err
    assert not (tmp_path / "studies" / "default.sqlite").exists()


def test_play_teaches_any_task_with_the_same_screen_and_store(tmp_path):
    store_path = tmp_path / "play.sqlite"
    assert (
        main(
            [
                "play",
                "--task",
                "cartpole",
                "--condition",
                "EAQPR",
                "--minutes",
                "0.2",
                "--headless",
                "--script",
                "--time-scale",
                "6",
                "--store",
                str(store_path),
                "--learner",
                "episode_update_steps=20",
                "--evaluation-episodes",
                "1",
                "--seed",
                "4",
            ]
        )
        == 0
    )
    with StudyStore.open(store_path, read_only=True) as store:
        (session,) = store.sessions("demo")
        assert store.participant("demo").kind == "scripted"  # a script playing is never filed as a person
        assert (session.task, session.condition, session.status, session.seed) == ("cartpole", "EAQPR", "completed", 4)
        assert session.settings["mode"] == "play"
        steps = store.steps(session.session_id)
        episodes = store.episodes(session.session_id)
        assert 60 < len(steps) <= 121 and any(s.feedback_kind for s in steps)  # 12 s at 10 Hz, minus pauses
        assert len([e for e in episodes if not e.evaluation]) >= 2  # CartPole episodes are short: several updates
        assert [e.evaluation for e in episodes].count(True) == 1


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["study", "--participant", "P1", "--resume", "P1"], "not allowed with argument"),
        (["play", "--learner", "nonsense"], "argument --learner: expects NAME=VALUE"),
        (["play", "--learner", "device=cuda"], "device: expected a number or true/false, none, a quoted"),
        (["play", "--window", "big"], "expected WIDTHxHEIGHT"),
        (["play", "--update-interval", "0"], "argument --update-interval: expected a finite number of seconds > 0"),
        (["play", "--update-interval", "inf"], "argument --update-interval: expected a finite number of seconds > 0"),
    ],
)
def test_bad_arguments_are_refused_by_the_parser(argv, message, capsys):
    with pytest.raises(SystemExit) as exit_info:
        build_parser().parse_args(argv)
    assert exit_info.value.code == 2
    assert message in capsys.readouterr().err


def test_user_errors_are_one_clear_line(tmp_path, capsys):
    config = tmp_path / "other.toml"
    config.write_text('[study]\nname = "other"\nsession_minutes = 3\n', encoding="utf-8")
    store = tmp_path / "study.sqlite"
    assert main(["study", "--store", str(store), "--frame-limit", "1"]) == 0
    assert main(["study", "--store", str(store), "--config", str(config), "--frame-limit", "1"]) == 2
    assert "differs from the one" in capsys.readouterr().err
    assert main(["study", "--store", str(store), "--resume", "P404", "--frame-limit", "1"]) == 2
    assert "cannot resume 'P404': no such participant" in capsys.readouterr().err
    assert main(["play", "--learner", "no_such_setting=1", "--frame-limit", "1"]) == 2
    assert "unknown learner settings ['no_such_setting']" in capsys.readouterr().err
    assert main(["play", "--condition", "XYZ", "--frame-limit", "1", "--store", str(tmp_path / "p.sqlite")]) == 2
    assert "unknown condition 'XYZ'" in capsys.readouterr().err


def test_a_generated_participant_id_and_the_order_it_gets(tmp_path):
    store = tmp_path / "study.sqlite"
    argv = ["study", "--store", str(store), "--new-participant", "--headless", "--script", "--time-scale", "6"]
    for _ in range(2):  # two runs, two new participants
        assert main([*argv, "--frame-limit", "40"]) == 0
    with StudyStore.open(store, read_only=True) as reader:
        assert [(p.participant_id, p.order_id) for p in reader.participants()] == [("SCRIPT001", 0), ("SCRIPT002", 1)]
        assert reader.schedule("SCRIPT002").conditions == reader.allocation.order(1)


def test_play_trains_and_evaluates_at_the_normal_priority(tmp_path):
    """A lowered (nice +10) update starved behind any other busy program: goalkeeper waited 6-14 s per update."""
    import os
    import threading

    from app.play import PlayRequest
    from app.runner import run_play
    from app.settings import AppSettings, LiveSettings, RunSettings, ScriptSettings

    seen = []

    def observe(frame):
        main = os.getpriority(os.PRIO_PROCESS, threading.main_thread().native_id)
        for thread in threading.enumerate():
            if thread.name.startswith(("icreate-update", "icreate-evaluation")) and thread.native_id:
                seen.append((thread.name.split("_")[0], os.getpriority(os.PRIO_PROCESS, thread.native_id) - main))

    settings = AppSettings(
        run=RunSettings(clock="stepped", time_scale=6.0, headless=True),
        live=LiveSettings(evaluation_episodes=1, learner_overrides=(("episode_update_steps", 20),)),
        script=ScriptSettings(seed=0),
    )
    request = PlayRequest("EAQPR", minutes=0.2, store_path=tmp_path / "play.sqlite")
    assert run_play(settings, request, "cartpole", observer=observe).reason == "finished"
    assert {name for name, _ in seen} >= {"icreate-update"}
    assert {difference for _, difference in seen} == {0}


def test_play_updates_within_episodes_with_an_update_interval(tmp_path):
    store_path = tmp_path / "play.sqlite"
    argv = ["play", "--task", "cartpole", "--condition", "EAQ", "--minutes", "0.1", "--headless", "--script"]
    argv += ["--time-scale", "6", "--store", str(store_path), "--learner", "episode_update_steps=20"]
    assert main([*argv, "--update-interval", "0.5", "--evaluation-episodes", "0"]) == 0
    with StudyStore.open(store_path, read_only=True) as store:
        (session,) = store.sessions("demo")
        assert session.settings["update_interval_s"] == 0.5 and session.status == "completed"
        (end,) = store.events(kind="session_end")
        assert end.payload["in_episode_updates"] > 0


def test_play_teaches_with_the_study_profile_unless_told_another(tmp_path):
    argv = ["play", "--task", "cartpole", "--condition", "EAQ", "--minutes", "0.05", "--headless", "--script"]
    argv += ["--time-scale", "6", "--evaluation-episodes", "0", "--learner", "episode_update_steps=20"]
    stored = {}
    for name, extra in (("default", []), ("regularised", ["--profile", "regularised"])):
        store_path = tmp_path / f"{name}.sqlite"
        assert main([*argv, "--store", str(store_path), *extra]) == 0
        with StudyStore.open(store_path, read_only=True) as store:
            (session,) = store.sessions("demo")
            stored[name] = session.settings
    study_profile = default_config().learner_profile
    assert stored["default"]["learner_profile"] == study_profile == "calibrated-skiing"
    assert stored["default"]["learner_settings"] == profile_settings(study_profile, episode_update_steps=20)
    assert stored["regularised"]["learner_profile"] == "regularised"
    assert stored["regularised"]["learner_settings"] == profile_settings("regularised", episode_update_steps=20)
    assert stored["default"]["learner_settings"] != stored["regularised"]["learner_settings"]
