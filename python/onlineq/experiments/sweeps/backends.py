"""Backends: where the jobs of a sweep execute, the store's runs and the side runs alike.

A job (`Job`) is a module-level function and its arguments; a backend runs a list of them and
reports each as it ends. The store's runs are jobs of `job.run_one` (`Backend.run`), the side runs
jobs of `side_runs.compute` (`side_runs.run_batches`, which the sweep calls after the store's
runs), so both get the same pool, the same retry of a dead worker, the same reaping and the same
Ctrl-C. Backends import only `job` (one run), never
`runner` (the sweep), which imports them.

- `LocalBackend`: a `concurrent.futures.ProcessPoolExecutor` (``forkserver`` context on Linux,
  ``spawn`` elsewhere: no state is inherited by fork), one task per run, at most `workers` in
  flight. Its workers die with the sweep (they watch its pid), so a killed sweep leaves no orphan
  writing a run. A worker that dies (`BrokenProcessPool`) costs only the runs in flight: the pool
  is recreated, those are retried one at a time, the others go on.
- `RayBackend`: one ``ray.remote`` task per run. With no `address` it starts a private local Ray
  instance (``address="local"``: never a cluster named by ``$RAY_ADDRESS`` or a running
  ``ray start``) bound to 127.0.0.1, without the dashboard, with `workers` CPUs, and shuts it down
  after; a watchdog (`reaper`) kills that instance's daemons if the sweep is killed before. If Ray
  is already initialised in the process, that instance is used as it is.
  With an `address` it connects to that cluster (and disconnects after); its workers must see the
  store directory at the same path (a shared filesystem), since each task writes its own files.

- `InlineBackend`: the jobs one after the other in this process (``workers = 1`` of the side
  runs; a test's counting function sees them).

A backend calls ``on_done(job, result, error)`` once per job as jobs finish (any order), with
`error` a one-line string when the job raised (the sweep carries on with the others).
"""

from __future__ import annotations

import multiprocessing as mp
import os
import subprocess
import sys
import time
import traceback
from collections import deque
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from onlineq.experiments.sweeps.job import TrainFn, run_one
from onlineq.experiments.sweeps.reaper import TAG_ENV, tag_of
from onlineq.experiments.sweeps.spec import RunSpec

__all__ = ["Backend", "InlineBackend", "Job", "LocalBackend", "RayBackend", "make_backend"]

OnDone = Callable[[RunSpec, "dict[str, Any] | None", "str | None"], Any]


@dataclass(frozen=True, eq=False)
class Job:
    """One task of a backend: ``fn(*args)``, with `fn` a module-level function and `args`
    picklable (they cross to worker processes or Ray tasks); `label` names it in messages."""

    label: str
    fn: Callable[..., Any]
    args: tuple[Any, ...]


JobDone = Callable[[Job, Any, "str | None"], Any]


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

    import signal

    # Ctrl-C goes to the whole process group: the sweep stops its workers (`stop_workers`), so
    # a worker never sees it (no traceback, no Rust panic from a run cut mid-call)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    threading.Thread(target=watch, name="onlineq-sweep-watch", daemon=True).start()
    if not sys.platform.startswith("linux"):
        return
    import ctypes

    try:
        libc = ctypes.CDLL(None, use_errno=True)
        pr_set_pdeathsig = 1
        libc.prctl(pr_set_pdeathsig, signal.SIGKILL, 0, 0, 0)
    except (OSError, AttributeError):  # pragma: no cover - no prctl
        return
    if os.getppid() == 1:  # the parent died before prctl took effect
        os._exit(1)


class Backend:
    """Interface: ``run_jobs(jobs, on_done)``; `name` and `workers` for records. `run` runs the
    store's runs as jobs of `run_one`."""

    name = "base"
    workers: int | None = None

    def run_jobs(self, jobs: Sequence[Job], on_done: JobDone) -> None:
        """Runs every job, calling ``on_done(job, result, error)`` as each finishes."""
        raise NotImplementedError

    def run(
        self,
        store_dir: Path,
        specs: Sequence[RunSpec],
        train_fn: TrainFn | None,
        on_done: OnDone,
        lock_timeout: float | None = None,
    ) -> None:
        """Runs every spec with `run_one`, calling ``on_done(spec, summary, error)`` as each
        finishes."""
        jobs = [
            Job(
                spec.run_id,
                run_one,
                (str(store_dir), spec.model_dump(mode="json"), train_fn, lock_timeout),
            )
            for spec in specs
        ]
        spec_of = {id(j): s for j, s in zip(jobs, specs, strict=True)}
        self.run_jobs(jobs, lambda j, result, error: on_done(spec_of[id(j)], result, error))


class InlineBackend(Backend):
    """The jobs one after the other in this process: no pool, no pickling."""

    name = "inline"
    workers = 1

    def run_jobs(self, jobs: Sequence[Job], on_done: JobDone) -> None:
        """Runs each job here; one that raises is reported, and the others go on."""
        for job in jobs:
            try:
                result = job.fn(*job.args)
            except Exception as e:
                on_done(job, None, _error(e))
            else:
                on_done(job, result, None)


WORKER_DIED = "its worker process died while running it, twice (killed, or out of memory?)"
"""The error of a run whose worker died when it was retried alone (`LocalBackend`)."""


class LocalBackend(Backend):
    """Local worker processes (`workers`, default `os.cpu_count()`).

    At most `workers` runs are in flight at a time. If a worker dies (SIGKILL, the OOM killer:
    `BrokenProcessPool`), the pool is recreated: the runs that were in flight are retried, each
    alone, and the runs not yet started go on as before. A run whose worker dies again while it
    runs alone is reported failed (`WORKER_DIED`); no other run is.
    """

    name = "local"

    def __init__(self, workers: int | None = None) -> None:
        if workers is not None and workers < 1:
            raise ValueError(f"workers = {workers}: must be >= 1")
        self.workers = workers or os.cpu_count() or 1

    def _pool(self, n: int) -> ProcessPoolExecutor:
        method = "forkserver" if sys.platform.startswith("linux") else "spawn"
        return ProcessPoolExecutor(
            max_workers=n,
            mp_context=mp.get_context(method),
            initializer=_die_with_parent,
            initargs=(os.getpid(),),
        )

    def run_jobs(self, jobs: Sequence[Job], on_done: JobDone) -> None:
        """Runs the jobs in a process pool of `workers` processes (never more than jobs)."""
        todo = deque(jobs)
        suspects: deque[Job] = deque()  # in flight when a worker died: retried one by one
        n = min(self.workers or 1, len(jobs))
        while todo or suspects:
            with self._pool(n) as pool:
                flight = _Flight(pool, on_done)
                try:
                    lost, alone = flight.drain(n, todo, suspects)
                except KeyboardInterrupt:
                    stop_workers(pool)
                    raise
            if alone:  # a suspect that ran alone and killed its worker again
                on_done(lost[0], None, WORKER_DIED)
            else:
                suspects.extend(lost)


def stop_workers(pool: ProcessPoolExecutor) -> None:
    """Ends a pool's workers now (Ctrl-C): SIGTERM, which ends a worker at once wherever it is
    (no Python handler, no output), and waits for them, so every run lock they held is released
    when this returns; the runs they were writing are partial and redone by a resumed sweep."""
    import contextlib
    import signal

    handles = dict(getattr(pool, "_processes", None) or {})
    pool.shutdown(wait=False, cancel_futures=True)
    for pid in handles:
        with contextlib.suppress(ProcessLookupError):
            os.kill(pid, signal.SIGTERM)
    for proc in handles.values():
        proc.join(timeout=30)


class _Flight:
    """The jobs in flight in one process pool of `LocalBackend`."""

    def __init__(self, pool: ProcessPoolExecutor, on_done: JobDone) -> None:
        self.pool = pool
        self.on_done = on_done
        self.futures: dict[Future[Any], Job] = {}

    def submit(self, job: Job) -> bool:
        """Submits one job; False if the pool is already broken."""
        try:
            fut = self.pool.submit(job.fn, *job.args)
        except BrokenProcessPool:
            return False
        self.futures[fut] = job
        return True

    def collect(self, done: set[Future[Any]]) -> list[Job]:
        """Reports the finished futures; returns the jobs lost with a broken pool."""
        lost = []
        for fut in done:
            spec = self.futures.pop(fut)
            exc = fut.exception()
            if isinstance(exc, BrokenProcessPool):
                lost.append(spec)
            elif exc is not None:
                self.on_done(spec, None, _error(exc))
            else:
                self.on_done(spec, fut.result(), None)
        return lost

    def drain(self, n: int, todo: deque[Job], suspects: deque[Job]) -> tuple[list[Job], bool]:
        """Runs `todo` (`n` at a time) and `suspects` (alone) until both are done or the pool
        breaks. Returns the runs in flight at the break, and whether that was a suspect alone."""
        alone = False
        try:
            while True:
                if not self.futures:
                    alone = bool(suspects)
                    queue = suspects if alone else todo
                    if queue and not self.submit(queue[0]):
                        return [], False
                    if queue:
                        queue.popleft()
                while not alone and todo and len(self.futures) < n:
                    if not self.submit(todo[0]):
                        break
                    todo.popleft()
                if not self.futures:
                    return [], False
                done, _ = wait(self.futures, return_when=FIRST_COMPLETED)
                lost = self.collect(done)
                if lost:  # a worker died: every other future in flight ends with it
                    rest, _ = wait(self.futures)
                    return lost + self.collect(rest), alone
        except BaseException:
            for fut in self.futures:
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

    def run_jobs(self, jobs: Sequence[Job], on_done: JobDone) -> None:
        """Submits one task per job and reports them as they finish."""
        if not jobs:
            return
        import ray

        # a private local instance is reaped if the sweep is killed (`reaper`)
        reaper = start_reaper() if self.address is None and not ray.is_initialized() else None
        owned = False
        try:
            with reaper_tag(reaper is not None):
                owned = self._init()
            tasks: dict[Callable[..., Any], Any] = {}
            refs = {}
            for job in jobs:
                if job.fn not in tasks:
                    tasks[job.fn] = ray.remote(num_cpus=1, max_retries=0)(job.fn)
                refs[tasks[job.fn].remote(*job.args)] = job
            pending = list(refs)
            while pending:
                done, pending = ray.wait(pending, num_returns=1)
                for ref in done:
                    job = refs[ref]
                    try:
                        result = ray.get(ref)
                    except ray.exceptions.RayTaskError as e:
                        cause = e.cause if getattr(e, "cause", None) is not None else e
                        on_done(job, None, _error(cause))
                    except Exception as e:
                        on_done(job, None, _error(e))
                    else:
                        on_done(job, result, None)
        finally:
            if owned:
                ray.shutdown()
            if reaper is not None:
                reaper.terminate()
                reaper.wait()


@contextmanager
def reaper_tag(on: bool) -> Iterator[None]:
    """While it holds (and `on`), processes started from here carry this process's reaper tag in
    their environment (`reaper.TAG_ENV`): a private Ray's daemons, and through them its agents
    and workers, so that the reaper finds them even when orphaned. The environment is restored
    after."""
    value = tag_of(os.getpid()) if on else None
    if value is None:
        yield
        return
    before = os.environ.get(TAG_ENV)
    os.environ[TAG_ENV] = value
    try:
        yield
    finally:
        if before is None:
            os.environ.pop(TAG_ENV, None)
        else:
            os.environ[TAG_ENV] = before


def start_reaper() -> subprocess.Popen[bytes] | None:
    """Starts `reaper` on this process (Linux); returns once it has noted the children that
    exist already, so everything started after (a local Ray) is reaped if this process dies."""
    if not sys.platform.startswith("linux"):
        return None
    script = Path(__file__).with_name("reaper.py")
    proc = subprocess.Popen(
        [sys.executable, "-I", str(script), str(os.getpid())],
        stdin=subprocess.DEVNULL,
        stdout=subprocess.PIPE,
        start_new_session=True,
    )
    assert proc.stdout is not None
    proc.stdout.readline()  # "ready"
    proc.stdout.close()
    return proc


def make_backend(
    backend: str | Backend, workers: int | None = None, address: str | None = None
) -> Backend:
    """A backend from its name (``"local"``, ``"ray"``, ``"inline"``) or an instance (returned as
    is)."""
    if isinstance(backend, Backend):
        return backend
    if backend == "inline":
        if address is not None:
            raise ValueError("address: only for backend 'ray'")
        return InlineBackend()
    if backend == "local":
        if address is not None:
            raise ValueError("address: only for backend 'ray'")
        return LocalBackend(workers)
    if backend == "ray":
        return RayBackend(address=address, workers=workers)
    raise ValueError(f"backend = {backend!r}: expected 'local' or 'ray'")
