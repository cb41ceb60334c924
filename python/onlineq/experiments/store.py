"""The results store: one directory per sweep, crash-safe, verifiable.

Layout::

    <store>/manifest.json          sweep config, package version, store format, the run list
    <store>/sessions/<stamp>.json  one record per invocation of the sweep (backend, wall time)
    <store>/runs/<run_id>/log.parquet   per-trial log: payoff, outcome, steps, updates, temperature
    <store>/runs/<run_id>/agent.npz     the trained agent (`onlineq.Agent.save`)
    <store>/runs/<run_id>/summary.json  totals + SHA-256 of the two files above; written LAST
    <store>/locks/<run_id>.lock         held while a run is written (see `run_lock`)

Guarantees:

- Every file is written atomically: a temporary file in the same directory, flushed and fsynced,
  then `os.replace`d onto its name, then the directory fsynced. A file is old or new, never partial.
- `summary.json` is the commit marker. A run is *complete* iff its summary exists, parses, is of
  this format, matches its own SHA-256 (``summary_sha256``, over its canonical JSON; the file must
  be exactly that canonical JSON), and the SHA-256 of every file it lists matches. Anything else
  is *partial* (files without a summary), *corrupt* (a summary that does not parse or checksums
  that do not match) or *missing*; a re-run reports those and redoes them; complete runs are
  never recomputed.
- A directory holding another sweep's manifest, a manifest of another store format version, or a
  non-empty directory that is not a store is refused before anything is written.
- Run ids are sanitised and every run path is checked to resolve inside ``<store>/runs``.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import shutil
import sys
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from ..atomic import atomic_write, atomic_write_bytes
from .sweep import RunSpec, SweepConfig

__all__ = [
    "LOG_COLUMNS",
    "STORE_FORMAT",
    "STORE_VERSION",
    "NotAStoreError",
    "RunCheck",
    "Store",
    "StoreError",
    "StoreMismatchError",
    "StoreVersionError",
    "atomic_write",
    "atomic_write_bytes",
    "package_version",
    "run_lock",
    "sha256_file",
]

STORE_FORMAT = "onlineq-results-store"
"""The `format` field of every manifest."""
STORE_VERSION = 1
"""Version of the store layout; a store of another version is refused."""
MANIFEST = "manifest.json"
SUMMARY = "summary.json"
SUMMARY_DIGEST = "summary_sha256"
"""Field of a summary holding the SHA-256 of the rest of it (canonical JSON)."""
LOG = "log.parquet"
AGENT = "agent.npz"
LOCKS = "locks"
LOG_COLUMNS: dict[str, Any] = {
    "payoff": np.float64,
    "outcome": np.uint8,
    "steps": np.uint32,
    "updates": np.uint32,
    "temperature": np.float64,
}
"""Columns of a run's per-trial log and their dtypes."""

RunState = Literal["complete", "partial", "corrupt", "missing"]


class StoreError(RuntimeError):
    """A results store that cannot be used as asked."""


class NotAStoreError(StoreError):
    """The directory is not an onlineq results store."""


class StoreVersionError(StoreError):
    """The store was written in another, incompatible store format version."""


class StoreMismatchError(StoreError):
    """The directory holds the store of a different sweep."""


def package_version() -> str:
    """The installed onlineq version (``"unknown"`` from a bare source tree)."""
    try:
        import onlineq

        return str(onlineq.__version__)
    except Exception:
        from importlib.metadata import PackageNotFoundError, version

        try:
            return version("onlineq")
        except PackageNotFoundError:
            return "unknown"


def _json_bytes(obj: Any) -> bytes:
    return (json.dumps(obj, indent=1, sort_keys=True, allow_nan=False) + "\n").encode("utf-8")


def sha256_file(path: Path) -> str:
    """Hex SHA-256 of a file's bytes."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def write_log(path: Path, arrays: dict[str, np.ndarray]) -> None:
    """Writes a per-trial log (the `LOG_COLUMNS`) to Parquet, atomically."""
    cols = {k: pa.array(np.ascontiguousarray(arrays[k], dtype=t)) for k, t in LOG_COLUMNS.items()}
    table = pa.table(cols)
    atomic_write(path, lambda p: pq.write_table(table, p, compression="zstd"))


def read_log(path: Path) -> dict[str, np.ndarray]:
    """Reads a per-trial log back into NumPy arrays (the `LOG_COLUMNS` dtypes)."""
    table = pq.read_table(path)
    return {k: table.column(k).to_numpy().astype(t, copy=False) for k, t in LOG_COLUMNS.items()}


@dataclass(frozen=True)
class RunCheck:
    """The state of one run's directory: complete / partial / corrupt / missing, and why."""

    run_id: str
    state: RunState
    reason: str = ""
    summary: dict[str, Any] | None = None


class Store:
    """An opened results store (see the module docstring for the layout and guarantees)."""

    def __init__(self, path: Path, manifest: dict[str, Any]) -> None:
        self.path = Path(path)
        self.manifest = manifest
        self.config = SweepConfig.model_validate(manifest["sweep"])
        self.runs = [RunSpec.model_validate(r) for r in manifest["runs"]]
        self._by_id = {r.run_id: r for r in self.runs}
        self._checks: dict[str, RunCheck] = {}

    # -- opening -------------------------------------------------------------------------------

    @staticmethod
    def _read_manifest(path: Path) -> dict[str, Any]:
        mpath = path / MANIFEST
        if not path.is_dir():
            raise NotAStoreError(f"{path}: not a results store (no such directory)")
        if not mpath.is_file():
            raise NotAStoreError(f"{path}: not an onlineq results store (no {MANIFEST})")
        try:
            manifest = json.loads(mpath.read_text("utf-8"))
        except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
            raise NotAStoreError(f"{mpath}: unreadable manifest ({e})") from None
        if not isinstance(manifest, dict) or manifest.get("format") != STORE_FORMAT:
            raise NotAStoreError(f"{mpath}: not an onlineq results store manifest")
        version = manifest.get("format_version")
        if version != STORE_VERSION:
            raise StoreVersionError(
                f"{path}: store format version {version!r} (written by onlineq "
                f"{manifest.get('onlineq_version', '?')}) is incompatible with this onlineq "
                f"{package_version()}, which reads store format version {STORE_VERSION}; "
                "re-run the sweep into a new directory"
            )
        return manifest

    @classmethod
    def open(cls, path: str | os.PathLike[str]) -> Store:
        """Opens an existing store for reading; clear errors if it is not one or incompatible."""
        path = Path(path)
        manifest = cls._read_manifest(path)
        try:
            return cls(path, manifest)
        except Exception as e:
            raise NotAStoreError(f"{path / MANIFEST}: invalid manifest ({e})") from None

    @classmethod
    def create_or_open(cls, path: str | os.PathLike[str], sweep: SweepConfig) -> Store:
        """The store of `sweep` at `path`: created if new, checked to be the same sweep if not.

        Refuses (before writing anything) a directory holding another sweep's store, a store of
        another format version, or a non-empty directory that is not a store.
        """
        path = Path(path)
        runs = sweep.expand()
        if (path / MANIFEST).exists():
            store = cls.open(path)
            if store.config.canonical() != sweep.canonical():
                raise StoreMismatchError(
                    f"{path}: holds the store of a different sweep "
                    f"({_diff(store.config.canonical(), sweep.canonical())}); "
                    "use another output directory"
                )
            old = [r.model_dump(mode="json") for r in store.runs]
            if old != [r.model_dump(mode="json") for r in runs]:
                raise StoreMismatchError(
                    f"{path}: the manifest's run list differs from this sweep's expansion "
                    "(seed derivation or config defaults changed?); use another directory"
                )
            if store.manifest.get("onlineq_version") != package_version():
                print(
                    f"note: {path} was created by onlineq {store.manifest.get('onlineq_version')}"
                    f", this is {package_version()}; its complete runs are kept",
                    file=sys.stderr,
                )
            return store
        if path.exists() and (not path.is_dir() or any(path.iterdir())):
            raise NotAStoreError(
                f"{path}: exists and is not an onlineq results store (no {MANIFEST}); "
                "give a new or empty directory"
            )
        path.mkdir(parents=True, exist_ok=True)
        manifest = {
            "format": STORE_FORMAT,
            "format_version": STORE_VERSION,
            "onlineq_version": package_version(),
            "created": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
            "sweep": sweep.canonical(),
            "runs": [r.model_dump(mode="json") for r in runs],
        }
        (path / "runs").mkdir(exist_ok=True)
        atomic_write_bytes(path / MANIFEST, _json_bytes(manifest))
        return cls(path, manifest)

    # -- runs ----------------------------------------------------------------------------------

    def spec(self, run_id: str) -> RunSpec:
        """The `RunSpec` of a run id of this store."""
        try:
            return self._by_id[run_id]
        except KeyError:
            raise KeyError(f"{run_id!r}: no such run in {self.path}") from None

    def run_dir(self, run_id: str) -> Path:
        """``<store>/runs/<run_id>``, refusing any id that would resolve outside it."""
        return run_dir(self.path, run_id)

    def check(self, run_id: str, refresh: bool = False) -> RunCheck:
        """Verifies one run (cached; `refresh` re-reads)."""
        if refresh or run_id not in self._checks:
            self._checks[run_id] = check_run(self.path, run_id)
        return self._checks[run_id]

    def scan(self, refresh: bool = False) -> dict[str, RunCheck]:
        """`check` of every run of the manifest, in run order."""
        return {r.run_id: self.check(r.run_id, refresh) for r in self.runs}

    def complete(self) -> list[RunSpec]:
        """The runs that are complete (checksums verified)."""
        return [r for r in self.runs if self.check(r.run_id).state == "complete"]

    def summary(self, run_id: str) -> dict[str, Any]:
        """The verified summary of a complete run; `StoreError` if it is not complete."""
        chk = self.check(run_id)
        if chk.state != "complete" or chk.summary is None:
            raise StoreError(f"run {run_id}: {chk.state} ({chk.reason})")
        return chk.summary

    def log(self, run_id: str) -> dict[str, np.ndarray]:
        """The per-trial log of a complete run, re-verified against its checksum."""
        summary = self.summary(run_id)
        path = self.run_dir(run_id) / LOG
        if sha256_file(path) != summary["files"][LOG]:
            self._checks.pop(run_id, None)
            raise StoreError(f"run {run_id}: {LOG} changed since it was verified (corrupt)")
        return read_log(path)

    def agent_path(self, run_id: str) -> Path:
        """Path of a complete run's agent file (checksum verified)."""
        self.summary(run_id)
        return self.run_dir(run_id) / AGENT

    def find(self, cell: dict[str, Any], replicate: int | None = None) -> list[RunSpec]:
        """Runs whose cell equals `cell` (as canonical JSON values), optionally one replicate."""
        key = json.dumps(cell, sort_keys=True)
        return [
            r
            for r in self.runs
            if json.dumps(r.cell, sort_keys=True) == key
            and (replicate is None or r.replicate == replicate)
        ]

    def clear_run(self, run_id: str) -> None:
        """Removes whatever a previous, unfinished attempt left in a run's directory.

        Takes the run's lock first (`run_lock`), so a worker of a killed sweep that is still
        writing the run is waited for; if that worker completed it meanwhile, it is kept.
        """
        d = self.run_dir(run_id)
        with run_lock(self.path, run_id):
            if d.exists() and check_run(self.path, run_id).state != "complete":
                shutil.rmtree(d)
        self._checks.pop(run_id, None)

    # -- sessions ------------------------------------------------------------------------------

    def record_session(self, record: dict[str, Any]) -> None:
        """Writes one invocation's record under ``sessions/`` (atomically)."""
        d = self.path / "sessions"
        d.mkdir(exist_ok=True)
        stamp = time.strftime("%Y%m%dT%H%M%S") + f"-{os.getpid()}-{time.time_ns() % 10**9}"
        atomic_write_bytes(d / f"{stamp}.json", _json_bytes(record))

    def sessions(self) -> list[dict[str, Any]]:
        """The session records, oldest first (unreadable ones are skipped)."""
        d = self.path / "sessions"
        out = []
        for p in sorted(d.glob("*.json")) if d.is_dir() else []:
            with contextlib.suppress(OSError, json.JSONDecodeError):
                out.append(json.loads(p.read_text("utf-8")))
        return out

    @contextlib.contextmanager
    def lock(self) -> Iterator[None]:
        """An exclusive lock on the store for one running sweep (released by the OS on a kill).

        POSIX only (``fcntl.flock``); elsewhere this is a no-op.
        """
        try:
            import fcntl
        except ImportError:  # pragma: no cover - not POSIX
            yield
            return
        with open(self.path / ".lock", "a+") as f:
            try:
                fcntl.flock(f.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                raise StoreError(f"{self.path}: another sweep is running on this store") from None
            try:
                yield
            finally:
                fcntl.flock(f.fileno(), fcntl.LOCK_UN)


@contextlib.contextmanager
def run_lock(store_dir: str | os.PathLike[str], run_id: str) -> Iterator[None]:
    """An exclusive lock on one run (``<store>/locks/<run_id>.lock``), held while a run is written.

    `runner.run_one` holds it from clearing the run's directory to writing its summary, and
    `Store.clear_run` takes it too. A worker process of a SIGKILLed sweep can outlive the sweep
    for a moment (until its death signal arrives) and finish the run it was writing; the lock
    makes a resumed sweep wait for it instead of writing the same run at the same time. The OS
    releases it when the holder dies. POSIX only (``fcntl.flock``); elsewhere, or on a filesystem
    without flock, this is a no-op.
    """
    run_dir(store_dir, run_id)  # a safe name
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not POSIX
        yield
        return
    d = Path(store_dir) / LOCKS
    d.mkdir(exist_ok=True)
    with open(d / f"{run_id}.lock", "a+") as f:
        try:
            fcntl.flock(f.fileno(), fcntl.LOCK_EX)
            locked = True
        except OSError:  # pragma: no cover - e.g. a network filesystem without flock
            locked = False
        try:
            yield
        finally:
            if locked:
                fcntl.flock(f.fileno(), fcntl.LOCK_UN)


def run_dir(store_dir: str | os.PathLike[str], run_id: str) -> Path:
    """``<store>/runs/<run_id>``; a run id that is not a plain, safe name is refused."""
    runs = (Path(store_dir) / "runs").resolve()
    if (
        not run_id
        or run_id in (".", "..")
        or any(c in run_id for c in "/\\\0")
        or run_id.startswith(".")
    ):
        raise StoreError(f"run id {run_id!r}: not a safe directory name")
    d = (runs / run_id).resolve()
    if d.parent != runs:
        raise StoreError(f"run id {run_id!r}: resolves outside {runs}")
    return d


def check_run(store_dir: str | os.PathLike[str], run_id: str) -> RunCheck:
    """Verifies a run's directory (see the module docstring for the states)."""
    d = run_dir(store_dir, run_id)
    spath = d / SUMMARY
    if not spath.exists():
        if d.exists() and any(d.iterdir()):
            return RunCheck(run_id, "partial", "files without a summary (interrupted)")
        return RunCheck(run_id, "missing", "not run yet")
    try:
        raw = spath.read_bytes()
        summary = json.loads(raw.decode("utf-8"))
        files = summary["files"]
        if summary.get("run_id") != run_id or not isinstance(files, dict) or not files:
            raise ValueError("summary of another run or without checksums")
    except (OSError, UnicodeDecodeError, ValueError, KeyError, TypeError) as e:
        return RunCheck(run_id, "corrupt", f"{SUMMARY} unreadable ({type(e).__name__}: {e})")
    if summary.get(SUMMARY_DIGEST) != _summary_digest(summary) or raw != _json_bytes(summary):
        return RunCheck(run_id, "corrupt", f"{SUMMARY} does not match its own checksum")
    for name, digest in files.items():
        fpath = d / name
        if Path(name).name != name or not fpath.is_file():
            return RunCheck(run_id, "corrupt", f"{name} missing")
        if sha256_file(fpath) != digest:
            return RunCheck(run_id, "corrupt", f"{name} does not match its checksum")
    return RunCheck(run_id, "complete", "", summary)


def _summary_digest(summary: dict[str, Any]) -> str:
    body = {k: v for k, v in summary.items() if k != SUMMARY_DIGEST}
    return hashlib.sha256(_json_bytes(body)).hexdigest()


def write_summary(d: Path, summary: dict[str, Any]) -> None:
    """Writes ``summary.json`` (the commit marker) atomically; call after every other file.

    The summary carries the SHA-256 of its own canonical JSON (`SUMMARY_DIGEST`), so a changed
    number in it (a flipped bit in ``final_payoff``) is detected like a damaged log.
    """
    body = {k: v for k, v in summary.items() if k != SUMMARY_DIGEST}
    atomic_write_bytes(d / SUMMARY, _json_bytes({**body, SUMMARY_DIGEST: _summary_digest(body)}))


def _diff(old: dict[str, Any], new: dict[str, Any], prefix: str = "") -> str:
    for key in sorted(set(old) | set(new)):
        a, b = old.get(key), new.get(key)
        if a != b:
            if isinstance(a, dict) and isinstance(b, dict):
                return _diff(a, b, f"{prefix}{key}.")
            return f"{prefix}{key}: stored {a!r}, asked {b!r}"
    return "no difference"
