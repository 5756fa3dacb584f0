"""Background updates: the agent's bounded update trained in a worker thread while it keeps deciding.

Algorithm 3 updates pi every b steps and at every episode's end (lines 32 and
36-37). In a session with a person the world must not stop for that, so the
agent can hand an update to a ``BackgroundUpdates``: it trains a copy of the
networks and their optimisers in one worker thread while ``Agent.step`` keeps
deciding with the current weights, and the agent swaps the trained copy in
between two decisions, at the first call that collects it after it finished.
At most one update is under way at a time.

Cancelling (``cancel``, safe from any thread, e.g. a signal handler) sets a flag
that every update, in the background or not, asks before each gradient step
(``stop``); a background update stopped that way raises ``UpdateCancelled`` in
its thread and is discarded when collected, so the current weights stay.
"""

from __future__ import annotations

import copy
import threading
from collections.abc import Callable
from concurrent.futures import Future, ThreadPoolExecutor
from concurrent.futures import wait as wait_for_futures
from typing import Generic, TypeVar

from learner.errors import UpdateCancelled

Result = TypeVar("Result")


class BackgroundUpdates(Generic[Result]):
    """One worker thread, the update it trains (if any) and the cancel flag of all updates."""

    def __init__(self, thread_name: str = "icreate-update") -> None:
        self._thread_name = thread_name
        self._executor: ThreadPoolExecutor | None = None
        self._pending: Future[Result] | None = None
        self._cancelled = threading.Event()

    @property
    def started(self) -> bool:
        """An update was started and its result is not collected yet (it may have finished)."""
        return self._pending is not None

    @property
    def training(self) -> bool:
        """An update is still training."""
        return self._pending is not None and not self._pending.done()

    def stop(self) -> bool:
        """True once ``cancel`` was called: the check every gradient step asks (``UpdatePlan.stop``)."""
        return self._cancelled.is_set()

    def cancel(self) -> None:
        """Abandon the update under way, and any later one (safe from any thread)."""
        self._cancelled.set()

    def start(self, train: Callable[..., Result], trainees: tuple, *args) -> None:
        """Run ``train(*copies of trainees, *args)`` in the worker thread; the caller keeps the originals.

        ``trainees`` (the networks and their optimisers) are deep-copied here, in the calling
        thread, so the caller may go on deciding with them while the copies train.
        """
        copies = copy.deepcopy(trainees)
        if self._executor is None:
            self._executor = ThreadPoolExecutor(max_workers=1, thread_name_prefix=self._thread_name)
        self._pending = self._executor.submit(train, *copies, *args, stop=self.stop)

    def collect(self) -> Result | None:
        """The finished update's result, once (None while it trains, when none was started or it was cancelled).

        An error of the update is raised here, and again at every later call.
        """
        if self._pending is None or not self._pending.done():
            return None
        if isinstance(self._pending.exception(), UpdateCancelled):
            self._pending = None  # abandoned on purpose: the caller's weights stay
            return None
        result = self._pending.result()
        self._pending = None
        return result

    def wait(self, timeout: float | None = None) -> None:
        """Block until the update under way has finished, at most ``timeout`` seconds (it is not collected)."""
        if self._pending is not None:
            wait_for_futures((self._pending,), timeout)

    def take_fault(self) -> str | None:
        """A worker thread has no faults of its own (an error of the update is raised by ``collect``)."""
        return None

    def close(self) -> None:
        """Stop the worker thread, after the update it runs (collect that first)."""
        if self._executor is not None:
            self._executor.shutdown(wait=True)
            self._executor = None
