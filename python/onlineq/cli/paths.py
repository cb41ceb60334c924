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

import contextlib
import os
import stat
import tempfile
from collections.abc import Iterator
from pathlib import Path

from onlineq.safe_read import kind

from .parser import CliError

__all__ = ["check_out_dir", "check_out_file", "check_text", "removed_if_failed"]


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


def check_text(path: str | os.PathLike[str], option: str) -> Path:
    """`path`, if its name is valid UTF-8 text; else `CliError` (one line, naming the option)
    before anything is created (issue 33: ``--out $'bad\\xff'`` created the directory, then
    failed writing the name into a summary, a log or a manifest, which are UTF-8)."""
    p = Path(path)
    try:
        str(p).encode("utf-8")
    except UnicodeEncodeError:
        shown = os.fsencode(p).decode("utf-8", "backslashreplace")
        raise CliError(
            f"{option} {shown}: the path is not valid UTF-8 text; give a name of UTF-8 characters"
        ) from None
    return p


@contextlib.contextmanager
def removed_if_failed(path: str | os.PathLike[str]) -> Iterator[None]:
    """On an exception in the block, removes the directories the block created on the way to
    `path` (`path` and the ancestors that did not exist) if they are empty: a command that failed
    (a full disk, Ctrl-C before its first file) leaves no empty directory behind."""
    missing = []
    for p in [Path(os.path.abspath(path)), *Path(os.path.abspath(path)).parents]:
        if os.path.lexists(p):
            break
        missing.append(p)
    try:
        yield
    except BaseException:
        for p in missing:  # deepest first
            with contextlib.suppress(OSError):
                os.rmdir(p)
        raise


def check_out_dir(path: str | os.PathLike[str], option: str) -> Path:
    """`path` as a directory to write into, checked (see the module); nothing is created.
    `option` names it in messages (``--out``)."""
    p = check_text(path, option)
    _check_dir(p, f"{option} {p}", "")
    return p


def check_out_file(path: str | os.PathLike[str], option: str) -> Path:
    """`path` as a file to write (replaced if it is one: never a link, which would be written
    through or replaced), checked; nothing is created."""
    p = check_text(path, option)
    label = f"{option} {p}"
    if os.path.islink(p):
        raise CliError(f"{label}: is a symbolic link; nothing is written through a link")
    st = _lstat(p)
    if st is not None and not stat.S_ISREG(st.st_mode):
        raise CliError(f"{label}: is {kind(st.st_mode)}, not a file that can be replaced")
    parent = p.parent if str(p.parent) else Path(".")
    _check_dir(parent, label, f"{parent} ")
    return p
