"""Durability: every record is committed as it is appended, and the write-ahead log is fsynced off the frame loop.

Every record is committed on its own as it is appended (WAL,
``synchronous=NORMAL``), so a crash of the program (even SIGKILL) loses nothing
that an append returned from. To bound what an OS crash or power cut can lose,
a worker thread fsyncs the WAL file every ``sync_interval_s`` (0.5 s) when
something was committed since its last fsync, and at once after every record
that is not a step (episodes, participants, phases, sessions, answers, events),
so the steps before a pause or an episode end are synced too: an OS crash loses
at most the last 0.5 s of records (plus an fsync under way), ``flush`` and
``close`` sync in the caller. The fsync used to run in the writing call path,
i.e. in the app's frame loop: ``bench/frame_pacing.py`` found frames with an
fsync missing their deadline 4.6% of the time against 0.6% for the others
(CartPole, loaded 2-core VM; one fsync took 261 ms), because the main thread
waited for the disk and then for the interpreter held by background training.
A failed background fsync is the store's fault (``data.store.core``), raised by
its next call; ``sync_interval_s=None`` syncs only in ``flush`` and ``close``.
"""

from __future__ import annotations

import os
import threading

# An indirection so that tests and benchmarks can count and time fsyncs without patching the os module.
_fsync = os.fsync


class WalSyncer:
    """Fsyncs a writing store's ``-wal`` file: from a worker thread every ``interval_s`` and when asked, or now.

    The writer counts its commits (``committed``); the worker wakes every
    ``interval_s`` and fsyncs if something was committed since its last fsync, at
    once for a commit marked ``at_once``. So the frame loop never waits for the
    disk (one fsync took 261 ms on a loaded machine, and while the main thread
    waits in it the training thread takes the interpreter). A failed fsync stops
    the worker and is kept in ``error`` for the store to raise at its next call.
    Without ``interval_s`` there is no worker: only ``sync`` (flush, close) syncs.
    """

    def __init__(self, wal_path: str, interval_s: float | None) -> None:
        self._wal_path = wal_path
        self._interval_s = interval_s
        self._fd: int | None = None
        self._lock = threading.Lock()  # one fsync at a time, and the descriptor with it
        self._wake = threading.Event()
        self._stopping = False
        self._committed = 0
        self._synced = 0
        self.error: OSError | None = None
        """The error of a failed fsync in the worker (the worker has stopped)."""
        self._worker: threading.Thread | None = None
        if interval_s is not None:
            self._worker = threading.Thread(target=self._run, name="icreate-store-fsync", daemon=True)
            self._worker.start()

    @property
    def pending(self) -> bool:
        """Something was committed since the last fsync."""
        return self._synced < self._committed

    def committed(self, *, at_once: bool) -> None:
        """The writer committed a transaction; ``at_once`` asks the worker to sync it now rather than within the interval."""
        self._committed += 1
        if at_once and self._worker is not None:
            self._wake.set()

    def sync(self) -> None:
        """Fsync the ``-wal`` now, in the caller (raises the ``OSError``)."""
        with self._lock:
            covered = self._committed
            try:
                if self._fd is None or os.fstat(self._fd).st_ino != os.stat(self._wal_path).st_ino:
                    if self._fd is not None:
                        os.close(self._fd)
                        self._fd = None
                    self._fd = os.open(self._wal_path, os.O_RDONLY)
                _fsync(self._fd)
            except FileNotFoundError:
                pass  # nothing written since the last checkpoint removed it
            self._synced = max(self._synced, covered)

    def _run(self) -> None:
        while True:
            self._wake.wait(self._interval_s)
            self._wake.clear()
            if self._stopping:
                return
            if self.pending:
                try:
                    self.sync()
                except OSError as error:
                    self.error = error
                    return

    def close(self) -> None:
        """Stop the worker (after the fsync under way) and close the descriptor; nothing more is synced."""
        self._stopping = True
        self._wake.set()
        if self._worker is not None and self._worker is not threading.current_thread():
            self._worker.join()
        with self._lock:
            if self._fd is not None:
                os.close(self._fd)
                self._fd = None
