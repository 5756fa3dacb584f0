"""The app's frozen settings refuse out-of-range values with an ``AppError`` that says what was expected."""

import pytest

from app.errors import AppError
from app.settings import AppSettings, DisplaySettings, GamepadBindings, LiveSettings, RunSettings, ScriptSettings


def test_the_defaults_are_valid():
    AppSettings(script=ScriptSettings())


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda: DisplaySettings(width=800), "width must be an int >= 960, got 800"),
        (lambda: DisplaySettings(fps=300.0), r"fps must lie in \[10, 240\], got 300.0"),
        (lambda: GamepadBindings(axis_dead_zone=1.0), r"axis_dead_zone must lie in \[0.05, 0.95\], got 1.0"),
        (lambda: RunSettings(clock="real"), "clock must be 'wall' or 'stepped', got 'real'"),
        (lambda: RunSettings(time_scale=0.0), r"time_scale must lie in \(0, 1000\], got 0.0"),
        (lambda: RunSettings(frame_limit=0), "frame_limit must be None or an int >= 1, got 0"),
        (lambda: LiveSettings(decision_rate_hz=90.0), r"decision_rate_hz must lie in \(0, 60\], got 90.0"),
        (lambda: LiveSettings(evaluation_episodes=-1), "evaluation_episodes must be an int >= 0, got -1"),
        (lambda: LiveSettings(evaluation_max_steps=0), "evaluation_max_steps must be None or an int >= 1, got 0"),
        (lambda: LiveSettings(episode_pause_s=-0.1), "episode_pause_s must be >= 0, got -0.1"),
        (lambda: ScriptSettings(mouse_share=1.5), r"mouse_share must lie in \[0, 1\], got 1.5"),
        (lambda: ScriptSettings(reaction_scale=0.0), "reaction_scale must be > 0, got 0.0"),
        (lambda: ScriptSettings(reading_s=-1.0), "reading_s must be >= 0, got -1.0"),
    ],
)
def test_a_value_out_of_range_is_refused_with_what_was_expected(make, message):
    with pytest.raises(AppError, match=message):
        make()
