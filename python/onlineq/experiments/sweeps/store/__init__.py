"""The results store: one directory per sweep, crash-safe, verifiable.

Layout::

    <store>/manifest.json          sweep config, package version, store format, the run list
    <store>/sessions/<stamp>.json  one record per invocation of the sweep (backend, wall time)
    <store>/runs/<run_id>/log.parquet   per-trial log: run_id, trial, payoff, outcome, steps,
                                        updates, temperature (format 1: no run_id, trial)
    <store>/runs/<run_id>/agent.npz     the trained agent (`onlineq.Agent.save`)
    <store>/runs/<run_id>/summary.json  totals + SHA-256 of the two files above; written LAST
    <store>/locks/<run_id>.lock         held while a run is written (see `run_lock`)
    <store>/.lock                       held by the sweep running on the store (`Store.lock`)

Guarantees:

- Every file is written atomically: a temporary file in the same directory, flushed and fsynced,
  then `os.replace`d onto its name, then the directory fsynced. A file is old or new, never partial.
  The manifest is written before anything else, so a store killed while being created is an
  empty directory or a whole store, and a resume goes on from either.
- `summary.json` is the commit marker. A run is *complete* iff its summary, its log and its agent
  pass `runfiles.check_run`: regular files inside the store, checksums matching, and the summary
  of the manifest's very run (id, replicate, seed, cell, config). Anything else is *partial*
  (files without a summary), *corrupt* or *missing*; a re-run reports those and redoes them;
  complete runs are never recomputed.
- A directory holding another sweep's manifest, a manifest of another store format version, or a
  non-empty directory that is not a store (or the leftovers of one being created) is refused
  before anything is written.
- Nothing is read, written or deleted through a link, and nothing but regular files is read, each
  under a size cap (`layout`); a store whose own directories or files are links, FIFOs or of the
  wrong kind is refused with a one-line `StoreError` naming the entry.
- Run ids are plain names (`runfiles.run_dir`); a manifest listing an unsafe or a repeated id is
  refused.

Store formats: 2 (written now) and 1 (before issue 14) differ only in the per-trial logs
(`runfiles.LOG_VERSION`): format 2 logs carry ``run_id`` and ``trial`` and a labelled
``outcome``. A format 1 store is read, reported and resumed as it is, never migrated: the runs
a resume adds are written in format 1 too, so every log of a store has one layout.
Every log of a store is ``<store>/runs/*/log.parquet`` (`LOG_GLOB`).
"""

from __future__ import annotations

import contextlib
import functools
import json
import os
import re
import stat
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np

from onlineq.atomic import atomic_write, atomic_write_bytes
from onlineq.experiments.sweeps.spec import RunSpec, SweepConfig
from onlineq.safe_read import FileReadError, read_bytes, read_json
from onlineq.safe_read import sha256 as _sha256

from .errors import LayoutError, NotAStoreError, StoreError, StoreMismatchError, StoreVersionError
from .layout import (
    AGENT,
    LOCKS,
    LOG,
    MANIFEST,
    MAX_AGENT_BYTES,
    MAX_LOG_BYTES,
    MAX_MANIFEST_BYTES,
    MAX_SESSION_BYTES,
    OWN_DIRS,
    RUNS,
    SESSIONS,
    STORE_LOCK,
    SUMMARY,
    check_layout,
    own_dir,
    remove_entry,
)
from .locks import LockBusyError, file_lock
from .runfiles import (
    LOG_COLUMNS,
    LOG_VERSION,
    OUTCOME_LABELS,
    SUMMARY_DIGEST,
    RunCheck,
    RunState,
    check_run,
    diff,
    json_bytes,
    log_table,
    parse_log,
    read_log,
    run_dir,
    write_log,
    write_summary,
)

__all__ = [
    "AGENT",
    "LOG",
    "LOG_COLUMNS",
    "LOG_GLOB",
    "LOG_VERSION",
    "OUTCOME_LABELS",
    "STORE_FORMAT",
    "STORE_VERSION",
    "STORE_VERSIONS_READ",
    "SUMMARY",
    "SUMMARY_DIGEST",
    "LayoutError",
    "LockBusyError",
    "NotAStoreError",
    "RunCheck",
    "RunState",
    "Store",
    "StoreError",
    "StoreMismatchError",
    "StoreVersionError",
    "atomic_write",
    "atomic_write_bytes",
    "check_run",
    "log_table",
    "log_version",
    "package_version",
    "read_log",
    "run_dir",
    "run_lock",
    "sha256_file",
    "write_log",
    "write_summary",
]

STORE_FORMAT = "onlineq-results-store"
"""The `format` field of every manifest."""
STORE_VERSION = 2
"""Version of the store layout written (see the module docstring)."""
STORE_VERSIONS_READ = (1, 2)
"""The store versions read and resumed; a store of another version is refused."""
LOG_GLOB = f"{RUNS}/*/{LOG}"
"""Every run's log, relative to the store (``pl.read_parquet(f"{store}/{LOG_GLOB}")``): the
logs of runs not (yet) complete too; join on ``run_id`` with `onlineq.results.load`'s complete
runs, or take `onlineq.results.log_files`."""
_CREATION_LEFTOVER = re.compile(rf"\.{re.escape(MANIFEST)}\..*\.tmp")
"""The temporary manifest of a creation killed before its rename (`atomic_write`'s name)."""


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


def sha256_file(path: Path) -> str:
    """Hex SHA-256 of a run file (a regular file, never through a link, under the size cap)."""
    return _sha256(path, max(MAX_LOG_BYTES, MAX_AGENT_BYTES))


@functools.lru_cache(maxsize=16)
def _log_version(path: str, inode: int, mtime_ns: int) -> int:
    # the manifest's format only: a worker need not know the sweep's experiments (one
    # registered in the parent process alone is not in the registry of a fresh worker)
    return _logs_of(Store._read_manifest(Path(path)))


def _logs_of(manifest: dict[str, Any]) -> int:
    """The log layout of a store of this manifest (`runfiles.LOG_VERSION`): its format's."""
    return 1 if manifest["format_version"] == 1 else LOG_VERSION


def log_version(store_dir: str | os.PathLike[str]) -> int:
    """The layout of the per-trial logs a run of the store at `store_dir` is written in (its
    format's: a format 1 store gets format 1 logs). Read once per store and process (a worker
    writing many runs of one store parses its manifest once)."""
    path = os.path.abspath(store_dir)
    try:
        st = os.lstat(os.path.join(path, MANIFEST))
    except FileNotFoundError:
        raise NotAStoreError(f"{path}: not an onlineq results store (no {MANIFEST})") from None
    return _log_version(path, st.st_ino, st.st_mtime_ns)


def run_lock(
    store_dir: str | os.PathLike[str], run_id: str, timeout: float | None = None
) -> contextlib.AbstractContextManager[None]:
    """An exclusive lock on one run (``<store>/locks/<run_id>.lock``), held while a run is written.

    `runner.run_one` holds it from clearing the run's directory to writing its summary, and
    `Store.clear_run` takes it too. A worker process of a SIGKILLed sweep can outlive the sweep
    for a moment and finish the run it was writing; the lock makes a resumed sweep wait for it
    instead of writing the same run at the same time. The OS releases it when the holder dies.
    A lock held by a live process is waited for with a message naming the holder; after
    `timeout` seconds (if given) `LockBusyError`. See `locks`.
    """
    run_dir(store_dir, run_id)  # a safe name
    root = Path(store_dir)
    try:
        locks = own_dir(root, LOCKS, create=True)
    except FileNotFoundError:
        raise StoreError(f"{root}: not a results store (no such directory)") from None
    return file_lock(locks / f"{run_id}.lock", f"run {run_id}", wait=True, timeout=timeout)


def _leftovers(path: Path) -> list[Path] | None:
    """The entries of `path` if they are all what a store creation killed before its manifest
    leaves (empty own directories, a temporary manifest, the store lock); None otherwise."""
    found = []
    with os.scandir(path) as entries:
        for e in entries:
            if e.name in OWN_DIRS and e.is_dir(follow_symlinks=False):
                with os.scandir(e.path) as inner:
                    if any(inner):
                        return None
            elif not (
                e.is_file(follow_symlinks=False)
                and (_CREATION_LEFTOVER.fullmatch(e.name) or e.name == STORE_LOCK)
            ):
                return None
            found.append(Path(e.path))
    return found


class Store:
    """An opened results store (see the module docstring for the layout and guarantees)."""

    def __init__(self, path: Path, manifest: dict[str, Any]) -> None:
        self.path = Path(path)
        self.manifest = manifest
        self.config = SweepConfig.model_validate(manifest["sweep"])
        self.runs = [RunSpec.model_validate(r) for r in manifest["runs"]]
        self._by_id: dict[str, RunSpec] = {}
        for r in self.runs:
            run_dir(self.path, r.run_id)  # a safe name, or StoreError naming it
            if r.run_id in self._by_id:
                raise StoreError(f"run id {r.run_id!r} is listed twice")
            self._by_id[r.run_id] = r
        self._checks: dict[str, RunCheck] = {}

    def _check_runs(self) -> None:
        """Refuses a manifest whose run list is not its sweep's (issue 33: an edited ``"runs":
        []`` gave an empty report beside complete runs): empty where its sweep has runs, or a run
        that is not one of its sweep's expansion (cell, replicate, seed and config; compared as a
        set, since the manifest's canonical JSON sorts the grid's keys). Fewer runs than the
        expansion is a store that `--extend` grows (its experiments declare more runs in this
        onlineq), so it opens; `create_or_open` then refuses it without `extend`. A sweep whose
        experiments declare only side runs has no runs of its own (issue 27).
        """
        expected = {_run_key(r): r for r in self.config.expand()}
        if not self.runs and expected:
            raise StoreError(f"it lists no runs; its sweep has {len(expected)} (edited?)")
        for r in self.runs:
            if _run_key(r) not in expected:
                raise StoreError(
                    f"run {r.run_id} is not a run of its sweep (edited, or its experiments "
                    "declare other runs in this onlineq?)"
                )

    # -- opening -------------------------------------------------------------------------------

    @staticmethod
    def _read_manifest(path: Path) -> dict[str, Any]:
        mpath = path / MANIFEST
        if not path.is_dir():
            raise NotAStoreError(f"{path}: not a results store (no such directory)")
        if not os.path.lexists(mpath):
            raise NotAStoreError(f"{path}: not an onlineq results store (no {MANIFEST})")
        check_layout(path)
        try:
            manifest = read_json(mpath, MAX_MANIFEST_BYTES)
        except FileReadError as e:
            raise NotAStoreError(f"{mpath}: unreadable manifest ({e.reason})") from None
        if not isinstance(manifest, dict) or manifest.get("format") != STORE_FORMAT:
            raise NotAStoreError(f"{mpath}: not an onlineq results store manifest")
        version = manifest.get("format_version")
        if version not in STORE_VERSIONS_READ or isinstance(version, bool):
            raise StoreVersionError(
                f"{path}: store format version {_short(version)} (written by onlineq "
                f"{_short(manifest.get('onlineq_version', '?'), quote=False)}) is incompatible "
                f"with this onlineq {package_version()}, which reads store format versions "
                f"{' and '.join(map(str, STORE_VERSIONS_READ))}; re-run the sweep into a new "
                "directory"
            )
        return manifest

    @classmethod
    def open(cls, path: str | os.PathLike[str]) -> Store:
        """Opens an existing store for reading; clear errors if it is not one or incompatible."""
        path = Path(path)
        manifest = cls._read_manifest(path)
        try:
            store = cls(path, manifest)
            store._check_runs()
            return store
        except StoreError as e:
            raise NotAStoreError(f"{path / MANIFEST}: invalid manifest ({e})") from None
        except Exception as e:
            why = " ".join(str(e).split())[:300]
            raise NotAStoreError(f"{path / MANIFEST}: invalid manifest ({why})") from None

    @classmethod
    def create_or_open(
        cls, path: str | os.PathLike[str], sweep: SweepConfig, extend: bool = False
    ) -> Store:
        """The store of `sweep` at `path`: created if new, checked to be the same sweep if not.

        Refuses (before writing anything) a directory holding another sweep's store, a store of
        another format version, or a non-empty directory that is not a store. A directory left
        by a creation killed before its manifest was written (empty own directories, a temporary
        manifest) counts as empty. With `extend`, a store of another sweep is *extended* to
        `sweep` when `sweep`'s runs include every run of the store unchanged (more seeds, more
        cells): see `_extend`.
        """
        path = Path(path)
        runs = sweep.expand()
        if os.path.lexists(path / MANIFEST):
            return cls._reopen(path, sweep, runs, extend)
        leftovers: list[Path] = []
        if path.exists() or os.path.islink(path):
            found = _leftovers(path) if path.is_dir() else None
            if found is None:
                raise NotAStoreError(
                    f"{path}: exists and is not an onlineq results store (no {MANIFEST}); "
                    "give a new or empty directory"
                )
            leftovers = found
        for p in leftovers:
            if p.name != STORE_LOCK and not p.is_dir():
                p.unlink()  # a temporary manifest of the killed creation
        path.mkdir(parents=True, exist_ok=True)
        manifest = {
            "format": STORE_FORMAT,
            "format_version": STORE_VERSION,
            "onlineq_version": package_version(),
            "created": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
            "sweep": sweep.canonical(),
            "runs": [r.model_dump(mode="json") for r in runs],
        }
        atomic_write_bytes(path / MANIFEST, json_bytes(manifest))  # first: the store exists
        own_dir(path, RUNS, create=True)
        return cls(path, manifest)

    @classmethod
    def _reopen(
        cls, path: Path, sweep: SweepConfig, runs: list[RunSpec], extend: bool = False
    ) -> Store:
        store = cls.open(path)
        if store.config.canonical() != sweep.canonical():
            if extend:
                return store._extend(sweep, runs)
            raise StoreMismatchError(
                f"{path}: holds the store of a different sweep "
                f"({diff(store.config.canonical(), sweep.canonical())}); "
                "use another output directory, or --extend if this sweep only adds runs"
            )
        old = [r.model_dump(mode="json") for r in store.runs]
        if old != [r.model_dump(mode="json") for r in runs]:
            if extend:  # the same experiments, which now declare more runs
                return store._extend(sweep, runs)
            raise StoreMismatchError(
                f"{path}: the manifest's run list differs from this sweep's expansion "
                "(seed derivation or config defaults changed, or the manifest was edited?); "
                "use another directory, or --extend if the experiments now declare more runs"
            )
        if store.manifest.get("onlineq_version") != package_version():
            print(
                f"note: {path} was created by onlineq {store.manifest.get('onlineq_version')}"
                f", this is {package_version()}; its complete runs are kept",
                file=sys.stderr,
            )
        return store

    def _extend(self, sweep: SweepConfig, runs: list[RunSpec]) -> Store:
        """This store grown to `sweep`, whose runs must include every run listed here unchanged
        (same id, cell, replicate, seed and config): more seeds or more cells of the same base.

        Nothing of the store's runs is touched; only the manifest is replaced (atomically, under
        the store's lock, so no sweep is running on it), with the sweep it replaces appended to
        its ``"extended"`` history. A run listed here that `sweep` lacks or changes is refused
        before anything is written, naming the run. Run seeds do not depend on the number of
        seeds or cells (`derive_seed`), so an extended store holds the same bits as a store
        created for `sweep` from the start.
        """
        new = {r.run_id: r.model_dump(mode="json") for r in runs}
        for r in self.runs:
            mine = r.model_dump(mode="json")
            if r.run_id not in new:
                raise StoreMismatchError(
                    f"{self.path}: cannot extend: run {r.run_id} of the store is not in this "
                    "sweep (an extension may only add runs); use another output directory"
                )
            if new[r.run_id] != mine:
                raise StoreMismatchError(
                    f"{self.path}: cannot extend: run {r.run_id} differs in this sweep "
                    f"({diff(mine, new[r.run_id])}); use another output directory"
                )
        history = [*self.manifest.get("extended", [])]
        history.append(
            {
                "at": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
                "onlineq_version": package_version(),
                "sweep": self.config.canonical(),
                "runs": len(self.runs),
            }
        )
        manifest = {
            **self.manifest,
            "sweep": sweep.canonical(),
            "runs": list(new.values()),
            "extended": history,
        }
        with self.lock():
            atomic_write_bytes(self.path / MANIFEST, json_bytes(manifest))
        print(
            f"note: {self.path} extended from {len(self.runs)} to {len(runs)} runs; "
            "its complete runs are kept",
            file=sys.stderr,
        )
        return type(self)(self.path, manifest)

    # -- runs ----------------------------------------------------------------------------------

    @property
    def log_version(self) -> int:
        """Layout of this store's per-trial logs (`runfiles.LOG_VERSION`): its format's."""
        return _logs_of(self.manifest)

    def spec(self, run_id: str) -> RunSpec:
        """The `RunSpec` of a run id of this store."""
        try:
            return self._by_id[run_id]
        except KeyError:
            raise KeyError(f"{run_id!r}: no such run in {self.path}") from None

    def run_dir(self, run_id: str) -> Path:
        """``<store>/runs/<run_id>``, refusing any id that is not a plain name."""
        return run_dir(self.path, run_id)

    def check(self, run_id: str, refresh: bool = False) -> RunCheck:
        """Verifies one run against its files and the manifest (cached; `refresh` re-reads)."""
        if refresh or run_id not in self._checks:
            self._checks[run_id] = check_run(self.path, run_id, self.spec(run_id))
        return self._checks[run_id]

    def scan(self, refresh: bool = False) -> dict[str, RunCheck]:
        """`check` of every run of the manifest, in run order."""
        if refresh:
            check_layout(self.path)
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
        """The per-trial log of a complete run, read once and verified against its checksum."""
        import hashlib

        summary = self.summary(run_id)
        try:
            data = read_bytes(self.run_dir(run_id) / LOG, MAX_LOG_BYTES)
        except FileReadError as e:
            self._checks.pop(run_id, None)
            raise StoreError(f"run {run_id}: {LOG} unreadable ({e.reason}; corrupt)") from None
        if hashlib.sha256(data).hexdigest() != summary["files"][LOG]:
            self._checks.pop(run_id, None)
            raise StoreError(f"run {run_id}: {LOG} changed since it was verified (corrupt)")
        try:
            log = parse_log(data)
        except ValueError as e:
            raise StoreError(f"run {run_id}: {LOG} {e} (corrupt)") from None
        if len(log["payoff"]) != summary.get("trials"):
            raise StoreError(f"run {run_id}: {LOG} does not hold every trial (corrupt)")
        return log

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

    def clear_run(self, run_id: str, lock_timeout: float | None = None) -> None:
        """Removes whatever a previous, unfinished attempt left in a run's directory.

        Takes the run's lock first (`run_lock`, waiting up to `lock_timeout` seconds if given),
        so a worker of a killed sweep that is still writing the run is waited for; if that worker
        completed it meanwhile, it is kept. A run entry that is a link, a file or a FIFO is
        unlinked itself (its target is never touched).
        """
        d = self.run_dir(run_id)
        with run_lock(self.path, run_id, lock_timeout):
            check_layout(self.path)
            if check_run(self.path, run_id, self.spec(run_id)).state != "complete":
                remove_entry(d)
        self._checks.pop(run_id, None)

    # -- sessions ------------------------------------------------------------------------------

    def record_session(self, record: dict[str, Any]) -> None:
        """Writes one invocation's record under ``sessions/`` (atomically)."""
        d = own_dir(self.path, SESSIONS, create=True)
        stamp = time.strftime("%Y%m%dT%H%M%S") + f"-{os.getpid()}-{time.time_ns() % 10**9}"
        atomic_write_bytes(d / f"{stamp}.json", json_bytes(record))

    def sessions(self) -> list[dict[str, Any]]:
        """The session records, oldest first (unreadable or malformed ones are skipped)."""
        d = own_dir(self.path, SESSIONS, create=False)
        if not d.exists():
            return []
        with os.scandir(d) as entries:
            names = sorted(e.name for e in entries if e.name.endswith(".json"))
        out = []
        for name in names:
            with contextlib.suppress(FileReadError):
                record = read_json(d / name, MAX_SESSION_BYTES)
                if isinstance(record, dict) and _numbers(record, "wall_time", "workers"):
                    out.append(record)
        return out

    @contextlib.contextmanager
    def lock(self) -> Iterator[None]:
        """An exclusive lock on the store for one running sweep (released by the OS on a kill).

        POSIX only (``fcntl.flock``); elsewhere this is a no-op.
        """
        check_layout(self.path)
        with contextlib.ExitStack() as held:
            try:
                held.enter_context(file_lock(self.path / STORE_LOCK, str(self.path), wait=False))
            except LockBusyError as e:
                raise StoreError(
                    f"{self.path}: another sweep is running on this store (held by {e.holder})"
                ) from None
            _multiprocessing_dir()
            yield


TEMP_PREFIX = "onlineq-"
"""A sweep's `multiprocessing` directory is made in ``<system temp>/onlineq-<pid>``
(`Store.lock`)."""


def _multiprocessing_dir() -> None:
    """`multiprocessing`'s temporary directory (its ``pymp-*``, which holds the fork server's
    socket) made in ``<system temp>/onlineq-<pid>`` if this process has none yet, and the ones
    of processes no longer alive removed first: a SIGKILLed sweep cannot remove its own (issue
    33: every one left a ``pymp-*/listener-*`` behind, never cleaned). Nothing else's temporary
    files move (Ray's, tensorboardX's stay where they were). Python caches the directory for the
    process, and removes it at exit as it does its own."""
    import multiprocessing.process
    import multiprocessing.util
    import shutil
    import tempfile

    from onlineq.atomic import _alive

    system = Path(tempfile.gettempdir())
    with contextlib.suppress(OSError), os.scandir(system) as entries:
        for e in list(entries):
            pid = e.name[len(TEMP_PREFIX) :]
            if not (e.name.startswith(TEMP_PREFIX) and pid.isdigit()) or _alive(int(pid)):
                continue
            with contextlib.suppress(OSError):
                st = e.stat(follow_symlinks=False)
                if stat.S_ISDIR(st.st_mode) and st.st_uid == os.getuid():
                    remove_entry(Path(e.path))
    config = multiprocessing.process.current_process()._config  # type: ignore[attr-defined]
    if config.get("tempdir") is not None:
        return
    mine = system / f"{TEMP_PREFIX}{os.getpid()}"
    if len(os.fsencode(mine)) + len("/pymp-xxxxxxxx/listener-xxxxxxxx") >= 104:
        return  # a socket path that long cannot be bound (AF_UNIX): Python's own place
    try:
        mine.mkdir(mode=0o700, exist_ok=True)
        st = os.lstat(mine)
        if not stat.S_ISDIR(st.st_mode) or st.st_uid != os.getuid():
            return  # planted by someone else
        made = tempfile.mkdtemp(prefix="pymp-", dir=mine)
    except OSError:  # pragma: no cover - an unusable system temp dir
        return
    remove = getattr(multiprocessing.util, "_remove_temp_dir", None)
    if remove is not None:
        multiprocessing.util.Finalize(None, remove, args=(shutil.rmtree, made), exitpriority=-100)
    config["tempdir"] = made


def _run_key(run: RunSpec) -> str:
    """A run as its sweep defines it (all but the id, whose parts follow the grid's order)."""
    return json.dumps(run.model_dump(mode="json", exclude={"run_id"}), sort_keys=True)


def _short(value: Any, quote: bool = True) -> str:
    """A value for a one-line message: its repr (or str), cut at 40 characters."""
    text = repr(value) if quote else str(value)
    return text if len(text) <= 40 else text[:37] + "..."


def _numbers(record: dict[str, Any], *keys: str) -> bool:
    """True if each of `keys` that `record` has is a number (or None), not a bool."""
    for key in keys:
        v = record.get(key)
        if v is not None and (isinstance(v, bool) or not isinstance(v, int | float)):
            return False
    return True
