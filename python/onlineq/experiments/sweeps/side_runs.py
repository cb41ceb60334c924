"""Side runs: the computations an experiment needs that are not `TrainConfig` trial runs.

The results store holds training runs of the robot world, one `TrainConfig` each. Some
experiments beyond the paper need other runs: the continuing world of §7 (`continuing_world`: a
stream of millions of steps, no trials), tabular learners on Gymnasium grids (`tabular_rules`),
a DQN from Stable-Baselines3 (`dqn_baseline`). These are *side runs*: each is a JSON `spec` (every
value its result depends on, seeds included) and a module-level function ``fn(spec, store_dir) ->
{name: array}`` (the store's directory is for side runs that read a run of the store, e.g. a
trained agent, whose checksum is then part of the spec). `run_side` computes the side runs of
one experiment that are not yet complete, in parallel, and returns every result. They are kept
beside the store's runs, under ``<store>/side/<experiment>/``:

- ``<key>.npz``: the result arrays (`numpy.savez`, loaded without pickle);
- ``<key>.json``: the record: the spec, the SHA-256 of the ``.npz``, the onlineq version and the
  wall time. It is written last (atomically, `onlineq.atomic`), so it is the commit marker.

A side run is *complete* iff its record parses, holds exactly the spec asked for, and the
SHA-256 of its ``.npz`` matches; the directories must be real ones and the files regular files
under a size cap, never read through a link (`onlineq.safe_read`, as the store's own files);
anything else is recomputed (a changed spec is never answered with
an old result). Each result depends on its spec alone, so the bits do not depend on the number of
workers, on the order or on interruptions; re-running resumes. A side run holds the store's
per-run lock (`store.run_lock`, under the name ``side-<experiment>-<key>``) while it writes.

Why not the store's own runs: a `RunSpec` is a `TrainConfig` trial run, and its log a per-trial
table; widening both for runs of another shape would change the manifest of every store (another
developer owns the store and the run layer). Side runs are minutes to an hour of compute on the
local cores (no Ray), they run inside the experiment's `analyse`, and they are kept with the store
they belong to, so `onlineq plot` and the report re-read them without recomputing.
"""

from __future__ import annotations

import hashlib
import io
import json
import multiprocessing as mp
import os
import re
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from onlineq.atomic import atomic_write, atomic_write_bytes
from onlineq.experiments.sweeps.backends import stop_workers
from onlineq.experiments.sweeps.store import Store, StoreError, package_version, run_lock
from onlineq.experiments.sweeps.store.layout import own_dir
from onlineq.safe_read import is_real_dir, read_bytes, read_json, sha256

__all__ = [
    "SIDE",
    "SideRun",
    "SideRunError",
    "load_side",
    "run_side",
    "side_compute",
    "side_dir",
    "side_state",
    "spec_digest",
]

SIDE = "side"
"""The directory of side runs inside a store."""
MAX_RECORD_BYTES = 1 << 20
"""Largest side-run record read (one is a few KiB)."""
MAX_RESULT_BYTES = 256 << 20
"""Largest side-run result read (the largest here, a DQN's 2 M steps, is a few MiB)."""
_KEY = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._+-]*$")

SideFn = Callable[[dict[str, Any], Path], dict[str, np.ndarray]]


class SideRunError(StoreError):
    """Some side runs raised; the others were completed and kept."""


@dataclass(frozen=True)
class SideRun:
    """One side run: a `key` (a file name, unique in its experiment) and its JSON `spec`."""

    key: str
    spec: dict[str, Any]

    def __post_init__(self) -> None:
        if not _KEY.match(self.key):
            raise ValueError(f"side run key {self.key!r}: letters, digits and . _ + - only")


def _canonical(spec: dict[str, Any]) -> str:
    return json.dumps(spec, sort_keys=True, separators=(",", ":"), allow_nan=False)


def spec_digest(spec: dict[str, Any]) -> str:
    """SHA-256 of a spec's canonical JSON."""
    return hashlib.sha256(_canonical(spec).encode("utf-8")).hexdigest()


def side_dir(store: Store, experiment: str, create: bool = False) -> Path:
    """``<store>/side/<experiment>``: real directories (created if `create`), never links."""
    if not _KEY.match(experiment):
        raise ValueError(f"experiment {experiment!r}: not a safe directory name")
    own_dir(store.path, SIDE, create)
    return own_dir(store.path, f"{SIDE}/{experiment}", create)


def side_compute(store: Store) -> tuple[int, float]:
    """(count, seconds): the side runs recorded in `store`, every experiment's, and the sum of
    their wall times (compute, like the header's sum over the store's runs). Records that do not
    parse are not counted; links are not followed."""
    root = store.path / SIDE
    count, seconds = 0, 0.0
    if not is_real_dir(root):
        return count, seconds
    for d in sorted(p for p in root.iterdir() if is_real_dir(p)):
        for record in sorted(d.glob("*.json")):
            try:
                seconds += float(read_json(record, MAX_RECORD_BYTES)["wall_time"])
            except (OSError, UnicodeDecodeError, ValueError, KeyError, TypeError):
                continue
            count += 1
    return count, seconds


def side_state(directory: Path, run: SideRun) -> tuple[str, str]:
    """(state, reason): ``"complete"``, ``"missing"`` or ``"stale"`` (recomputed: no record, an
    unreadable one, another spec, a missing or changed result file)."""
    record, data = directory / f"{run.key}.json", directory / f"{run.key}.npz"
    if not record.exists():
        return ("stale", "result without a record") if data.exists() else ("missing", "")
    try:
        rec = read_json(record, MAX_RECORD_BYTES)
        if rec["spec_sha256"] != spec_digest(run.spec) or _canonical(rec["spec"]) != _canonical(
            run.spec
        ):
            return "stale", "recorded for another spec"
        if not data.exists() or sha256(data, MAX_RESULT_BYTES) != rec["sha256"]:
            return "stale", "result file missing or changed"
    except (OSError, UnicodeDecodeError, ValueError, KeyError, TypeError) as e:
        return "stale", f"unreadable record ({type(e).__name__})"
    return "complete", ""


def _compute(directory: str, key: str, spec: dict[str, Any], fn: SideFn, lock_root: str) -> str:
    """Computes one side run and writes its result, then its record (the commit marker)."""
    d = Path(directory)
    with run_lock(lock_root, f"{SIDE}-{d.name}-{key}"):
        run = SideRun(key, spec)
        if side_state(d, run)[0] == "complete":  # finished meanwhile by another process
            return key
        t0 = time.perf_counter()
        arrays = fn(spec, Path(lock_root))
        wall = time.perf_counter() - t0
        clean = {str(k): np.asarray(v, order="C") for k, v in arrays.items()}
        if any(v.dtype == object for v in clean.values()):
            raise TypeError(f"side run {key}: object arrays cannot be stored without pickle")
        data = d / f"{key}.npz"
        atomic_write(data, lambda p: np.savez(p, **clean), suffix=".npz")
        record = {
            "key": key,
            "spec": spec,
            "spec_sha256": spec_digest(spec),
            "sha256": sha256(data, MAX_RESULT_BYTES),
            "onlineq_version": package_version(),
            "wall_time": wall,
        }
        atomic_write_bytes(d / f"{key}.json", (json.dumps(record, indent=1) + "\n").encode())
    return key


def load_side(directory: Path, run: SideRun) -> dict[str, np.ndarray]:
    """The verified result of a complete side run; `StoreError` if it is not complete."""
    state, why = side_state(directory, run)
    if state != "complete":
        raise StoreError(f"side run {directory.name}/{run.key}: {state} {why}".strip())
    data = read_bytes(directory / f"{run.key}.npz", MAX_RESULT_BYTES)
    rec = read_json(directory / f"{run.key}.json", MAX_RECORD_BYTES)
    if hashlib.sha256(data).hexdigest() != rec["sha256"]:  # changed since it was checked
        raise StoreError(f"side run {directory.name}/{run.key}: result changed while read")
    with np.load(io.BytesIO(data), allow_pickle=False) as z:
        return {k: z[k] for k in z.files}


_default_workers: int | None = None
"""Workers of the side runs that ask for none, while `default_workers` holds."""


@contextmanager
def default_workers(n: int | None) -> Iterator[None]:
    """Side runs started inside that ask for no number of workers use `n` (None: no change):
    how `reproduce --workers N` reaches the side runs of its experiments' analyses."""
    global _default_workers
    before = _default_workers
    if n is not None:
        _default_workers = n
    try:
        yield
    finally:
        _default_workers = before


def _workers(workers: int | None, todo: int) -> int:
    """The pool size: `workers`, else the enclosing `default_workers`, else
    $ONLINEQ_SIDE_WORKERS, else every core; never more than the runs to do."""
    env = os.environ.get("ONLINEQ_SIDE_WORKERS")
    if workers is None:
        workers = _default_workers
    n = workers if workers is not None else int(env) if env else (os.cpu_count() or 1)
    if n < 1:
        raise ValueError(f"workers = {n}: must be >= 1")
    return max(1, min(n, todo))


def run_side(
    store: Store,
    experiment: str,
    runs: Sequence[SideRun],
    fn: SideFn,
    workers: int | None = None,
) -> dict[str, dict[str, np.ndarray]]:
    """Every side run's result (key -> arrays), computing those not yet complete.

    `fn` must be a module-level function (it runs in worker processes: ``forkserver`` on Linux,
    ``spawn`` elsewhere). `workers`: processes (default: the enclosing `default_workers`, else
    ``$ONLINEQ_SIDE_WORKERS``, else every core); 1 runs inline. A side run that raises is
    reported at the end (`SideRunError`) after the others finished; they are kept.
    """
    keys = [r.key for r in runs]
    if len(set(keys)) != len(keys):
        raise ValueError(f"side runs of {experiment}: duplicate keys")
    d = side_dir(store, experiment, create=True)
    todo = [r for r in runs if side_state(d, r)[0] != "complete"]
    if todo:
        n = _workers(workers, len(todo))
        print(
            f"{experiment}: {len(runs)} side runs, {len(runs) - len(todo)} complete, "
            f"running {len(todo)} on {n} worker(s)",
            flush=True,
        )
        t0 = time.perf_counter()
        failed = _run_all(d, todo, fn, n, str(store.path))
        print(f"{experiment}: side runs done in {time.perf_counter() - t0:.1f} s", flush=True)
        if failed:
            shown = "; ".join(f"{k}: {e}" for k, e in failed[:3])
            more = f"; and {len(failed) - 3} more" if len(failed) > 3 else ""
            raise SideRunError(f"{experiment}: {len(failed)} side run(s) failed: {shown}{more}")
    return {r.key: load_side(d, r) for r in runs}


def _run_all(
    d: Path, todo: Sequence[SideRun], fn: SideFn, workers: int, lock_root: str
) -> list[tuple[str, str]]:
    failed: list[tuple[str, str]] = []
    if workers == 1:
        for r in todo:
            try:
                _compute(str(d), r.key, r.spec, fn, lock_root)
            except Exception as e:  # reported after the others ran
                failed.append((r.key, f"{type(e).__name__}: {e}"))
        return failed
    method = "forkserver" if sys.platform.startswith("linux") else "spawn"
    with ProcessPoolExecutor(max_workers=workers, mp_context=mp.get_context(method)) as pool:
        futures = {pool.submit(_compute, str(d), r.key, r.spec, fn, lock_root): r for r in todo}
        try:
            for fut in as_completed(futures):
                try:
                    fut.result()
                except Exception as e:
                    failed.append((futures[fut].key, f"{type(e).__name__}: {e}"))
        except KeyboardInterrupt:
            # Ctrl-C or SIGTERM: leaving the `with` would wait for every queued run; stop the
            # workers now (the runs they were computing are redone by a resumed sweep)
            stop_workers(pool)
            raise
    return failed
