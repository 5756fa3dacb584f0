"""Starting the application: pygame, the window, the input layer, the clock, the script, the loop.

``run_study`` and ``run_play`` are what ``icreate study`` and ``icreate play``
call; tests and the frame-pacing benchmark call them too, so all run the real
application code. With ``RunSettings.headless`` SDL's dummy video and audio
drivers are selected before pygame starts (no window, same code; ``app.display``).

Both note SIGTERM and SIGINT from their start to their end (``app.signals``): the
loop then ends at once, the session is closed as interrupted, the store is closed
and ``AppRun.exit_status`` is 128 + the signal number. Everything that can refuse
a start (the participant asked for, the study's configuration and task) is
checked before the store is opened for writing.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from app.errors import SetupError
from app.settings import AppSettings
from app.signals import StopRequest, exit_status


@dataclass(frozen=True)
class AppRun:
    """What a run of the app did."""

    reason: str
    """'finished', 'closed', 'frame limit', or 'signal SIGTERM' / 'signal SIGINT'."""
    frames: int
    participant_id: str | None
    store_path: Path
    script: object | None
    """The ``ScriptedParticipant`` of a scripted run (its ``record`` says what it pressed and answered)."""
    flow: object
    """The flow that ran (``StudyFlow`` or ``PlayFlow``), for inspection by tests and benchmarks."""
    signal_number: int | None = None
    """The stop signal that ended the run, if one did."""

    @property
    def exit_status(self) -> int:
        """The command's exit status: 0, or 128 + the signal number (143 for SIGTERM, 130 for SIGINT)."""
        return exit_status(self.signal_number)


def _app_metadata(command: str) -> dict[str, str]:
    return {"app_command": command, "app_argv": " ".join(sys.argv[1:])[:2000]}


def _run(settings: AppSettings, task, make_flow: Callable, observer, stop: StopRequest) -> tuple:
    import pygame

    from app.clock import make_clock
    from app.display import pygame_started
    from app.input import InputLayer
    from app.loop import AppLoop
    from app.priority import favour_frame_loop
    from app.screenshots import ScreenshotTaker
    from app.scripted import ScriptedParticipant
    from app.theme import FontBook

    settings.keys.check_against(task.name, task.key_map)
    settings.gamepad.check_against(task.name, task.gamepad_map)
    with pygame_started(headless=settings.run.headless, joysticks=True):
        display = settings.display
        flags = (pygame.SCALED | pygame.FULLSCREEN) if display.fullscreen else 0
        surface = pygame.display.set_mode(display.size, flags)
        pygame.display.set_caption(display.title)
        fonts = FontBook()
        flow = make_flow({"size": display.size, "fonts": fonts, "keys": settings.keys})
        input_layer = InputLayer(task.key_map, task.gamepad_map, settings.keys, settings.gamepad)
        clock = make_clock(settings.run.clock, display.fps, settings.run.time_scale)
        script = ScriptedParticipant(settings.script, task, settings.keys) if settings.script else None
        screenshots = (
            ScreenshotTaker(settings.screenshot_dir, settings.screenshot_after_frames)
            if settings.screenshot_dir
            else None
        )
        loop = AppLoop(
            flow,
            input_layer,
            clock,
            surface,
            script=script,
            screenshots=screenshots,
            frame_limit=settings.run.frame_limit,
            observer=observer,
            stop=stop,
        )
        with favour_frame_loop():
            result = loop.run()
        return result, flow, script


def _run_and_close(settings: AppSettings, task, store, make_flow: Callable, observer, stop: StopRequest) -> AppRun:
    """Run the app on ``store`` (closed afterwards, whatever happens) and say what the run did."""
    try:
        result, flow, script = _run(settings, task, make_flow, observer, stop)
    finally:
        if not store.closed:
            store.close()
    return AppRun(result.reason, result.frames, flow.participant_id, store.path, script, flow, result.signal_number)


def _study_task(config):
    from tasks import get_task

    try:
        return get_task(config.task)
    except ValueError as error:
        raise SetupError(f"the study's task {config.task!r} is not available: {error}") from None


def run_study(
    settings: AppSettings,
    *,
    store_path: Path | None = None,
    config_path: Path | None = None,
    request=None,
    observer=None,
    wall_time: Callable[[], float] = time.time,
) -> AppRun:
    """Run ``icreate study``: open (or create) the study, then the setup or the participant's plan."""
    import torch

    from app.locations import open_study, study_store_path
    from app.study import ParticipantRequest, StudyFlow, check_request, resume_hint
    from data import StoreFaultError

    torch.set_num_threads(1)
    request = request or ParticipantRequest()
    store_path = study_store_path(store_path, request.kind)

    def check(path, config, participants):
        check_request(request, participants, path)
        _study_task(config)

    flows = []
    stop = StopRequest()
    with stop.installed():
        opened = open_study(store_path, config_path, app_metadata=_app_metadata("study"), check=check)
        store, config = opened.store, opened.config
        task = _study_task(config)

        def make_flow(ctx_parts):
            flows.append(
                StudyFlow(
                    store,
                    task,
                    settings,
                    ctx_parts,
                    request,
                    wall_time=wall_time,
                    config=config,
                    stop_requested=stop.requested,
                )
            )
            return flows[-1]

        try:
            return _run_and_close(settings, task, store, make_flow, observer, stop)
        except StoreFaultError as fault:  # the store stopped taking records: say how the participant goes on
            participant_id = flows[0].participant_id if flows else None
            raise type(fault)(f"{fault}{resume_hint(store.path, participant_id)}") from fault


def run_play(
    settings: AppSettings,
    request,
    task_name: str,
    *,
    observer=None,
    wall_time: Callable[[], float] = time.time,
) -> AppRun:
    """Run ``icreate play``: one free teaching session of ``task_name`` with ``request.condition``."""
    import torch

    from app.play import PlayFlow, open_play_store
    from learner import get_condition
    from study_protocol import ProtocolError, validate_participant_id
    from tasks import get_task

    torch.set_num_threads(1)
    task = get_task(task_name)
    get_condition(request.condition)
    try:
        validate_participant_id(request.participant_id)  # before the store is opened: a refused id writes nothing
    except ProtocolError as error:
        raise SetupError(f"--participant: {error}") from None
    stop = StopRequest()
    with stop.installed():
        store = open_play_store(Path(request.store_path), task, app_metadata=_app_metadata("play"))

        def make_flow(ctx_parts):
            return PlayFlow(
                store, task, settings, ctx_parts, request, wall_time=wall_time, stop_requested=stop.requested
            )

        return _run_and_close(settings, task, store, make_flow, observer, stop)
