"""The one parser of agent files (``agent.npz``, `onlineq.Agent.save`): every member is checked
before it is used, and anything malformed is one `ValueError` line naming the file.

An agent file is a zip of exactly two ``.npy`` members, ``meta`` (a 0-d unicode array holding
JSON) and ``params`` (the network's float64 parameters); no pickle is ever loaded. The reading
order, each step refusing what it does not expect:

1. only a regular file (never a FIFO or a device) of at most `MAX_AGENT_FILE_BYTES`;
2. exactly the members ``meta.npy`` and ``params.npy``, each declaring at most its cap, then
   its ``.npy`` header (magic, version, shape, dtype; a malformed header, e.g. an unbalanced
   parenthesis, is refused, not a `tokenize.TokenError`) before a byte of data is read;
3. ``meta`` as JSON nested at most `onlineq.safe_read.MAX_JSON_DEPTH` deep, then as `AgentMeta`
   (pydantic, strict: ``"updates"`` must be an integer in [0, 2**64), not -1, 2**70, a string or
   ``Infinity``; issue 33: those gave `OverflowError` tracebacks);
4. ``params`` as exactly the number of parameters of the network the metadata describes.

The learner itself (`onlineq.Agent.load`) then checks the config, the parameters' length and the
exploration state through the core; any error there is the same one line.
"""

from __future__ import annotations

import contextlib
import os
import zipfile
from collections.abc import Iterator
from typing import Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from .config import MAX_PARAMS
from .safe_read import loads_json, open_regular

__all__ = [
    "AGENT_FORMATS_READ",
    "MAX_AGENT_FILE_BYTES",
    "MAX_META_BYTES",
    "AgentMeta",
    "agent_file",
    "read_run",
    "validation_line",
]

AGENT_FORMATS_READ = (1, 2)
"""The agent file formats read."""
MAX_META_BYTES = 1 << 20
"""Largest ``meta.npy`` member of an agent file read (one is about 1 KiB)."""
MAX_AGENT_FILE_BYTES = 8 * MAX_PARAMS + 2 * MAX_META_BYTES
"""Largest agent file read: the largest network's float64 parameters plus the metadata."""
MAX_UPDATES = 2**64 - 1
"""Largest update count (the core's counter is a u64)."""
_MEMBERS = ["meta.npy", "params.npy"]


class AgentMeta(BaseModel):
    """The metadata of an agent file (strict: no coercion). `config` and `rng` are checked by
    the core when the learner is built; `run` is `Agent.save`'s optional run record."""

    model_config = ConfigDict(strict=True, extra="ignore", frozen=True)
    format: Literal[1, 2]
    kind: Literal["onlineq-agent"]
    config: dict[str, Any]
    rng: dict[str, Any]
    updates: int = Field(0, ge=0, le=MAX_UPDATES)
    run: dict[str, Any] | None = None


class _NpzError(ValueError):
    """An agent file whose members are not the two it must be, or declare too much."""


class _NotAnAgentError(ValueError):
    """A readable file that is not an agent file of this format (its message is final)."""


def validation_line(error: ValidationError) -> str:
    """The first error of a pydantic `ValidationError` as ``field: message (got X)``."""
    first = error.errors(include_url=False)[0]
    loc = ".".join(str(p) for p in first["loc"]) or "value"
    got = first.get("input")
    shown = repr(got) if isinstance(got, str | int | float | bool) or got is None else ""
    if len(shown) > 40:
        shown = shown[:37] + "..."
    return f"{loc}: {first['msg']}" + (f" (got {shown})" if shown else "")


@contextlib.contextmanager
def agent_file(path: str | os.PathLike[str]) -> Iterator[tuple[_Members, AgentMeta]]:
    """An agent file's members and its checked metadata, open while the block runs; any error
    reading it (in the block too: the core's checks) is one `ValueError` line saying what the
    file is or what is wrong with it."""
    try:
        with _npz(path) as npz:
            yield npz, _meta(path, npz)
    except _NotAnAgentError:
        raise
    except zipfile.BadZipFile:
        raise ValueError(f"{path}: {_what_is(path)}, not an onlineq agent file") from None
    except ValidationError as e:
        why = validation_line(e)
        raise ValueError(f"{path}: not a readable onlineq agent file ({why})") from None
    except Exception as e:  # a malformed member of any kind: tokenize, overflow, the core's
        why = " ".join(str(e).split())[:300] or type(e).__name__
        raise ValueError(f"{path}: not a readable onlineq agent file ({why})") from None


def read_run(path: str | os.PathLike[str]) -> dict[str, Any] | None:
    """The ``run`` record an agent file was saved with (`Agent.save`'s `run`), or None (none
    given, or a format 1 file). `ValueError` like `Agent.load` for a file that is not an agent
    file."""
    with agent_file(path) as (_, meta):
        return None if meta.run is None else dict(meta.run)


def _meta(path: str | os.PathLike[str], npz: _Members) -> AgentMeta:
    """The metadata of an agent file of a format this onlineq reads."""
    meta = npz.meta()
    if not isinstance(meta, dict) or meta.get("kind") != "onlineq-agent":
        raise _NotAnAgentError(f"{path}: not an onlineq agent file")
    if type(meta.get("format")) is not int or meta.get("format") not in AGENT_FORMATS_READ:
        raise _NotAnAgentError(
            f"{path}: agent file format {str(meta.get('format'))[:20]}, this onlineq reads "
            f"{' and '.join(map(str, AGENT_FORMATS_READ))}"
        )
    if "run" in meta and meta["run"] is not None and not isinstance(meta["run"], dict):
        raise _NotAnAgentError(f"{path}: its run record is not a JSON object")
    return AgentMeta.model_validate(meta)


_MAGIC: tuple[tuple[bytes, str], ...] = (
    (b"\x93NUMPY", "a NumPy .npy array"),
    (b"PAR1", "a Parquet file"),
    (b"\x80", "pickled data"),
    (b"\x89PNG", "a PNG image"),
    (b"\x1f\x8b", "a gzip file"),
)
"""Leading bytes of files mistaken for an agent file, and what each is."""


def _what_is(path: str | os.PathLike[str]) -> str:
    """What a file that is not a zip archive holds, for the message (``a text file``)."""
    try:
        with open_regular(path, MAX_AGENT_FILE_BYTES, follow=True) as fd:
            head = os.pread(fd, 512, 0)
    except (OSError, ValueError):
        return "an unreadable file"
    if not head:
        return "an empty file"
    for magic, what in _MAGIC:
        if head.startswith(magic):
            return what
    try:
        text = head.decode("utf-8")
    except UnicodeDecodeError:
        return "binary data of an unknown kind"
    if not all(c.isprintable() or c in "\n\r\t" for c in text):
        return "binary data of an unknown kind"
    return "a JSON file" if text.lstrip()[:1] in ("{", "[") else "a text file"


@contextlib.contextmanager
def _npz(path: str | os.PathLike[str]) -> Iterator[_Members]:
    """The members of an agent file: a regular file (never a FIFO or a device), a zip of exactly
    ``meta.npy`` and ``params.npy``."""
    with (
        open_regular(path, MAX_AGENT_FILE_BYTES, follow=True) as fd,
        os.fdopen(os.dup(fd), "rb") as f,
        zipfile.ZipFile(f) as zf,
    ):
        names = sorted(zf.namelist())
        if names != _MEMBERS:
            raise _NpzError(f"members {names[:5]}, expected {_MEMBERS}")
        yield _Members(zf)


class _Members:
    """The two members of an agent file (``np.savez`` of ``meta`` and ``params``), each read
    only after its declared sizes (the zip entry's, then the ``.npy`` header's shape and dtype)
    are checked: a 1.5 MB zip bomb declaring 1.6 GB is refused before a byte is inflated."""

    def __init__(self, zf: zipfile.ZipFile) -> None:
        self._zip = zf

    def _header(self, name: str, f: Any) -> tuple[tuple[int, ...], bool, np.dtype[Any]]:
        try:
            version = np.lib.format.read_magic(f)
            if version == (1, 0):
                return np.lib.format.read_array_header_1_0(f)  # type: ignore[no-any-return]
            if version == (2, 0):
                return np.lib.format.read_array_header_2_0(f)  # type: ignore[no-any-return]
        except Exception as e:  # tokenize.TokenError, SyntaxError, ...
            raise _NpzError(f"{name}: a malformed .npy header ({type(e).__name__})") from None
        raise _NpzError(f"{name}: .npy format {version}")

    def _array(self, name: str, max_bytes: int, kinds: str) -> np.ndarray:
        info = self._zip.getinfo(name)
        if info.file_size > max_bytes + 4096:  # data + the largest .npy header
            raise _NpzError(f"{name} declares {info.file_size} bytes, at most {max_bytes}")
        with self._zip.open(info) as f:
            shape, fortran, dtype = self._header(name, f)
            count = int(np.prod(shape, dtype=object)) if shape else 1
            if dtype.hasobject or dtype.kind not in kinds:
                raise _NpzError(f"{name}: dtype {dtype} (a pickle is never loaded)")
            nbytes = count * dtype.itemsize
            if nbytes > max_bytes:
                raise _NpzError(f"{name} declares {nbytes} bytes of data, at most {max_bytes}")
            data = f.read(nbytes)
        if len(data) != nbytes:
            raise _NpzError(f"{name}: {len(data)} bytes of data, its header says {nbytes}")
        return np.frombuffer(data, dtype=dtype).reshape(shape, order="F" if fortran else "C")

    def meta(self) -> Any:
        """The metadata (JSON in a 0-d unicode array), nesting capped."""
        return loads_json(str(self._array("meta.npy", MAX_META_BYTES, "U")), "meta")

    def params(self, n: int) -> np.ndarray:
        """The parameters, which must be `n` numbers (the network the metadata describes)."""
        arr = self._array("params.npy", 8 * n, "fiu")
        if arr.size != n or arr.dtype.itemsize > 8:
            raise ValueError(
                f"params: {arr.size} values of {arr.dtype}, the network of this config has {n} "
                "float64 parameters"
            )
        return np.array(arr, dtype=np.float64).ravel()
