"""One run of a sweep: `run_one` trains it and writes its files; `summarise` makes its summary.

`run_one(store_dir, run_spec) -> summary` is the single function every backend calls (a local
process pool or Ray tasks), so a sweep gives the same bits whichever backend runs it: a run's
result depends on nothing but its `RunSpec` (its config, seed included).

The summary of a run (``summary.json``): its ids (``run_id``, ``replicate``, ``seed``,
``cell``), its ``config``, the fields of `onlineq.summary.RunSummary` (the one definition of the
measures: ``final_window``, ``final_payoff`` over that window, ``successful``,
``final_trial_length``, the outcome counts, ``total_updates``, ``wall_time``, ``diverged_at``,
``status``), ``onlineq_version``, then ``files`` (SHA-256 of ``log.parquet`` and ``agent.npz``)
and ``attempt`` (a random id of the attempt that wrote it: lets a test prove that a resumed sweep
recomputed nothing complete).
"""

from __future__ import annotations

import os
import uuid
from collections.abc import Callable
from pathlib import Path
from typing import Any

from onlineq.config import TrainConfig
from onlineq.experiments.sweeps.spec import RunSpec
from onlineq.experiments.sweeps.store import (
    AGENT,
    LOG,
    check_run,
    log_version,
    package_version,
    run_dir,
    run_lock,
    sha256_file,
    write_log,
    write_summary,
)
from onlineq.experiments.sweeps.store.layout import (
    METRICS,
    RUNS,
    TENSORBOARD,
    check_layout,
    own_dir,
    remove_entry,
)
from onlineq.metrics import MetricsCsv, TensorBoard, chain, close_all
from onlineq.paper_data import SUCCESS_THRESHOLD
from onlineq.summary import RunLog, final_window, summarise_run

__all__ = [
    "SUCCESS_THRESHOLD",
    "TRAIN_FN",
    "TrainFn",
    "final_window",
    "run_one",
    "summarise",
]

TrainFn = Callable[[TrainConfig], Any]

TRAIN_FN: TrainFn | None = None
"""Override of `onlineq.train` (tests); None means the real one. Backends pass it to workers."""


def _train_fn(train_fn: TrainFn | None) -> TrainFn:
    if train_fn is not None:
        return train_fn
    if TRAIN_FN is not None:
        return TRAIN_FN
    import onlineq

    return onlineq.train  # type: ignore[no-any-return]


def summarise(result: RunLog, spec: RunSpec) -> dict[str, Any]:
    """The summary of a `TrainResult` (see the module docstring), without the file checksums.

    A run stopped before its last trial is never stored: `KeyboardInterrupt` if it was
    interrupted (as an interrupt outside the loop has always been), else `RuntimeError`.
    """
    if not getattr(result, "completed", True):
        how = getattr(result, "stopped_by", None)
        msg = f"{spec.run_id}: stopped ({how}) after {len(result.payoff)} trials; not stored"
        if how == "interrupt":
            raise KeyboardInterrupt(msg)
        raise RuntimeError(msg)
    return {
        "run_id": spec.run_id,
        "replicate": spec.replicate,
        "seed": spec.seed,
        "cell": spec.cell,
        "config": spec.config.model_dump(mode="json"),
        **summarise_run(result, spec.config.trials).model_dump(),
        "onlineq_version": package_version(),
    }


def run_one(
    store_dir: str | os.PathLike[str],
    run_spec: RunSpec | dict[str, Any],
    train_fn: TrainFn | None = None,
    lock_timeout: float | None = None,
) -> dict[str, Any]:
    """Trains one run and writes its log, agent and (last) summary into the store.

    Whatever an earlier, unfinished attempt left in the run's directory is removed first (never
    through a link: a run entry that is one is unlinked itself). Holds the run's lock
    (`store.run_lock`, waited for up to `lock_timeout` seconds if another process holds it)
    throughout; a run found complete under the lock (finished by a worker of a killed sweep) is
    returned as it is, not recomputed. Returns the summary. This is the function both backends
    run.
    """
    spec = run_spec if isinstance(run_spec, RunSpec) else RunSpec.model_validate(run_spec)
    fn = _train_fn(train_fn)
    with run_lock(store_dir, spec.run_id, lock_timeout):
        check_layout(Path(store_dir))
        done = check_run(store_dir, spec.run_id, spec)
        if done.state == "complete" and done.summary is not None:
            # completed meanwhile by a worker of an earlier, killed sweep: never recomputed
            return done.summary
        return _run_one(Path(store_dir), spec, fn)


def _run_one(store_dir: Path, spec: RunSpec, fn: TrainFn) -> dict[str, Any]:
    d = run_dir(store_dir, spec.run_id)
    own_dir(store_dir, RUNS, create=True)
    remove_entry(d)
    d.mkdir()
    version = log_version(store_dir)
    if fn is _real_train():
        writers = _live_writers(store_dir, d, spec.run_id, spec.config)
        every = max(1, min(1000, spec.config.trials // 100))
        try:
            result = fn(spec.config, callback=chain(writers), every=every)
        except Exception:
            close_all(writers)
            remove_entry(d / METRICS)  # a run that failed leaves no partial files behind
            raise
        close_all(writers)
    else:
        result = fn(spec.config)
    summary = summarise(result, spec)
    write_log(
        d / LOG,
        {
            "payoff": result.payoff,
            "outcome": result.outcome,
            "steps": result.steps,
            "updates": result.updates,
            "temperature": result.temperature,
        },
        run_id=spec.run_id,
        version=version,
    )
    result.agent.save(d / AGENT)  # atomic itself (`onlineq.atomic`)
    summary["files"] = {LOG: sha256_file(d / LOG), AGENT: sha256_file(d / AGENT)}
    summary["attempt"] = uuid.uuid4().hex
    write_summary(d, summary)
    remove_entry(d / METRICS)  # the live stream: the log holds the same rows now
    return summary


def _real_train() -> TrainFn:
    import onlineq

    return onlineq.train  # type: ignore[no-any-return]


def _live_writers(store_dir: Path, d: Path, run_id: str, config: Any = None) -> list[Any]:
    """The live metrics of a run being trained: ``runs/<run_id>/metrics.csv`` (removed once the
    run is committed) and, if the store has a ``tensorboard/`` directory (a sweep run with
    ``--tensorboard``), event files in ``tensorboard/<run_id>/`` (an earlier attempt's removed),
    with the run's `config` (a `TrainConfig`) as hparams and text (`TensorBoard`)."""
    writers: list[Any] = [MetricsCsv(d / METRICS)]
    tb = store_dir / TENSORBOARD
    if tb.is_dir() and not tb.is_symlink():
        remove_entry(tb / run_id)
        if config is None:
            writers.append(TensorBoard(tb / run_id))
        else:
            from onlineq.config import config_toml

            writers.append(
                TensorBoard(
                    tb / run_id,
                    config=config.model_dump(mode="json"),
                    config_text=config_toml(config),
                )
            )
    return writers
