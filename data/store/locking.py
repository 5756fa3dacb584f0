"""One writer per store file, whatever the path: the writer's locks.

A writing store holds, for its lifetime, two exclusive ``fcntl.flock``s, each on
a small lock file that holds the holder's pid (the kernel drops them when the
holder dies):

- ``<real path>.lock`` (``lock_path_for``), next to the file's real path with
  every symlink resolved, so the same file reached through a symlink (to it or
  to a folder above it) meets the same lock; it is taken first, before a new
  store's file exists;
- ``.icreate-writer-<st_dev>-<st_ino>.lock`` (``identity_lock_path_for``), in the
  real path's folder and named by the file's identity, so another name of the
  same file in that folder (a hard link) meets the same lock.

A second writer (another process, or a second store object) through any of
these names gets ``StoreLockedError`` naming the holder's pid; so does a reader
through a hard link in the same folder while a writer writes through another
name (that name's ``-wal`` lacks the writer's records; the app's read-only start
check meets this first). A file with more than one name (``st_nlink`` > 1, e.g.
a hard link in another folder) is not opened for writing at all: SQLite keeps a
``-wal`` next to each name, so writes through two names (even one after the
other, after a crash) corrupt the study.
The identity is locked through a lock file rather than by a ``flock`` on the
database file itself: the store keeps no descriptor of its own on that file,
since closing one would drop the POSIX locks SQLite holds on it in this process.
Local file systems only, as SQLite's WAL.
"""

from __future__ import annotations

import fcntl
import os
from pathlib import Path

import data.errors as errors
from data.faults import fault_kind, store_fault


def lock_path_for(path: Path) -> Path:
    """The lock file that guards a store: ``<store file>.lock`` next to its real path (symlinks resolved)."""
    real = Path(path).resolve()
    return real.with_name(real.name + ".lock")


def identity_lock_path_for(path: Path) -> Path:
    """The lock file of the store file's identity (device and inode), in the folder of its real path.

    Every name of the file in that folder (a hard link) leads to the same lock.
    """
    real = Path(path).resolve(strict=True)
    info = os.stat(real)
    return real.with_name(f".icreate-writer-{info.st_dev}-{info.st_ino}.lock")


def _lock_file_error(lock: Path, store_path: Path, error: OSError) -> errors.StoreLocationError:
    message = f"cannot create the lock file {lock}: {error.strerror or error}"
    if fault_kind(error) in ("full", "io"):
        return store_fault(error, store_path, f"writing the lock file {lock}", new=not store_path.exists())
    if fault_kind(error) == "read-only":
        return errors.StoreReadOnlyError(
            f"{message}; the folder {lock.parent} is read-only, so {store_path} cannot be written there (it was not "
            f"changed). Make the folder writable, or copy {store_path} and {store_path}-wal (if there is one) to a "
            "writable folder and open the copy"
        )
    return errors.StoreLocationError(f"{message} (is the directory writable?)")


class WriterLock:
    """Exclusive ``flock``s held while a store is open for writing: on its real path's lock file, then on its identity.

    The first lock (``lock_path_for``) is taken before a new store's file exists;
    ``hold_identity`` adds the second (``identity_lock_path_for``) once it does. Each
    lock file holds the pid of the process that has it, for the refusal's message.
    """

    def __init__(self, store_path: Path) -> None:
        self.store_path = store_path
        self.path = lock_path_for(store_path)
        self._fds: list[int] = []
        self._take(self.path, "")

    def _take(self, lock: Path, how: str) -> None:
        try:
            fd = os.open(lock, os.O_RDWR | os.O_CREAT, 0o644)
        except OSError as error:
            self.release()
            raise _lock_file_error(lock, self.store_path, error) from error
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = _holder_pid(fd)
            os.close(fd)
            self.release()
            who = f"process {holder}" if holder is not None else "another process"
            raise errors.StoreLockedError(
                f"{self.store_path} is open for writing by {who}{how} (lock file {lock}); "
                "close that program first, or open the store read-only",
                holder,
            ) from None
        self._fds.append(fd)
        try:
            os.ftruncate(fd, 0)
            os.write(fd, f"{os.getpid()}\n".encode())
        except OSError as error:
            self.release()
            raise _lock_file_error(lock, self.store_path, error) from error

    def hold_identity(self) -> None:
        """Lock the store file's identity too, and refuse a file with several names (call once the file exists)."""
        try:
            lock = identity_lock_path_for(self.store_path)
            links = os.stat(self.store_path).st_nlink
        except OSError as error:
            self.release()
            raise errors.StoreLocationError(f"cannot examine {self.store_path}: {error.strerror or error}") from error
        self._take(lock, " through another name of the same file (a hard link)")
        if links > 1:
            self.release()
            raise errors.StoreLocationError(
                f"{self.store_path} has {links} names (hard links to one file): SQLite keeps a write-ahead log next to "
                "each name, so writing through more than one corrupts the study. Keep one name (find the others with "
                f"'find / -samefile {Path(self.store_path).resolve()}') or open the store read-only"
            )

    def release(self) -> None:
        # The files stay: unlinking a lock file races with a process about to lock it.
        while self._fds:
            fd = self._fds.pop()
            fcntl.flock(fd, fcntl.LOCK_UN)
            os.close(fd)


def _holder_pid(fd: int) -> int | None:
    try:
        text = os.pread(fd, 32, 0).decode().strip()
        return int(text) if text else None
    except (OSError, ValueError):
        return None


def _lock_held(lock: Path) -> tuple[bool, int | None]:
    """Whether a writer holds ``lock`` now, and its pid (the lock is tested, never kept; a missing file is not held)."""
    try:
        fd = os.open(lock, os.O_RDONLY)
    except OSError:
        return False, None
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
        except BlockingIOError:
            return True, _holder_pid(fd)
        fcntl.flock(fd, fcntl.LOCK_UN)
        return False, None
    finally:
        os.close(fd)


def refuse_reading_through_another_name(path: Path) -> None:
    """Refuse to read a file with several names while a writer writes it through another one (a hard link beside it).

    SQLite keeps a ``-wal`` next to each name, so this name would show the file
    without the writer's newest records (or none at all). Only files with more
    than one name are tested: the test's momentary lock can only meet a writer
    that refuses such a file anyway.
    """
    try:
        if os.stat(path).st_nlink < 2:
            return
        identity = identity_lock_path_for(path)
    except OSError:
        return  # SQLite says what is wrong with the file
    held, pid = _lock_held(identity)
    if not held or _lock_held(lock_path_for(path))[0]:  # no writer, or one writing through this very name
        return
    who = f"process {pid}" if pid is not None else "another process"
    raise errors.StoreLockedError(
        f"{path} is open for writing by {who} through another name of the same file (a hard link; lock file "
        f"{identity}): this name's write-ahead log lacks its newest records, so it is not opened. Close that "
        "program first, or read the store through the name it uses",
        pid,
    )
