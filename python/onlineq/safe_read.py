"""Reading files that may be damaged or planted: regular files only, a size cap checked before a
byte is read, no symbolic link followed where the caller says so, and JSON nested no deeper than
`MAX_JSON_DEPTH`. The reading side of `onlineq.atomic`.

Why: a results store, a config or an agent file is input. ``summary.json`` as a symlink to
``/dev/zero`` read until `MemoryError`; as a FIFO, every reader hung; JSON nested 10⁵ deep raised
`RecursionError` (issue 15). Here each of those is a `FileReadError` (a `ValueError`) whose one
line names the file and what is wrong with it.

- `open_regular` opens with ``O_NONBLOCK`` (opening a FIFO never waits for a writer) and, unless
  `follow`, ``O_NOFOLLOW`` (the last component is never a link); then it refuses anything that
  ``fstat`` does not call a regular file, and any file larger than `limit`.
- `read_bytes`, `sha256` and `read_json` read through it; `loads_json` parses bytes and checks
  the nesting depth (iteratively: no recursion on hostile input).

Only the last component of a path is checked here; a caller that must not follow a link in a
directory (the store's ``runs/``) checks those itself (`onlineq.experiments.sweeps.store`).
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import stat
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

__all__ = [
    "MAX_JSON_DEPTH",
    "FileReadError",
    "check_depth",
    "is_real_dir",
    "kind",
    "loads_json",
    "open_regular",
    "read_bytes",
    "read_json",
    "sha256",
    "size_text",
]

MAX_JSON_DEPTH = 64
"""Deepest nesting of lists and objects accepted in a JSON (or TOML) input. The deepest the
package writes is about 8 (``manifest.runs[i].config.world.coding.range_centres``)."""

_CHUNK = 1 << 20

_KINDS = (
    (stat.S_ISDIR, "a directory"),
    (stat.S_ISFIFO, "a FIFO (named pipe)"),
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
    (stat.S_ISSOCK, "a socket"),
    (stat.S_ISLNK, "a symbolic link"),
)


class FileReadError(ValueError):
    """A file that cannot be read as what it should be (not a regular file, too large, a link,
    not valid JSON or nested too deeply). ``str()`` is one line, ``"<path>: <reason>"``;
    `reason` is the part after the path."""

    def __init__(self, path: str | os.PathLike[str], reason: str) -> None:
        super().__init__(f"{path}: {reason}")
        self.path = str(path)
        self.reason = reason


def size_text(n: int) -> str:
    """A byte count for messages: ``512 bytes``, ``1.0 MiB``."""
    if n < 1024:
        return f"{n} bytes"
    exponent = min(3, (n.bit_length() - 1) // 10)
    return f"{n / 1024**exponent:.1f} {('KiB', 'MiB', 'GiB')[exponent - 1]}"


def kind(mode: int) -> str:
    """What a file of this ``st_mode`` is ("a FIFO (named pipe)", ...), for messages."""
    for test, name in _KINDS:
        if test(mode):
            return name
    return "a regular file" if stat.S_ISREG(mode) else "not a regular file"


@contextlib.contextmanager
def open_regular(path: str | os.PathLike[str], limit: int, follow: bool = False) -> Iterator[int]:
    """A read-only descriptor of `path`, which must be a regular file of at most `limit` bytes.

    Never blocks on a FIFO; with `follow` False a symbolic link is refused, not followed.
    """
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0)
    if not follow:
        flags |= getattr(os, "O_NOFOLLOW", 0)
    try:
        fd = os.open(path, flags)
    except OSError as e:
        if not follow and os.path.islink(path):
            raise FileReadError(path, "is a symbolic link (not followed)") from None
        raise FileReadError(path, f"cannot read ({e.strerror or e})") from None
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise FileReadError(path, f"is {kind(st.st_mode)}, not a regular file")
        if st.st_size > limit:
            raise FileReadError(
                path, f"is {size_text(st.st_size)}, more than the {size_text(limit)} allowed"
            )
        yield fd
    finally:
        os.close(fd)


def _chunks(fd: int, path: str | os.PathLike[str], limit: int) -> Iterator[bytes]:
    total = 0
    while chunk := os.read(fd, _CHUNK):
        total += len(chunk)
        if total > limit:  # it grew after fstat
            raise FileReadError(path, f"more than the {size_text(limit)} allowed")
        yield chunk


def read_bytes(path: str | os.PathLike[str], limit: int, follow: bool = False) -> bytes:
    """The bytes of a regular file of at most `limit` bytes (see `open_regular`)."""
    with open_regular(path, limit, follow) as fd:
        return b"".join(_chunks(fd, path, limit))


def sha256(path: str | os.PathLike[str], limit: int, follow: bool = False) -> str:
    """Hex SHA-256 of a regular file of at most `limit` bytes, read in 1 MiB chunks."""
    h = hashlib.sha256()
    with open_regular(path, limit, follow) as fd:
        for chunk in _chunks(fd, path, limit):
            h.update(chunk)
    return h.hexdigest()


def check_depth(obj: Any, what: str, max_depth: int = MAX_JSON_DEPTH) -> Any:
    """`obj` itself if its lists and dicts nest at most `max_depth` deep; else `FileReadError`.

    Iterative, so a hostile depth costs no recursion.
    """
    stack: list[tuple[Any, int]] = [(obj, 1)]
    while stack:
        item, depth = stack.pop()
        if isinstance(item, dict):
            children: Any = item.values()
        elif isinstance(item, list):
            children = item
        else:
            continue
        if depth > max_depth:
            raise FileReadError(what, f"nested more than {max_depth} levels deep")
        stack.extend((c, depth + 1) for c in children)
    return obj


def loads_json(data: bytes | str, what: str, max_depth: int = MAX_JSON_DEPTH) -> Any:
    """Parses JSON text; `FileReadError` naming `what` if it is not UTF-8 JSON or too deep."""
    try:
        text = data.decode("utf-8") if isinstance(data, bytes) else data
        obj = json.loads(text)
    except RecursionError:
        raise FileReadError(what, f"nested more than {max_depth} levels deep") from None
    except (UnicodeDecodeError, json.JSONDecodeError) as e:
        raise FileReadError(what, f"not valid JSON ({e})") from None
    except ValueError as e:  # an integer of more than sys.get_int_max_str_digits() digits
        raise FileReadError(what, f"not valid JSON ({_int_limit(e)})") from None
    return check_depth(obj, what, max_depth)


def _int_limit(e: ValueError) -> str:
    """Python's message for a huge integer literal, without its advice to raise the limit."""
    text = str(e)
    if "digits" in text:
        return f"an integer of more than {sys.get_int_max_str_digits():,} digits"
    return " ".join(text.split())[:200]


def read_json(path: str | os.PathLike[str], limit: int, follow: bool = False) -> Any:
    """A JSON file (a regular file of at most `limit` bytes, nesting capped)."""
    return loads_json(read_bytes(path, limit, follow), str(path))


def is_real_dir(path: Path) -> bool:
    """True if `path` is a directory itself (``lstat``: not a link to one)."""
    try:
        return stat.S_ISDIR(os.lstat(path).st_mode)
    except OSError:
        return False
