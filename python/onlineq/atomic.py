"""Atomic file writes: a temporary file in the same directory, fsynced, `os.replace`d onto its
name, then the directory fsynced. A reader (or a crash) sees the old file or the new one, never a
partial one. Used by agent files, run logs, summaries, figures and reports alike.

A temporary file is named ``.<name>.onlineq-<pid>-<random><suffix>``: the writer's process id in
the name lets `clean_leftovers` tell the temporary file of a process killed while writing (issue
33: a SIGKILL during the report left ``.figure_4.png.2t78ycxd.png`` for ever) from one being
written now by a live process. A write that fails (a full disk) removes its temporary file and
raises `OSError` naming the file it was writing (`AtomicWriteError`).
"""

from __future__ import annotations

import contextlib
import errno
import os
import re
import stat
import tempfile
from collections.abc import Callable
from pathlib import Path

from onlineq import interrupts

__all__ = ["AtomicWriteError", "atomic_write", "atomic_write_bytes", "clean_leftovers"]

_TAG = "onlineq-"
_LEFTOVER = re.compile(r"\..+\.onlineq-(\d+)-[A-Za-z0-9_]+(\.[A-Za-z0-9]+)?")
"""A temporary file of `atomic_write`; group 1 is its writer's process id."""


class AtomicWriteError(OSError):
    """An atomic write that failed (the disk full, a read-only directory): ``str()`` is one line
    naming the file, ``<path>: cannot write (<reason>)``; nothing partial is left."""

    def __str__(self) -> str:
        return f"{self.filename}: {self.strerror}"


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


_FILE_MODE = 0o666 & ~_umask()


def _fsync_dir(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _reason(e: BaseException) -> tuple[int, str]:
    """(errno, text) of a failed write: an `OSError`'s, or pyarrow's (whose message ends in
    ``[errno 28] No space left on device``)."""
    code = getattr(e, "errno", None)
    if isinstance(code, int) and code:
        return code, os.strerror(code)
    found = re.search(r"errno (\d+)", str(e))
    if found:
        return int(found[1]), os.strerror(int(found[1]))
    return errno.EIO, " ".join(str(e).split())[:200] or type(e).__name__


def atomic_write(path: Path, writer: Callable[[Path], object], suffix: str = ".tmp") -> None:
    """Writes `path` atomically: `writer(tmp)` in the same dir, fsync, `os.replace`, fsync dir.

    `suffix` ends the temporary name (some writers insist on an extension, e.g. ``.npz``). An
    `OSError` (pyarrow's included) is raised as `AtomicWriteError` naming `path`.
    """
    path = Path(path)
    interrupts.checkpoint()  # in a report: a Ctrl-C swallowed by a weakref callback stops here
    try:
        fd, tmp_name = tempfile.mkstemp(
            prefix=f".{path.name}.{_TAG}{os.getpid()}-", suffix=suffix, dir=path.parent
        )
    except OSError as e:
        code, text = _reason(e)
        raise AtomicWriteError(code, f"cannot write ({text})", str(path)) from None
    os.close(fd)
    tmp = Path(tmp_name)
    try:
        writer(tmp)
        with open(tmp, "rb+") as f:
            os.fsync(f.fileno())
        os.chmod(tmp, _FILE_MODE)
        os.replace(tmp, path)
    except BaseException as e:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()
        if isinstance(e, OSError) and not isinstance(e, AtomicWriteError):
            code, text = _reason(e)
            raise AtomicWriteError(code, f"cannot write ({text})", str(path)) from None
        raise
    _fsync_dir(path.parent)


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Writes `data` to `path` atomically (see `atomic_write`)."""
    atomic_write(Path(path), lambda p: p.write_bytes(data))


def _alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's process
        return True
    except (OverflowError, ValueError):  # not a process id
        return False
    return True


def clean_leftovers(directory: str | os.PathLike[str]) -> list[str]:
    """Removes the temporary files `atomic_write` left in `directory` (not below it) when its
    process was killed: regular files (never a link's target) whose writer is no longer alive.
    Returns their names. A directory that cannot be listed is left alone."""
    removed = []
    try:
        entries = list(os.scandir(directory))
    except OSError:
        return []
    for e in entries:
        m = _LEFTOVER.fullmatch(e.name)
        if m is None or _alive(int(m[1])):
            continue
        try:
            if not stat.S_ISREG(os.lstat(e.path).st_mode):
                continue
            os.unlink(e.path)
        except OSError:
            continue
        removed.append(e.name)
    return removed
