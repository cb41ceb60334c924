"""Output locations checked before any work: every command that writes (`train`, `rooms`,
`report`, `plot`, `sweep`, `reproduce`, `bench`) checks where it will write first, so an
unusable ``--out`` is one line naming the path and what is wrong (exit 2), before a trial runs,
and nothing is written.

A location is usable if it is a directory (or a file, for a file option) that can be written,
or if it does not exist and its first existing ancestor is a directory that can be written (it
is created when the work starts). "Can be written" is tried, not inferred from permission bits
(root ignores those; a read-only file system does not): a probe file is created there and
removed at once.
"""

from __future__ import annotations

import os
import stat
import tempfile
from pathlib import Path

from onlineq.safe_read import kind

from .parser import CliError

__all__ = ["check_out_dir", "check_out_file"]


def _lstat(path: Path) -> os.stat_result | None:
    try:
        return os.stat(path)  # a link to a directory is a directory here
    except FileNotFoundError:
        return None
    except NotADirectoryError:  # under a file: its ancestors say which
        return None
    except OSError as e:
        raise CliError(f"{path}: cannot be used ({e.strerror or e})") from None


def _probe(directory: Path, label: str) -> None:
    """Creates and removes a file in `directory`; `CliError` naming it if that fails."""
    try:
        fd, name = tempfile.mkstemp(prefix=".onlineq-probe-", dir=directory)
    except OSError as e:
        raise CliError(f"{label}: cannot write in {directory} ({e.strerror or e})") from None
    os.close(fd)
    os.unlink(name)


def _ancestor(path: Path, label: str) -> Path:
    """The first existing ancestor of `path` (which does not exist), a directory."""
    for parent in Path(os.path.abspath(path)).parents:
        st = _lstat(parent)
        if st is None:
            continue
        if not stat.S_ISDIR(st.st_mode):
            raise CliError(f"{label}: {parent} is {kind(st.st_mode)}, not a directory")
        return parent
    raise CliError(f"{label}: no existing directory above it")  # pragma: no cover


def _check_dir(d: Path, label: str, name: str) -> None:
    """`d` is a directory that can be written, or can be created in one (`name`: how the
    message names `d`, empty if `label` does)."""
    st = _lstat(d)
    if st is None:
        _probe(_ancestor(d, label), label)
    elif not stat.S_ISDIR(st.st_mode):
        raise CliError(f"{label}: {name}is {kind(st.st_mode)}, not a directory")
    else:
        _probe(d, label)


def check_out_dir(path: str | os.PathLike[str], option: str) -> Path:
    """`path` as a directory to write into, checked (see the module); nothing is created.
    `option` names it in messages (``--out``)."""
    p = Path(path)
    _check_dir(p, f"{option} {p}", "")
    return p


def check_out_file(path: str | os.PathLike[str], option: str) -> Path:
    """`path` as a file to write (replaced if it is one), checked; nothing is created."""
    p = Path(path)
    label = f"{option} {p}"
    st = _lstat(p)
    if st is not None and not stat.S_ISREG(st.st_mode):
        raise CliError(f"{label}: is {kind(st.st_mode)}, not a file that can be replaced")
    parent = p.parent if str(p.parent) else Path(".")
    _check_dir(parent, label, f"{parent} ")
    return p
