"""The names, size caps and own directories of a results store, and the checks that keep every
read and write inside it.

A store's own directories (``runs/``, ``locks/``, ``sessions/``, each ``runs/<run_id>/``) must be
real directories inside it, and its own files (``manifest.json``, ``.lock``, the files of a run)
regular files: never a symbolic link (to anywhere), a FIFO or a device. Nothing is ever read,
written or deleted through a link (issue 15: with ``runs/`` a link out of the store, a resume
deleted a file there). Only the store's root may be a link: the user named it.
"""

from __future__ import annotations

import os
import shutil
import stat
from pathlib import Path

from onlineq.config import MAX_PARAMS, MAX_TRIALS
from onlineq.safe_read import kind

from .errors import LayoutError

__all__ = [
    "AGENT",
    "CHECKED_DIRS",
    "LOCKS",
    "LOG",
    "MANIFEST",
    "MAX_AGENT_BYTES",
    "MAX_LOG_BYTES",
    "MAX_MANIFEST_BYTES",
    "MAX_SESSION_BYTES",
    "MAX_SUMMARY_BYTES",
    "METRICS",
    "OWN_DIRS",
    "RUNS",
    "SESSIONS",
    "STORE_LOCK",
    "SUMMARY",
    "TENSORBOARD",
    "check_layout",
    "own_dir",
    "remove_entry",
]

MANIFEST = "manifest.json"
SUMMARY = "summary.json"
LOG = "log.parquet"
AGENT = "agent.npz"
METRICS = "metrics.csv"
"""A run's live metrics stream while it is trained (`onlineq.metrics.MetricsCsv`); not part of
a complete run (removed once its summary is written)."""
TENSORBOARD = "tensorboard"
"""The store's TensorBoard directory (``--tensorboard``: one subdirectory per run)."""
RUNS = "runs"
LOCKS = "locks"
SESSIONS = "sessions"
STORE_LOCK = ".lock"
OWN_DIRS = (RUNS, LOCKS, SESSIONS)
"""The store's own directories (each a real directory when it exists)."""
CHECKED_DIRS = (*OWN_DIRS, TENSORBOARD)
"""Every directory of the store's root that must be a real one when it exists (``tensorboard/``
too: issue 33, a link there made ``--tensorboard`` write nothing, silently)."""

MAX_MANIFEST_BYTES = 64 << 20
"""Largest ``manifest.json`` read (a sweep of `onlineq.experiments.sweeps.spec.MAX_RUNS` runs writes
about 30 MiB)."""
MAX_SUMMARY_BYTES = 1 << 20
"""Largest ``summary.json`` read (one is about 2 KiB)."""
MAX_SESSION_BYTES = 1 << 20
"""Largest session record read (one is well under 1 KiB)."""
MAX_LOG_BYTES = 32 * MAX_TRIALS + (1 << 20)
"""Largest ``log.parquet`` hashed: 25 bytes per trial uncompressed, for the most trials a config
allows, plus Parquet's own overhead."""
MAX_AGENT_BYTES = 8 * MAX_PARAMS + (1 << 20)
"""Largest ``agent.npz`` hashed: the largest network's float64 parameters plus its metadata."""


def _lstat(path: Path) -> os.stat_result | None:
    try:
        return os.lstat(path)
    except FileNotFoundError:
        return None


def _not_own(path: Path, st: os.stat_result, want: str) -> LayoutError:
    return LayoutError(
        f"{path}: is {kind(st.st_mode)}, not {want} of the store; a store's own directories and "
        "files must be real ones inside it (nothing is read or written through a link): "
        "move it back or remove it"
    )


def check_layout(root: Path) -> None:
    """Refuses a store whose own directories or lock file are not real ones (see the module)."""
    for name in CHECKED_DIRS:
        st = _lstat(root / name)
        if st is not None and not stat.S_ISDIR(st.st_mode):
            raise _not_own(root / name, st, "a directory")
    st = _lstat(root / STORE_LOCK)
    if st is not None and not stat.S_ISREG(st.st_mode):
        raise _not_own(root / STORE_LOCK, st, "the lock file")
    st = _lstat(root / MANIFEST)
    if st is not None and not stat.S_ISREG(st.st_mode):
        raise _not_own(root / MANIFEST, st, "the manifest")


def own_dir(root: Path, name: str, create: bool) -> Path:
    """``<root>/<name>``, a real directory (created if `create` and absent); else `LayoutError`.

    `root` itself must exist; `name` is one of `OWN_DIRS`, or ``runs/<run_id>`` below a checked
    ``runs/``.
    """
    path = root / name
    st = _lstat(path)
    if st is None:
        if not create:
            return path
        try:
            os.mkdir(path)
        except FileExistsError:  # created meanwhile: check what it is
            return own_dir(root, name, create=False)
        return path
    if not stat.S_ISDIR(st.st_mode):
        raise _not_own(path, st, "a directory")
    return path


def remove_entry(path: Path) -> None:
    """Removes one store entry without following any link: a real directory with its contents
    (`shutil.rmtree`, which unlinks the links it finds, never their targets), anything else
    (a link, a FIFO, a file) by unlinking the entry itself. Absent is fine."""
    st = _lstat(path)
    if st is None:
        return
    if stat.S_ISDIR(st.st_mode):
        shutil.rmtree(path)
        return
    try:
        os.unlink(path)
    except FileNotFoundError:  # pragma: no cover - removed meanwhile
        pass
    except OSError as e:  # pragma: no cover - e.g. EPERM on a sticky directory
        raise LayoutError(f"{path}: cannot remove ({e.strerror or e})") from None
