"""SIGTERM and SIGINT as a request to leave: the handler only notes the signal, the main loop acts on it.

CI runners, service managers, ``timeout`` and an experimenter's ``kill`` send
SIGTERM; Ctrl-C sends SIGINT. Either ends the app within a second, headless or
not, and without the close confirmation (nobody may be there to answer it): the
frame loop checks the request every frame, the waits for background work poll it,
the running session is closed as interrupted (its event names the signal), the
store is closed, and the command exits with 128 + the signal number (143 for
SIGTERM, 130 for SIGINT). Closing the window still asks first.

The handlers are installed before SDL starts: SDL installs its own (which turn
SIGTERM into a window-close event, i.e. the confirmation) only where it finds the
default handler.
"""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Iterator
from types import FrameType

STOP_SIGNALS: tuple[signal.Signals, ...] = (signal.SIGTERM, signal.SIGINT)
"""The signals that end the app."""


class StopRequest:
    """The first stop signal received while ``installed``: set by the handler, read by the frame loop."""

    def __init__(self) -> None:
        self.signal_number: int | None = None
        """The signal received first, or None."""

    def requested(self) -> bool:
        """A stop signal has arrived."""
        return self.signal_number is not None

    @property
    def reason(self) -> str:
        """The signal in words, as the app's exit and the interrupted session record it ('signal SIGTERM')."""
        if self.signal_number is None:
            raise RuntimeError("no stop signal was received")
        return f"signal {signal.Signals(self.signal_number).name}"

    def _note(self, signal_number: int, frame: FrameType | None) -> None:
        # No work here: the handler runs between two bytecodes of whatever the main thread was doing.
        if self.signal_number is None:
            self.signal_number = signal_number

    @contextlib.contextmanager
    def installed(self) -> Iterator[StopRequest]:
        """Note SIGTERM and SIGINT instead of dying (or raising KeyboardInterrupt); the previous handlers after.

        Outside the main thread (where Python delivers no signals) nothing is installed.
        """
        if threading.current_thread() is not threading.main_thread():
            yield self
            return
        previous = {number: signal.signal(number, self._note) for number in STOP_SIGNALS}
        try:
            yield self
        finally:
            for number, handler in previous.items():
                signal.signal(number, signal.SIG_DFL if handler is None else handler)


def exit_status(signal_number: int | None) -> int:
    """The command's exit status: 0, or 128 + the number of the signal that ended it (the shells' convention)."""
    return 0 if signal_number is None else 128 + int(signal_number)
