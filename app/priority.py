"""Keeping the frame loop ahead of background training on a busy CPU.

Training (the agent's episode updates) and the final evaluation run in worker
threads, so the frame loop competes with them for the interpreter lock and the
CPU. Three measures, all reversible and local to the app's run:

- a short interpreter switch interval (1 ms instead of 5 ms), so a worker
  running Python code hands the lock back to the frame loop sooner;
- background threads get a lower scheduling priority (Linux ``nice`` per
  thread, +10), so on a saturated CPU the frame loop runs first;
- the objects alive after start-up are moved out of the garbage collector's
  generations (``gc.freeze``), so collections during a session stay short.
"""

from __future__ import annotations

import contextlib
import gc
import os
import sys
import threading
import weakref
from collections.abc import Iterator

SWITCH_INTERVAL_S = 0.001
BACKGROUND_NICENESS = 10

_lowered: weakref.WeakSet[threading.Thread] = weakref.WeakSet()


@contextlib.contextmanager
def favour_frame_loop() -> Iterator[None]:
    """Apply the switch interval and freeze the start-up objects for the duration of a run."""
    previous = sys.getswitchinterval()
    sys.setswitchinterval(SWITCH_INTERVAL_S)
    gc.collect()
    gc.freeze()
    try:
        yield
    finally:
        gc.unfreeze()
        sys.setswitchinterval(previous)


def lower_background_threads() -> int:
    """Lower the priority of this process's threads other than the main one (once each); how many were lowered.

    Does nothing where per-thread priorities are not available (not Linux, or not permitted).
    """
    if not hasattr(os, "setpriority") or sys.platform != "linux":
        return 0
    lowered = 0
    main = threading.main_thread()
    for thread in threading.enumerate():
        native = thread.native_id
        if thread is main or native is None or thread in _lowered:
            continue
        try:
            current = os.getpriority(os.PRIO_PROCESS, native)
            os.setpriority(os.PRIO_PROCESS, native, min(19, current + BACKGROUND_NICENESS))
        except OSError:
            continue
        _lowered.add(thread)
        lowered += 1
    return lowered
