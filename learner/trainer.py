"""Background updates in a trainer process: the bounded update trains outside the interpreter that decides.

A live session decides with NumPy weights at the task's rate while the agent's
update trains (``learner.background``). In a worker thread the update shares the
interpreter with the frame loop: the GIL and the cores are contested and frames
miss their deadlines while it trains. ``ProcessUpdates`` has the same interface as
``BackgroundUpdates`` but trains in one long-lived child process (``spawn``): the
agent's process sends the networks, their optimisers, the view of D, the update's
own random stream and its plain settings, keeps deciding with its current weights,
and swaps the trained networks in between two decisions when they come back. The
computation is the same function (``learner.training.bounded_update``), so an update
gives the same weights in the process as in a thread.

Faults. If the trainer dies (killed, out of memory, a crash) or does not answer
within ``hang_after_s``, the update is dropped, the agent keeps the weights it has,
``take_fault()`` says what happened once (the session stores it as an event), and
the next update starts a new trainer. An error raised by the update itself is
raised by ``collect`` as in a thread.

No orphan. The trainer watches its parent: it blocks on its end of a pipe when
idle, so the parent's exit or death (SIGKILL included: the kernel closes the pipe)
ends it with an EOF; while it trains, every gradient step also checks that its
parent is still the one that started it (``os.getppid``), and on Linux the kernel
sends it SIGKILL when its parent dies (``PR_SET_PDEATHSIG``). ``close`` ends it
(a short join, then kill).
"""

from __future__ import annotations

import contextlib
import ctypes
import multiprocessing
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterator
from multiprocessing.connection import Connection
from typing import Any, Generic, TypeVar

from learner.errors import UpdateCancelled

Result = TypeVar("Result")

HANG_AFTER_S = 120.0
"""An update that has not come back after this long is taken for a hung trainer (a bounded update takes < 2 s)."""
_PR_SET_PDEATHSIG = 1


def _die_with_parent() -> None:
    """Linux: have the kernel SIGKILL this process when its parent dies (best effort elsewhere)."""
    if not sys.platform.startswith("linux"):
        return
    with contextlib.suppress(OSError, AttributeError):
        ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGKILL)


@contextlib.contextmanager
def _main_module_hidden() -> Iterator[None]:
    """While a trainer starts, hide the caller's main module from ``spawn``, which would import it again.

    The trainer needs only this package; importing the caller's script in the child fails for a script read
    from stdin or a notebook, and runs the script a second time when it lacks an ``if __name__ == "__main__"``
    guard. ``spawn`` decides what to import when the process starts, so hiding ``__file__`` (and the
    module spec) for that moment is enough.
    """
    main = sys.modules.get("__main__")
    if main is None:
        yield
        return
    saved = {name: main.__dict__[name] for name in ("__file__", "__spec__") if name in main.__dict__}
    main.__dict__.pop("__file__", None)
    main.__spec__ = None  # spawn reads the attribute, so it must exist
    try:
        yield
    finally:
        main.__dict__.pop("__spec__", None)
        main.__dict__.update(saved)


def serve(connection: Connection, cancelled: Any, parent_pid: int) -> None:
    """The trainer process: run each ``(train, args)`` it receives and send back ``(kind, value)``.

    ``kind`` is ``"done"`` (the result), ``"cancelled"`` or ``"error"`` (the exception). It ends on an
    EOF (the parent closed its end or died), on ``None`` or when its parent is gone.
    """
    _die_with_parent()
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the app's to handle; the pipe ends this process

    def stop() -> bool:
        return cancelled.is_set() or os.getppid() != parent_pid

    while True:
        try:
            message = connection.recv()
        except (EOFError, OSError):
            return
        if message is None or os.getppid() != parent_pid:
            return
        train, args = message
        try:
            reply = ("done", train(*args, stop=stop))
        except UpdateCancelled as error:
            reply = ("cancelled", str(error))
        except Exception as error:  # the agent's process raises it at collect
            reply = ("error", error)
        try:
            connection.send(reply)
        except (BrokenPipeError, OSError):
            return


class _Exchange:
    """One update's round trip, run by a thread of its own: send the job (pickling it), then wait for the reply.

    The frame loop never blocks on the pipe: a job of several MB fills the pipe and ``send`` waits until
    the trainer reads it, which it does only when it is not importing torch or training.
    """

    def __init__(self, connection: Connection, message: tuple) -> None:
        self.done = threading.Event()
        self.reply: tuple[str, Any] | None = None
        self._thread = threading.Thread(target=self._run, args=(connection, message), name="icreate-trainer-io")
        self._thread.daemon = True
        self._thread.start()

    def _run(self, connection: Connection, message: tuple) -> None:
        try:
            connection.send(message)
            self.reply = connection.recv()
        except (EOFError, OSError) as error:  # the trainer died, or its pipe was closed on purpose
            self.reply = ("lost", str(error))
        finally:
            self.done.set()


class ProcessUpdates(Generic[Result]):
    """One trainer process, the update it trains (if any), the cancel flag of all updates and the last fault."""

    def __init__(self, *, hang_after_s: float = HANG_AFTER_S, clock: Callable[[], float] = time.monotonic) -> None:
        self._context = multiprocessing.get_context("spawn")
        self._cancelled = self._context.Event()
        self._hang_after_s = hang_after_s
        self._clock = clock
        self._process: multiprocessing.process.BaseProcess | None = None
        self._connection: Connection | None = None
        self._pending_since: float | None = None
        self._exchange: _Exchange | None = None
        self._fault: str | None = None
        self.faults = 0
        """Faults of the trainer so far (each ended one update)."""

    # ------------------------------------------------------------------ the interface of BackgroundUpdates
    @property
    def started(self) -> bool:
        """An update was started and its result is not collected yet (it may have finished)."""
        return self._pending_since is not None

    @property
    def training(self) -> bool:
        """An update is still training (no reply yet, and the trainer neither died nor hung)."""
        self._check()
        return self._exchange is not None and not self._exchange.done.is_set()

    def stop(self) -> bool:
        """True once ``cancel`` was called (an update running in this process asks it too)."""
        return self._cancelled.is_set()

    def cancel(self) -> None:
        """Abandon the update under way, and any later one (safe from any thread)."""
        self._cancelled.set()

    def start(self, train: Callable[..., Result], trainees: tuple, *args) -> None:
        """Hand ``train(*trainees, *args)`` to the trainer (started first if there is none); return at once.

        The job is pickled on its way by the exchange's thread: the caller must not change the trainees or
        the arguments in place afterwards (the agent replaces its networks when an update comes back, and D
        only appends beyond its view), and goes on deciding with its originals.
        """
        self.prepare()
        assert self._connection is not None
        self._pending_since = self._clock()
        self._exchange = _Exchange(self._connection, (train, (*trainees, *args)))

    def collect(self) -> Result | None:
        """The finished update's result, once (None while it trains, when none was started, it was cancelled
        or the trainer failed: then ``take_fault`` says why). An error of the update is raised here."""
        self._check()
        exchange = self._exchange
        if exchange is None or not exchange.done.is_set():
            return None
        assert exchange.reply is not None
        kind, value = exchange.reply
        self._exchange = None
        self._pending_since = None
        if kind == "cancelled":
            return None
        if kind == "error":
            raise value
        return value

    def wait(self, timeout: float | None = None) -> None:
        """Block until the update under way has come back or failed, at most ``timeout`` seconds."""
        deadline = None if timeout is None else self._clock() + timeout
        while self._exchange is not None and not self._exchange.done.is_set():
            left = 0.05 if deadline is None else min(0.05, max(0.0, deadline - self._clock()))
            self._exchange.done.wait(left)
            self._check()
            if deadline is not None and self._clock() >= deadline:
                return

    def close(self) -> None:
        """End the trainer: after the update it runs (collect that first) when asked to leave, else at once."""
        process, connection = self._process, self._connection
        self._process = self._connection = None
        if connection is not None:
            with contextlib.suppress(BrokenPipeError, OSError):
                connection.send(None)
            connection.close()
        if process is not None:
            process.join(1.0)
            if process.is_alive():
                process.kill()
                process.join(1.0)

    def prepare(self) -> None:
        """Start the trainer now (it imports torch, a few seconds), so the first update does not wait for it.

        A trainer that died while idle lost no update, but it is a fault all the same (``take_fault``)."""
        if self._process is not None and not self._process.is_alive():
            self._trainer_failed(f"the trainer process ended between updates (exit code {self._process.exitcode})")
        if self._process is None:
            self._start_trainer()

    # ------------------------------------------------------------------ faults
    def take_fault(self) -> str | None:
        """What went wrong with the trainer since the last call (None when nothing did)."""
        fault, self._fault = self._fault, None
        return fault

    @property
    def pid(self) -> int | None:
        """The trainer's process id while it runs."""
        return None if self._process is None else self._process.pid

    def _start_trainer(self) -> None:
        parent_end, child_end = self._context.Pipe(duplex=True)
        process = self._context.Process(
            target=serve, args=(child_end, self._cancelled, os.getpid()), name="icreate-trainer", daemon=True
        )
        with _main_module_hidden():
            process.start()
        child_end.close()
        self._process, self._connection = process, parent_end

    def _check(self) -> None:
        """Notice a trainer that died during the update under way, or that has not answered in time."""
        exchange = self._exchange
        if exchange is None:
            return
        if exchange.done.is_set():
            if exchange.reply is not None and exchange.reply[0] == "lost":
                if self._process is not None:
                    self._process.join(0.2)  # its pipe closes a moment before it is reaped
                code = None if self._process is None else self._process.exitcode
                self._trainer_failed(f"the trainer process ended during an update (exit code {code})")
            return
        if self._pending_since is not None and self._clock() - self._pending_since > self._hang_after_s:
            self._trainer_failed(f"the trainer process did not finish an update within {self._hang_after_s:g} s")

    def _trainer_failed(self, what: str) -> None:
        """Drop the update and the trainer; the agent keeps its weights, the next update starts a new trainer."""
        self._fault = what
        self.faults += 1
        self._pending_since = None
        self._exchange = None  # its thread ends with an error when the pipe closes; its reply is not read
        process, connection = self._process, self._connection
        self._process = self._connection = None
        if connection is not None:
            connection.close()
        if process is not None and process.is_alive():
            process.kill()
        if process is not None:
            process.join(1.0)
