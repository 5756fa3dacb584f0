"""``icreate check``: the verdict from measured frame intervals (known answers), and the command end to end."""

import numpy as np
import pytest

from app.check import CheckResult, check_result, format_check
from app.cli import main
from session.live.frame_timing import FrameBudget
from study_protocol import default_config

FPS = 60.0


def result(intervals, *, baseline=(1 / FPS,) * 10, decisions=(0.001, 0.002, 0.003)):
    return check_result(
        np.array(baseline),
        np.array(intervals),
        np.array(decisions),
        fps=FPS,
        seconds=2.0,
        planned_rate_hz=15.0,
        learner_wait_s=0.25,
        updates=2,
        budget=FrameBudget(max_missed_share=0.02, max_longest_s=0.1),
    )


def test_a_paced_session_holds_and_one_freeze_breaks_the_budget():
    paced = result([1 / FPS] * 100)
    assert paced.holds and paced.missed == 0 and paced.longest_s == pytest.approx(1 / FPS)
    assert paced.rate_hz == pytest.approx(1.5) and paced.decision_median_ms == pytest.approx(2.0)
    frozen = result([1 / FPS] * 99 + [0.2])
    assert not frozen.holds and frozen.missed == 1 and frozen.longest_s == 0.2
    late = result([1 / FPS] * 97 + [0.03] * 3)  # 3% late, none long
    assert not late.holds and late.missed_share == pytest.approx(0.03)
    assert not result([]).holds  # nothing shown: nothing held


def test_the_screen_says_the_verdict_and_the_figures():
    text = format_check(result([1 / FPS] * 99 + [0.2]), default_config(), window=False)
    assert text.splitlines()[0] == "icreate check: this machine does NOT hold the frame budget of the study 'icreate-user-study'."
    assert "1 late (1.00%" in text and "longest frame  200.0 ms" in text and "1.50/s of 15/s planned" in text
    assert "NOT held" in text.splitlines()[-1]
    assert isinstance(result([1 / FPS]), CheckResult)


def test_check_plays_the_studys_task_with_training_and_answers_with_its_exit_status(tmp_path, capsys):
    config = tmp_path / "study.toml"
    config.write_text(
        '[study]\ntask = "cartpole"\ndecision_rate_hz = 15\nupdate_interval_s = 1\nlearner_profile = "regularised"\n',
        encoding="utf-8",
    )
    status = main(["check", "--config", str(config), "--seconds", "3"])
    out = capsys.readouterr().out
    assert status in (0, 1) and out.startswith("icreate check: this machine")
    assert ("HOLDS" in out.splitlines()[0]) == (status == 0)
    assert "cartpole, 3 s headless at 60 frames/s" in out and "updates trained" in out


def test_check_refuses_a_length_that_is_not_positive(capsys):
    assert main(["check", "--seconds", "0"]) == 2
    assert "--seconds: expected a positive number of seconds, got 0" in capsys.readouterr().err
