"""The study's learning settings reach every teaching session: decision rate, updates within episodes, profile.

A configuration with ``decision_rate_hz``, ``update_interval_s`` and
``learner_profile`` gives each session's plan that rate and interval and the
profile's learner settings with ``--learner`` on top, all stored with the session
(``session_start``); a file without them (written before they existed) runs as
then: the task's rate, updates at episode ends only, the learner's defaults.
"""

import pytest

from app.cli import main
from app.locations import ensure_default_config
from data import StudyStore
from tasks import get_task

BASE = '[study]\ntask = "cartpole"\nconditions = ["EAQ"]\nquestionnaires = ["sus"]\npractice_minutes = 0\n'
BASE += "session_minutes = 0.1\n"
NEW = BASE + 'decision_rate_hz = 12\nupdate_interval_s = 2\nlearner_profile = "expressive"\n'


@pytest.mark.parametrize(
    ("text", "overrides", "rate", "interval", "learner"),
    [
        (NEW, ["weight_decay=0.005"], 12.0, 2.0, {"weight_decay": 0.005}),  # --learner on top of the profile
        (NEW, [], 12.0, 2.0, {"weight_decay": 0.0}),
        (BASE, [], None, None, {}),  # a file of before: the task's rate, episode ends only, the defaults
    ],
    ids=["profile-and-override", "profile", "file-of-before"],
)
def test_each_session_stores_the_studys_rate_interval_and_learner_settings(
    tmp_path, text, overrides, rate, interval, learner
):
    config, store = tmp_path / "study.toml", tmp_path / "study.sqlite"
    config.write_text(text, encoding="utf-8")
    argv = ["study", "--store", str(store), "--config", str(config), "--participant", "P001", "--headless"]
    argv += ["--script", "--time-scale", "6", "--frame-limit", "400", "--learner", "episode_update_steps=20"]
    for pair in overrides:
        argv += ["--learner", pair]
    assert main(argv) == 0
    with StudyStore.open(store, read_only=True) as reader:
        (start,) = reader.events("P001", kind="session_start")
        (session,) = (s for s in reader.sessions("P001") if s.kind == "teaching")
    plan = start.payload
    assert plan["decision_rate_hz"] == (rate or get_task("cartpole").decision_rate_hz)
    assert session.settings["decision_rate_hz"] == plan["decision_rate_hz"]  # the plan's, its one writer
    assert plan["update_interval_s"] == interval
    assert plan["learner_settings"] == learner | {"episode_update_steps": 20}


def test_a_new_default_configuration_file_has_the_studys_learning_settings(tmp_path):
    config, created = ensure_default_config(tmp_path / "default.toml")
    assert created and (config.decision_rate_hz, config.update_interval_s, config.learner_profile) == (
        15.0,
        10.0,
        "calibrated-skiing",
    )
    text = (tmp_path / "default.toml").read_text(encoding="utf-8")
    assert "decision_rate_hz = 15\n" in text and 'learner_profile = "calibrated-skiing"\n' in text
