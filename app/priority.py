"""Keeping the frame loop ahead of background training on a busy CPU.

Training (the agent's episode updates) and the final evaluation run in worker
threads, so the frame loop competes with them for the interpreter lock and the
CPU. Two measures, both reversible and local to the app's run:

- a short interpreter switch interval (1 ms instead of 5 ms), so a worker
  running Python code hands the lock back to the frame loop sooner;
- the objects alive after start-up are moved out of the garbage collector's
  generations (``gc.freeze``), so collections during a session stay short.

Background threads keep the normal scheduling priority. They used to run at
``nice`` +10, so that a saturated CPU would run the frame loop first; but then
any other program at normal priority in the same scheduling group (the X
server, a browser, a sweep started from the same terminal) starved the agent's
update: with two busy processes beside it a goalkeeper update (1.5 s of CPU)
took 6-14 s, and the game waited that long between episodes ("The agent is
learning...", ``icreate play --task goalkeeper``). At normal priority the same
updates took 1.4-5.9 s and the frame loop missed about as many deadlines (13.7%
against 14.7% of frames over 25 ms, one 30 s run each on that saturated machine):
the loop sleeps most of each frame, and the scheduler runs a thread that wakes
from sleep promptly.
"""

from __future__ import annotations

import contextlib
import gc
import sys
from collections.abc import Iterator

SWITCH_INTERVAL_S = 0.001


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
