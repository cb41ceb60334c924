"""Side runs: the computations an experiment needs that are not `TrainConfig` trial runs.

The results store holds training runs of the robot world, one `TrainConfig` each. Some
experiments beyond the paper need other runs: the continuing world of §7 (`continuing_world`: a
stream of millions of steps, no trials), tabular learners on Gymnasium grids (`tabular_rules`),
a DQN from Stable-Baselines3 (`dqn_baseline`). These are *side runs*: each is a JSON `spec` (every
value its result depends on, seeds included) and a module-level function ``fn(spec, store_dir) ->
{name: array}`` (the store's directory is for side runs that read a run of the store, e.g. a
trained agent, whose checksum is then part of the spec). An experiment declares its side runs
(`Experiment.side`: the store -> a list of `SideBatch`: a directory, a function and its runs);
the sweep (`runner.run_sweep`) computes those not yet complete once the store's runs are, as
jobs of its own backend (`backends.Job`: local processes or Ray, the same retry of a dead
worker, reaping and Ctrl-C as the store's runs), and `analyse` only reads them (`load_batch`;
missing ones are a `MissingSideRunsError` error naming the command that computes them). `run_side`
computes one batch directly (tests, scripts). They are kept beside the store's runs, under
``<store>/side/<experiment>/``:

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
table; widening both for runs of another shape would change the manifest of every store. Side
runs are kept with the store they belong to, so `onlineq plot` and the report re-read them and
never compute.
"""

from __future__ import annotations

import hashlib
import io
import json
import re
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from onlineq.atomic import atomic_write, atomic_write_bytes
from onlineq.experiments.sweeps.backends import Backend, InlineBackend, Job, LocalBackend
from onlineq.experiments.sweeps.store import Store, StoreError, package_version, run_lock
from onlineq.experiments.sweeps.store.layout import own_dir
from onlineq.safe_read import is_real_dir, read_bytes, read_json, sha256

__all__ = [
    "SIDE",
    "MissingSideRunsError",
    "SideBatch",
    "SideRun",
    "SideRunError",
    "compute",
    "load_batch",
    "load_side",
    "run_batches",
    "run_side",
    "side_compute",
    "side_dir",
    "side_jobs",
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


class MissingSideRunsError(StoreError):
    """An analysis asked for side runs that are not complete (the sweep computes them)."""


@dataclass(frozen=True)
class SideRun:
    """One side run: a `key` (a file name, unique in its experiment) and its JSON `spec`."""

    key: str
    spec: dict[str, Any]

    def __post_init__(self) -> None:
        if not _KEY.match(self.key):
            raise ValueError(f"side run key {self.key!r}: letters, digits and . _ + - only")


@dataclass(frozen=True)
class SideBatch:
    """The side runs of one directory (`directory`: under ``<store>/side/``, usually the
    experiment's name), computed by the module-level function `fn`."""

    directory: str
    fn: SideFn
    runs: tuple[SideRun, ...]

    def __post_init__(self) -> None:
        keys = [r.key for r in self.runs]
        if len(set(keys)) != len(keys):
            raise ValueError(f"side runs of {self.directory}: duplicate keys")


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


def compute(directory: str, key: str, spec: dict[str, Any], fn: SideFn, lock_root: str) -> str:
    """Computes one side run and writes its result, then its record (the commit marker): the
    function of a side run's `Job`, in a worker process or a Ray task."""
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


def side_jobs(store: Store, batch: SideBatch) -> list[Job]:
    """The jobs of the side runs of `batch` that are not complete (`compute` each)."""
    d = side_dir(store, batch.directory, create=True)
    return [
        Job(
            f"{batch.directory}/{r.key}",
            compute,
            (str(d), r.key, r.spec, batch.fn, str(store.path)),
        )
        for r in batch.runs
        if side_state(d, r)[0] != "complete"
    ]


def run_batches(store: Store, batches: Sequence[SideBatch], backend: Backend) -> list[str]:
    """Computes every incomplete side run of `batches` on `backend`; returns the failures as
    ``"<directory>/<key>: <error>"`` lines (the others are kept). Ctrl-C stops the backend's
    workers as it stops a sweep's."""
    jobs = [j for b in batches for j in side_jobs(store, b)]
    failed: list[str] = []
    if not jobs:
        return failed
    total = sum(len(b.runs) for b in batches)
    names = ", ".join(sorted({b.directory for b in batches}))
    print(
        f"{names}: {total} side runs, {total - len(jobs)} complete, running {len(jobs)} "
        f"on {backend.name} ({backend.workers} worker(s))",
        flush=True,
    )
    t0 = time.perf_counter()
    backend.run_jobs(
        jobs, lambda job, _, error: failed.append(f"{job.label}: {error}") if error else None
    )
    print(f"{names}: side runs done in {time.perf_counter() - t0:.1f} s", flush=True)
    return failed


def load_batch(store: Store, batch: SideBatch) -> dict[str, dict[str, np.ndarray]]:
    """Every side run's verified result (key -> arrays); `MissingSideRunsError` naming the first
    incomplete one if any is not complete. Never computes."""
    d = side_dir(store, batch.directory)
    for r in batch.runs:
        state, why = ("missing", "") if not is_real_dir(d) else side_state(d, r)
        if state != "complete":
            raise MissingSideRunsError(
                f"side run {batch.directory}/{r.key} is {state}{f' ({why})' if why else ''}: "
                "re-run the sweep that made this store (`onlineq reproduce ...` or `onlineq "
                f"sweep ... --out {store.path}`): it computes the side runs"
            )
    return {r.key: load_side(d, r) for r in batch.runs}


def run_side(
    store: Store,
    experiment: str,
    runs: Sequence[SideRun],
    fn: SideFn,
    workers: int | None = None,
    backend: Backend | None = None,
) -> dict[str, dict[str, np.ndarray]]:
    """Every side run's result (key -> arrays), computing those not yet complete: one batch,
    directly (tests and scripts; a sweep computes an experiment's declared batches itself).

    `fn` must be a module-level function (it runs in worker processes: ``forkserver`` on Linux,
    ``spawn`` elsewhere). `backend` (default: `LocalBackend(workers)`, or `InlineBackend` for
    ``workers=1``) runs them; a side run that raises is reported at the end (`SideRunError`)
    after the others finished; they are kept.
    """
    batch = SideBatch(experiment, fn, tuple(runs))
    if backend is None:
        if workers is not None and workers < 1:
            raise ValueError(f"workers = {workers}: must be >= 1")
        backend = InlineBackend() if workers == 1 else LocalBackend(workers)
    failed = run_batches(store, [batch], backend)
    if failed:
        shown = "; ".join(failed[:3])
        more = f"; and {len(failed) - 3} more" if len(failed) > 3 else ""
        raise SideRunError(f"{experiment}: {len(failed)} side run(s) failed: {shown}{more}")
    return load_batch(store, batch)
