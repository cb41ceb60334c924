"""The locks of a results store: ``<store>/.lock`` (one sweep at a time) and
``<store>/locks/<run_id>.lock`` (held while a run is written).

Both are ``fcntl.flock`` locks, released by the OS when their holder dies. The holder writes a
one-line JSON record of itself (pid, host, command, since) into the lock file, so a process that
finds a lock busy says who holds it. A lock file is opened without following a link and must be a
regular file; a lock that is a link, a directory or a FIFO is refused with a message, never used.
POSIX only; elsewhere (or on a filesystem without flock) the locks are no-ops.
"""

from __future__ import annotations

import contextlib
import json
import os
import socket
import stat
import sys
import time
from collections.abc import Iterator
from pathlib import Path

from onlineq.safe_read import FileReadError, kind, loads_json

from .errors import LayoutError, StoreError

__all__ = ["LOCK_NOTE_EVERY", "LockBusyError", "file_lock", "holder"]

LOCK_NOTE_EVERY = 60.0
"""Seconds between two "still waiting" notes of a process waiting for a run's lock."""
_HOLDER_BYTES = 4096
_POLL = 0.1


class LockBusyError(StoreError):
    """A lock held by another process (and not waited for, or not within the timeout);
    `holder` says who holds it."""

    def __init__(self, message: str, holder: str) -> None:
        super().__init__(message)
        self.holder = holder


def _open(path: Path) -> int:
    flags = os.O_RDWR | os.O_CREAT | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_CLOEXEC", 0)
    try:
        fd = os.open(path, flags | getattr(os, "O_NONBLOCK", 0), 0o666)
    except OSError as e:
        try:
            what = kind(os.lstat(path).st_mode)
        except OSError:
            what = f"unusable ({e.strerror or e})"
        raise LayoutError(f"{path}: is {what}, not a lock file; remove it") from None
    mode = os.fstat(fd).st_mode
    if not stat.S_ISREG(mode):
        os.close(fd)
        raise LayoutError(f"{path}: is {kind(mode)}, not a lock file; remove it")
    return fd


def _try(fd: int) -> bool | None:
    """True if locked now, False if busy, None if this filesystem has no flock."""
    import fcntl

    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        return False
    except OSError:  # pragma: no cover - e.g. a network filesystem without flock
        return None
    return True


def holder(fd: int) -> str:
    """Who holds the lock, from the record its holder wrote ("an unknown process" without one)."""
    try:
        rec = loads_json(os.pread(fd, _HOLDER_BYTES, 0), "lock record")
        return (
            f"pid {int(rec['pid'])} on {str(rec['host'])[:64]} "
            f"({str(rec['command'])[:80]}, since {str(rec['since'])[:32]})"
        )
    except (FileReadError, OSError, KeyError, TypeError, ValueError):
        return "an unknown process (no record of its holder)"


def _write_holder(fd: int) -> None:
    rec = {
        "pid": os.getpid(),
        "host": socket.gethostname(),
        "command": " ".join(sys.argv)[:200] or "python",
        "since": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
    }
    with contextlib.suppress(OSError):
        os.ftruncate(fd, 0)
        os.pwrite(fd, (json.dumps(rec) + "\n").encode("utf-8"), 0)


def _wait(fd: int, label: str, timeout: float | None) -> bool | None:
    """Polls until the lock is taken; `LockBusyError` once `timeout` seconds have passed."""
    start = time.monotonic()
    who = holder(fd)
    limit = "" if timeout is None else f" for up to {timeout:g} s"
    print(
        f"{label}: waiting{limit} for its lock, held by {who} (a process still writing it; "
        "--lock-timeout SECONDS gives up)",
        file=sys.stderr,
        flush=True,
    )
    note = start + LOCK_NOTE_EVERY
    while True:
        now = time.monotonic()
        if timeout is not None and now - start >= timeout:
            who = holder(fd)
            raise LockBusyError(
                f"{label}: its lock is held by {who}; gave up after {timeout:g} s (--lock-timeout)",
                who,
            )
        if now >= note:
            print(f"{label}: still waiting for its lock ({holder(fd)})", file=sys.stderr)
            note = now + LOCK_NOTE_EVERY
        left = _POLL if timeout is None else max(0.0, min(_POLL, start + timeout - now))
        time.sleep(left)
        got = _try(fd)
        if got is not False:
            return got


@contextlib.contextmanager
def file_lock(
    path: Path, label: str, wait: bool = True, timeout: float | None = None
) -> Iterator[None]:
    """Holds an exclusive lock on the lock file `path` (created if absent).

    If another process holds it: with `wait`, a message naming the holder goes to stderr and
    the lock is waited for (up to `timeout` seconds if given, then `LockBusyError`); without,
    `LockBusyError` at once. `label` starts every message (``run <id>``, ``<store>``).
    """
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not POSIX
        yield
        return
    fd = _open(path)
    try:
        got = _try(fd)
        if got is False:
            if not wait:
                who = holder(fd)
                raise LockBusyError(f"{label}: locked by {who}", who)
            got = _wait(fd, label, timeout)
        if got:
            _write_holder(fd)
        try:
            yield
        finally:
            if got:
                fcntl.flock(fd, fcntl.LOCK_UN)
    finally:
        os.close(fd)
