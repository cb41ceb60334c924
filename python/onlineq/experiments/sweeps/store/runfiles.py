"""The files of one run, ``<store>/runs/<run_id>/``: where they are (`run_dir`), how they are
written (`write_log`, `write_summary`) and how a run is verified (`check_run`).

A run is *complete* iff ``runs/<run_id>`` is a real directory, its ``summary.json`` is a regular
file (never a link, a FIFO or a device; at most `MAX_SUMMARY_BYTES`) holding exactly the
canonical JSON of a summary of that run, the summary matches its own SHA-256, it is the summary
of the manifest's run (run id, replicate, seed, cell and config; issue 15: an edited manifest was
trusted), and ``log.parquet`` and ``agent.npz`` are regular files whose SHA-256 match the ones
it lists. Files without a summary are *partial*; anything else is *corrupt*.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import stat
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
from pydantic import ValidationError

from onlineq.atomic import atomic_write, atomic_write_bytes
from onlineq.config import TrainConfig
from onlineq.outcome import Outcome
from onlineq.safe_read import FileReadError, kind, loads_json, read_bytes, sha256

from .errors import StoreError
from .layout import AGENT, LOG, MAX_AGENT_BYTES, MAX_LOG_BYTES, MAX_SUMMARY_BYTES, RUNS, SUMMARY
from .layout import own_dir as _own_dir

if TYPE_CHECKING:
    from onlineq.experiments.sweeps.spec import RunSpec

__all__ = [
    "LOG_COLUMNS",
    "LOG_VERSION",
    "OUTCOME_LABELS",
    "SUMMARY_DIGEST",
    "RunCheck",
    "RunState",
    "check_run",
    "diff",
    "json_bytes",
    "log_table",
    "parse_log",
    "read_log",
    "run_dir",
    "write_log",
    "write_summary",
]

SUMMARY_DIGEST = "summary_sha256"
"""Field of a summary holding the SHA-256 of the rest of it (canonical JSON)."""
LOG_COLUMNS: dict[str, Any] = {
    "payoff": np.float64,
    "outcome": np.uint8,
    "steps": np.uint32,
    "updates": np.uint32,
    "temperature": np.float64,
}
"""The numeric columns of a run's per-trial log and their dtypes (as `parse_log` returns them:
``outcome`` as `onlineq.Outcome` codes)."""
LOG_VERSION = 2
"""Layout of the per-trial logs written: 2 (store format 2) adds ``run_id`` (the run's id, a
dictionary column) and ``trial`` (int64, from 0) in front, and writes ``outcome`` as a labelled
dictionary column (``goal``, ``crash``, ``timeout``: a pandas categorical); 1 (store format 1)
has the `LOG_COLUMNS` alone, ``outcome`` as uint8 codes. `parse_log` reads both."""
OUTCOME_LABELS: tuple[str, ...] = tuple(o.label for o in sorted(Outcome))
"""The dictionary of the ``outcome`` column: `onlineq.Outcome` labels, indexed by code."""
FILES = ((LOG, MAX_LOG_BYTES), (AGENT, MAX_AGENT_BYTES))
"""The files a summary lists, with the size cap each is read under."""

_RUN_ID = re.compile(r"[A-Za-z0-9_+\-][A-Za-z0-9._+\-]{0,249}")
"""A run id: what `sweep.make_run_id` makes, and short enough for ``<id>.lock``."""

RunState = Literal["complete", "partial", "corrupt", "missing"]


@dataclass(frozen=True)
class RunCheck:
    """The state of one run's directory: complete / partial / corrupt / missing, and why."""

    run_id: str
    state: RunState
    reason: str = ""
    summary: dict[str, Any] | None = None


def json_bytes(obj: Any) -> bytes:
    """The canonical JSON of the store's files (sorted keys, no NaN, one trailing newline)."""
    return (json.dumps(obj, indent=1, sort_keys=True, allow_nan=False) + "\n").encode("utf-8")


def run_dir(store_dir: str | os.PathLike[str], run_id: Any) -> Path:
    """``<store>/runs/<run_id>``; a run id that is not a plain, safe name is refused.

    Safe: 1-250 characters of ``A-Z a-z 0-9 . _ + -``, not starting with a dot. So the path is
    one entry of ``runs/`` whatever the id; that the entry is not a link is `check_run`'s job.
    """
    if not isinstance(run_id, str) or not _RUN_ID.fullmatch(run_id):
        raise StoreError(f"run id {run_id!r}: not a safe directory name")
    return Path(os.path.abspath(store_dir)) / RUNS / run_id


def log_table(
    arrays: dict[str, np.ndarray],
    run_id: str | None = None,
    first_trial: int = 0,
    version: int = LOG_VERSION,
) -> pa.Table:
    """A per-trial log as an Arrow table of layout `version` (`LOG_VERSION`): the `LOG_COLUMNS`
    of `arrays`, and in layout 2 ``run_id`` and ``trial`` (`first_trial`, `first_trial` + 1,
    ...) in front and ``outcome`` labelled."""
    cols = {k: pa.array(np.ascontiguousarray(arrays[k], dtype=t)) for k, t in LOG_COLUMNS.items()}
    if version == 1:
        return pa.table(cols)
    if version != LOG_VERSION or run_id is None:
        raise ValueError(
            f"log layout {version} with run_id {run_id!r}: expected 1, or 2 with a run id"
        )
    n = len(cols["payoff"])
    codes = cols["outcome"].to_numpy(zero_copy_only=False)
    if n and int(codes.max()) >= len(OUTCOME_LABELS):
        raise ValueError(f"outcome code {int(codes.max())}: not an Outcome")
    cols["outcome"] = pa.DictionaryArray.from_arrays(
        pa.array(codes.astype(np.int8)), pa.array(OUTCOME_LABELS)
    )
    head = {
        "run_id": pa.DictionaryArray.from_arrays(
            pa.array(np.zeros(n, dtype=np.int32)), pa.array([run_id])
        ),
        "trial": pa.array(np.arange(first_trial, first_trial + n, dtype=np.int64)),
    }
    return pa.table({**head, **cols})


def write_log(
    path: Path,
    arrays: dict[str, np.ndarray],
    run_id: str | None = None,
    first_trial: int = 0,
    version: int = LOG_VERSION,
) -> None:
    """Writes a per-trial log to Parquet, atomically, in layout `version` (see `log_table`;
    layout 2 needs the `run_id`)."""
    table = log_table(arrays, run_id, first_trial, version)
    atomic_write(path, lambda p: pq.write_table(table, p, compression="zstd"))


def _codes(column: pa.ChunkedArray) -> np.ndarray:
    """The outcome codes of an ``outcome`` column: uint8 codes (layout 1) or labels."""
    if not pa.types.is_dictionary(column.type):
        return column.to_numpy()
    arr = column.combine_chunks()
    by_label = {label: code for code, label in enumerate(OUTCOME_LABELS)}
    lookup = np.array([by_label[str(v)] for v in arr.dictionary.to_pylist()], dtype=np.uint8)
    return lookup[arr.indices.to_numpy(zero_copy_only=False)] if len(lookup) else np.zeros(0)


def parse_log(data: bytes) -> dict[str, np.ndarray]:
    """The `LOG_COLUMNS` of a Parquet log (layout 1 or 2) held in memory, ``outcome`` as codes;
    `ValueError` if it is not one."""
    try:
        table = pq.read_table(pa.BufferReader(data))
        out = {
            k: table.column(k).to_numpy().astype(t, copy=False)
            for k, t in LOG_COLUMNS.items()
            if k != "outcome"
        }
        out["outcome"] = _codes(table.column("outcome")).astype(np.uint8, copy=False)
        return {k: out[k] for k in LOG_COLUMNS}
    except (pa.ArrowException, KeyError, OSError) as e:
        raise ValueError(f"not a per-trial log ({type(e).__name__}: {e})") from None


def read_log(path: Path) -> dict[str, np.ndarray]:
    """Reads a per-trial log back into NumPy arrays (a regular file, never through a link)."""
    return parse_log(read_bytes(path, MAX_LOG_BYTES))


def _summary_digest(summary: dict[str, Any]) -> str:
    body = {k: v for k, v in summary.items() if k != SUMMARY_DIGEST}
    return hashlib.sha256(json_bytes(body)).hexdigest()


def write_summary(d: Path, summary: dict[str, Any]) -> None:
    """Writes ``summary.json`` (the commit marker) atomically; call after every other file.

    The summary carries the SHA-256 of its own canonical JSON (`SUMMARY_DIGEST`), so a changed
    number in it (a flipped bit in ``final_payoff``) is detected like a damaged log.
    """
    body = {k: v for k, v in summary.items() if k != SUMMARY_DIGEST}
    atomic_write_bytes(d / SUMMARY, json_bytes({**body, SUMMARY_DIGEST: _summary_digest(body)}))


def diff(old: Any, new: Any, prefix: str = "", names: tuple[str, str] = ("stored", "asked")) -> str:
    """The first difference between two JSON values, as ``key: stored X, asked Y`` (`names`)."""
    if isinstance(old, dict) and isinstance(new, dict):
        for key in sorted(set(old) | set(new), key=str):
            if old.get(key) != new.get(key):
                return diff(old.get(key), new.get(key), f"{prefix}{key}.", names)
        return "no difference"
    return f"{prefix.rstrip('.') or 'value'}: {names[0]} {old!r}, {names[1]} {new!r}"


def _summary_problem(summary: Any, run_id: str, raw: bytes) -> str | None:
    """Why a parsed ``summary.json`` is not a valid summary of `run_id` (None if it is)."""
    if not isinstance(summary, dict):
        return f"{SUMMARY} is not a JSON object"
    if summary.get("run_id") != run_id:
        return f"{SUMMARY} is the summary of another run ({summary.get('run_id')!r})"
    files = summary.get("files")
    if not isinstance(files, dict) or set(files) != {LOG, AGENT}:
        return f"{SUMMARY}: the checksums of {LOG} and {AGENT} are missing"
    try:
        canonical = json_bytes(summary)
    except ValueError:  # NaN or inf planted in it
        canonical = b""
    if summary.get(SUMMARY_DIGEST) != _summary_digest(summary) or raw != canonical:
        return f"{SUMMARY} does not match its own checksum"
    return None


def _identity_problem(summary: dict[str, Any], spec: RunSpec) -> str | None:
    """How the summary's run differs from the manifest's (None if it is the same run)."""
    for key in ("replicate", "seed"):
        if summary.get(key) != getattr(spec, key) or isinstance(summary.get(key), bool):
            return f"{key}: summary {summary.get(key)!r}, manifest {getattr(spec, key)!r}"
    names = ("summary", "manifest")
    if summary.get("cell") != spec.cell:
        return diff(summary.get("cell"), spec.cell, "cell.", names)
    try:
        config = TrainConfig.model_validate(summary.get("config"))
    except ValidationError:
        return "config: not a valid TrainConfig"
    if config != spec.config:
        dumped = config.model_dump(mode="json")
        return diff(dumped, spec.config.model_dump(mode="json"), "config.", names)
    return None


def check_run(
    store_dir: str | os.PathLike[str], run_id: str, spec: RunSpec | None = None
) -> RunCheck:
    """Verifies a run's directory (see the module docstring for the states).

    With `spec` (the manifest's run), the summary must also be the summary of that very run.
    `StoreError` if ``runs/`` itself is not a real directory.
    """
    d = run_dir(store_dir, run_id)
    if not _own_dir(d.parent.parent, RUNS, create=False).exists():
        return RunCheck(run_id, "missing", "not run yet")
    try:
        mode = os.lstat(d).st_mode
    except FileNotFoundError:
        return RunCheck(run_id, "missing", "not run yet")
    if not stat.S_ISDIR(mode):
        return RunCheck(run_id, "corrupt", f"{RUNS}/{run_id} is {kind(mode)}, not a directory")
    spath = d / SUMMARY
    if not os.path.lexists(spath):
        with os.scandir(d) as entries:
            busy = any(entries)
        if busy:
            return RunCheck(run_id, "partial", "files without a summary (interrupted)")
        return RunCheck(run_id, "missing", "not run yet")
    try:
        raw = read_bytes(spath, MAX_SUMMARY_BYTES)
        summary = loads_json(raw, SUMMARY)
    except FileReadError as e:
        return RunCheck(run_id, "corrupt", f"{SUMMARY} unreadable ({e.reason})")
    problem = _summary_problem(summary, run_id, raw)
    if problem is None and spec is not None:
        mismatch = _identity_problem(summary, spec)
        if mismatch is not None:
            problem = f"{SUMMARY} is not of the manifest's run ({mismatch})"
    if problem is not None:
        return RunCheck(run_id, "corrupt", problem)
    for name, limit in FILES:
        if not os.path.lexists(d / name):
            return RunCheck(run_id, "corrupt", f"{name} missing")
        try:
            digest = sha256(d / name, limit)
        except FileReadError as e:
            return RunCheck(run_id, "corrupt", f"{name} unreadable ({e.reason})")
        if digest != summary["files"][name]:
            return RunCheck(run_id, "corrupt", f"{name} does not match its checksum")
    return RunCheck(run_id, "complete", "", summary)
