"""Running a sweep: `run_sweep` drives a backend over the runs not yet complete in a store, then
over the side runs its experiments declare.

Every backend calls `job.run_one(store_dir, run_spec) -> summary` (a local process pool or Ray
tasks), so a sweep gives the same bits whichever backend runs it: a run's result depends on
nothing but its `RunSpec` (its config, seed included). Once every run is complete, the side runs
of the sweep's experiments (`Experiment.side`, `side_runs`) that are not complete run on the same
backend, each's result depending on its spec alone.

The summary each run writes is described in `job`.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from onlineq.experiments.sweeps import job as _run
from onlineq.experiments.sweeps.backends import Backend, make_backend
from onlineq.experiments.sweeps.job import (
    SUCCESS_THRESHOLD,
    TRAIN_FN,
    TrainFn,
    final_window,
    run_one,
    summarise,
)
from onlineq.experiments.sweeps.registry import REGISTRY, analysed
from onlineq.experiments.sweeps.side_runs import run_batches
from onlineq.experiments.sweeps.spec import RunSpec, SweepConfig
from onlineq.experiments.sweeps.store import (
    LayoutError,
    LockBusyError,
    Store,
    StoreError,
    package_version,
)
from onlineq.experiments.sweeps.store.layout import TENSORBOARD
from onlineq.metrics import tensorboard_writer_class

__all__ = [
    "SUCCESS_THRESHOLD",
    "TRAIN_FN",
    "SweepError",
    "SweepInterrupted",
    "SweepReport",
    "final_window",
    "run_one",
    "run_side_runs",
    "run_sweep",
    "summarise",
]


@dataclass
class SweepReport:
    """What one invocation of `run_sweep` did."""

    store: Path
    total: int
    skipped: list[str] = field(default_factory=list)
    """Runs already complete (not recomputed)."""
    redone: list[tuple[str, str, str]] = field(default_factory=list)
    """(run id, state, reason) of partial or corrupt runs found and redone."""
    ran: list[str] = field(default_factory=list)
    diverged: list[tuple[str, int]] = field(default_factory=list)
    failed: list[tuple[str, str]] = field(default_factory=list)
    side_failed: list[str] = field(default_factory=list)
    """``"<directory>/<key>: <error>"`` of the side runs that raised (the others are kept)."""
    wall_time: float = 0.0

    def lines(self) -> list[str]:
        """A human-readable account."""
        out = [
            f"store {self.store}: {self.total} runs, {len(self.skipped)} already complete, "
            f"{len(self.ran)} run now ({self.wall_time:.1f} s)"
        ]
        out += [f"  redone {rid}: was {state} ({why})" for rid, state, why in self.redone]
        out += [f"  diverged {rid} at trial {t}" for rid, t in self.diverged]
        out += [f"  FAILED {rid}: {err}" for rid, err in self.failed]
        out += [f"  FAILED side run {line}" for line in self.side_failed]
        return out


class SweepInterrupted(KeyboardInterrupt):
    """Ctrl-C stopped a sweep: its workers were stopped, every lock released, the runs complete
    so far are kept (a re-run resumes); `report` says how far it got."""

    def __init__(self, report: SweepReport) -> None:
        self.report = report
        done = len(report.skipped) + len(report.ran)
        super().__init__(f"interrupted; {done} of {report.total} runs complete, re-run to resume")


class SweepError(StoreError):
    """Some runs of a sweep raised; the others were completed and stored."""

    def __init__(self, report: SweepReport) -> None:
        super().__init__("\n".join(report.lines()))
        self.report = report


def run_sweep(
    config: SweepConfig,
    out: str | os.PathLike[str],
    backend: str | Any = "local",
    workers: int | None = None,
    address: str | None = None,
    progress: bool = True,
    train_fn: TrainFn | None = None,
    lock_timeout: float | None = None,
    extend: bool = False,
    tensorboard: bool = False,
) -> SweepReport:
    """Runs every run of `config` not yet complete in the store at `out`.

    `backend` is ``"local"`` (processes), ``"ray"`` or a backend object with
    ``run(store_dir, specs, train_fn, on_done, lock_timeout)``. Partial and corrupt runs are
    reported and redone; diverged runs are recorded and the sweep goes on; a run that raises is
    reported at the end (`SweepError`) after all others finished. A run whose lock another live
    process holds is waited for, with a message naming the holder; with `lock_timeout` (seconds)
    it is given up after that long and reported failed. With `extend`, a store of another
    sweep at `out` is grown to `config` if `config` only adds runs (`Store._extend`).

    With `tensorboard` each run writes TensorBoard event files into
    ``<store>/tensorboard/<run_id>/`` as it trains (``tensorboard --logdir <store>/tensorboard``;
    needs tensorboardX). Every run writes its metrics stream to ``runs/<run_id>/metrics.csv``
    while it trains (`onlineq.metrics`).

    Ctrl-C stops the workers (no run is left running, every lock is released) and raises
    `SweepInterrupted` (a `KeyboardInterrupt`) saying how many runs are complete.
    """
    t0 = time.perf_counter()
    if tensorboard:
        tensorboard_writer_class()  # installed, or an ImportError before anything is written
    for name, (asked, given) in config.seeds_raised().items():
        print(
            f"note: {asked} replicate(s) asked for {name}, fewer than its design needs (up to "
            f"{given} per cell): those cells get the design's count",
            flush=True,
        )
    store = Store.create_or_open(out, config, extend=extend)
    runner = make_backend(backend, workers=workers, address=address)
    report = SweepReport(store=store.path, total=len(store.runs))
    try:
        _sweep_locked(
            store, runner, report, train_fn, progress, lock_timeout, tensorboard, backend, workers
        )
    except KeyboardInterrupt:
        raise SweepInterrupted(report) from None
    report.wall_time = time.perf_counter() - t0
    if report.failed or report.side_failed:
        raise SweepError(report)
    return report


def run_side_runs(store: Store, backend: Backend, names: list[str] | None = None) -> list[str]:
    """Computes the incomplete side runs of the experiments `names` (default: those the store's
    sweep names, with the derived ones) on `backend`; returns the failures (`run_batches`)."""
    wanted = analysed(store.config.experiment_names if names is None else names)
    batches = [b for n in wanted if REGISTRY[n].side is not None for b in REGISTRY[n].side(store)]
    return run_batches(store, batches, backend)


def _sweep_locked(
    store: Store,
    runner: Any,
    report: SweepReport,
    train_fn: TrainFn | None,
    progress: bool,
    lock_timeout: float | None,
    tensorboard: bool,
    backend: str | Any,
    workers: int | None,
) -> None:
    """`run_sweep` on the opened store, under its lock."""
    t0 = time.perf_counter()
    with store.lock():
        if tensorboard:
            (store.path / TENSORBOARD).mkdir(exist_ok=True)
        todo: list[RunSpec] = []
        for spec, chk in zip(store.runs, store.scan(refresh=True).values(), strict=True):
            if chk.state == "complete":
                report.skipped.append(spec.run_id)
                continue
            try:
                store.clear_run(spec.run_id, lock_timeout)
            except (LayoutError, LockBusyError) as e:  # its lock is unusable, or held too long
                report.failed.append((spec.run_id, str(e)))
                continue
            if chk.state in ("partial", "corrupt"):
                report.redone.append((spec.run_id, chk.state, chk.reason))
            todo.append(spec)
        for rid, state, why in report.redone:
            print(f"redoing {rid}: {state} ({why})", flush=True)

        def on_done(spec: RunSpec, summary: dict[str, Any] | None, error: str | None) -> None:
            if error is not None:
                report.failed.append((spec.run_id, error))
                return
            assert summary is not None
            report.ran.append(spec.run_id)
            if summary["diverged_at"] is not None:
                report.diverged.append((spec.run_id, summary["diverged_at"]))

        bar = _bar(len(store.runs), len(report.skipped), progress)
        try:
            runner.run(
                store.path,
                todo,
                train_fn if train_fn is not None else _run.TRAIN_FN,
                lambda s, summ, err: (on_done(s, summ, err), bar.update(1)),
                lock_timeout=lock_timeout,
            )
        finally:
            bar.close()
        if not report.failed:  # side runs may read the store's runs (a trained agent)
            report.side_failed = run_side_runs(store, runner)
        report.wall_time = time.perf_counter() - t0
        store.record_session(
            {
                "backend": getattr(runner, "name", str(backend)),
                "workers": getattr(runner, "workers", workers),
                "cpu_count": os.cpu_count(),
                "onlineq_version": package_version(),
                "runs_total": report.total,
                "runs_skipped": len(report.skipped),
                "runs_ran": len(report.ran),
                "redone": [list(r) for r in report.redone],
                "diverged": [list(r) for r in report.diverged],
                "failed": [list(r) for r in report.failed],
                "wall_time": report.wall_time,
                "finished": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
            }
        )


def _bar(total: int, initial: int, enabled: bool) -> Any:
    from tqdm.auto import tqdm

    return tqdm(
        total=total, initial=initial, unit="run", desc="sweep", disable=not enabled, smoothing=0.1
    )
