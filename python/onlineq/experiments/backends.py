"""Backends: where the runs of a sweep execute. Both call the same `runner.run_one`.

Both import only `run` (one run), never `runner` (the sweep), which imports them.

- `LocalBackend`: a `concurrent.futures.ProcessPoolExecutor` (``forkserver`` context on Linux,
  ``spawn`` elsewhere: no state is inherited by fork), one task per run. On Linux its workers die
  with the sweep (``PR_SET_PDEATHSIG``), so a killed sweep leaves no orphan writing a run.
- `RayBackend`: one ``ray.remote`` task per run. With no `address` it starts a private local Ray
  instance (``address="local"``: never a cluster named by ``$RAY_ADDRESS`` or a running
  ``ray start``) bound to 127.0.0.1, without the dashboard, with `workers` CPUs, and shuts it down
  after. If Ray is already initialised in the process, that instance is used as it is.
  With an `address` it connects to that cluster (and disconnects after); its workers must see the
  store directory at the same path (a shared filesystem), since each task writes its own files.

A backend calls ``on_done(spec, summary, error)`` once per run as runs finish (any order), with
`error` a one-line string when the run raised (the sweep carries on with the others).
"""

from __future__ import annotations

import multiprocessing as mp
import os
import sys
import time
import traceback
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from pathlib import Path
from typing import Any

from .run import TrainFn, run_one
from .sweep import RunSpec

__all__ = ["Backend", "LocalBackend", "RayBackend", "make_backend"]

OnDone = Callable[[RunSpec, "dict[str, Any] | None", "str | None"], Any]


def _error(e: BaseException) -> str:
    last = traceback.format_exception_only(type(e), e)[-1].strip()
    return last


def _die_with_parent(sweep_pid: int) -> None:
    """Pool initializer: the worker dies as soon as the sweep's process does.

    So a sweep killed at any moment leaves no orphan worker behind (idle, or finishing a run
    while a resumed sweep redoes it; the per-run lock keeps the latter safe, but the orphan would
    still linger). With ``forkserver`` the worker's parent is the fork server, which outlives a
    SIGKILLed sweep, so a parent-death signal alone is not enough: a daemon thread watches the
    sweep's pid. On Linux, ``PR_SET_PDEATHSIG`` also covers the fork server's death.
    """
    import threading

    def watch() -> None:
        while True:
            try:
                os.kill(sweep_pid, 0)
            except ProcessLookupError:
                os._exit(1)
            except PermissionError:  # pragma: no cover - pid reused by another user
                os._exit(1)
            time.sleep(0.1)

    threading.Thread(target=watch, name="onlineq-sweep-watch", daemon=True).start()
    if not sys.platform.startswith("linux"):
        return
    import ctypes
    import signal

    try:
        libc = ctypes.CDLL(None, use_errno=True)
        pr_set_pdeathsig = 1
        libc.prctl(pr_set_pdeathsig, signal.SIGKILL, 0, 0, 0)
    except (OSError, AttributeError):  # pragma: no cover - no prctl
        return
    if os.getppid() == 1:  # the parent died before prctl took effect
        os._exit(1)


class Backend:
    """Interface: ``run(store_dir, specs, train_fn, on_done)``; `name` and `workers` for records."""

    name = "base"
    workers: int | None = None

    def run(
        self, store_dir: Path, specs: Sequence[RunSpec], train_fn: TrainFn | None, on_done: OnDone
    ) -> None:
        """Runs every spec with `run_one`, calling `on_done` as each finishes."""
        raise NotImplementedError


class LocalBackend(Backend):
    """Local worker processes (`workers`, default `os.cpu_count()`)."""

    name = "local"

    def __init__(self, workers: int | None = None) -> None:
        if workers is not None and workers < 1:
            raise ValueError(f"workers = {workers}: must be >= 1")
        self.workers = workers or os.cpu_count() or 1

    def run(
        self, store_dir: Path, specs: Sequence[RunSpec], train_fn: TrainFn | None, on_done: OnDone
    ) -> None:
        """Runs the specs in a process pool of `workers` processes (never more than runs)."""
        if not specs:
            return
        method = "forkserver" if sys.platform.startswith("linux") else "spawn"
        ctx = mp.get_context(method)
        n = min(self.workers or 1, len(specs))
        with ProcessPoolExecutor(
            max_workers=n,
            mp_context=ctx,
            initializer=_die_with_parent,
            initargs=(os.getpid(),),
        ) as pool:
            futures: dict[Future[dict[str, Any]], RunSpec] = {
                pool.submit(run_one, str(store_dir), spec.model_dump(mode="json"), train_fn): spec
                for spec in specs
            }
            pending = set(futures)
            try:
                while pending:
                    done, pending = wait(pending, return_when=FIRST_COMPLETED)
                    for fut in done:
                        spec = futures[fut]
                        exc = fut.exception()
                        if exc is None:
                            on_done(spec, fut.result(), None)
                        else:
                            on_done(spec, None, _error(exc))
            except BaseException:
                for fut in pending:
                    fut.cancel()
                raise


class RayBackend(Backend):
    """Ray tasks, one per run: a local instance (`workers` CPUs) or the cluster at `address`."""

    name = "ray"

    def __init__(self, address: str | None = None, workers: int | None = None) -> None:
        if workers is not None and workers < 1:
            raise ValueError(f"workers = {workers}: must be >= 1")
        self.address = address
        self.workers = workers or (None if address else os.cpu_count() or 1)

    def _init(self) -> bool:
        """Starts or connects Ray; returns True if this backend must shut it down after."""
        try:
            import ray
        except ImportError:
            raise RuntimeError(
                "backend 'ray' needs the ray package: pip install 'onlineq[ray]'"
            ) from None
        if ray.is_initialized():
            return False
        if self.address is None:
            # address="local": always a new private instance. With address=None Ray would join
            # the cluster named by $RAY_ADDRESS or the last `ray start` on this machine.
            ray.init(
                address="local",
                num_cpus=self.workers,
                include_dashboard=False,
                _node_ip_address="127.0.0.1",
                log_to_driver=False,
                configure_logging=False,
            )
        else:
            ray.init(address=self.address, log_to_driver=False, configure_logging=False)
        return True

    def run(
        self, store_dir: Path, specs: Sequence[RunSpec], train_fn: TrainFn | None, on_done: OnDone
    ) -> None:
        """Submits one task per spec and reports them as they finish."""
        if not specs:
            return
        import ray

        owned = self._init()
        try:
            task = ray.remote(num_cpus=1, max_retries=0)(run_one)
            refs = {
                task.remote(str(store_dir), spec.model_dump(mode="json"), train_fn): spec
                for spec in specs
            }
            pending = list(refs)
            while pending:
                done, pending = ray.wait(pending, num_returns=1)
                for ref in done:
                    spec = refs[ref]
                    try:
                        summary = ray.get(ref)
                    except ray.exceptions.RayTaskError as e:
                        cause = e.cause if getattr(e, "cause", None) is not None else e
                        on_done(spec, None, _error(cause))
                    except Exception as e:
                        on_done(spec, None, _error(e))
                    else:
                        on_done(spec, summary, None)
        finally:
            if owned:
                ray.shutdown()


def make_backend(
    backend: str | Backend, workers: int | None = None, address: str | None = None
) -> Backend:
    """A backend from its name (``"local"``, ``"ray"``) or an instance (returned as is)."""
    if isinstance(backend, Backend):
        return backend
    if backend == "local":
        if address is not None:
            raise ValueError("address: only for backend 'ray'")
        return LocalBackend(workers)
    if backend == "ray":
        return RayBackend(address=address, workers=workers)
    raise ValueError(f"backend = {backend!r}: expected 'local' or 'ray'")
