"""One run of a sweep: `run_one` trains it and writes its files; `summarise` makes its summary.

`run_one(store_dir, run_spec) -> summary` is the single function every backend calls (a local
process pool or Ray tasks), so a sweep gives the same bits whichever backend runs it: a run's
result depends on nothing but its `RunSpec` (its config, seed included).

The summary of a run (``summary.json``):

- ``final_window``: the trials the final measures are taken over: the last 10,000, or the last
  20 % of the trials when a run has fewer than 50,000 (``min(10000, max(1, trials // 5))``);
- ``final_payoff``: mean payoff over that window (§5.3); ``successful``: final_payoff > 0.95;
- ``final_trial_length``: mean steps of the *goal* trials within that window (the paper's
  "average number of steps required to find the goal by the end", Tables 1-2); null if none;
- ``goals`` / ``crashes`` / ``timeouts``: counts over all trials, and ``*_final`` over the window;
- ``total_updates``, ``wall_time`` (seconds in `train`), ``diverged_at`` (trial or null),
  ``status`` (``"ok"`` or ``"diverged"``: a diverged run is complete, kept, never successful);
- ``files``: SHA-256 of ``log.parquet`` and ``agent.npz``; ``attempt``: a random id of the
  attempt that wrote it (lets a test prove that a resumed sweep recomputed nothing complete).
"""

from __future__ import annotations

import os
import uuid
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from onlineq.config import TrainConfig

from .store import (
    AGENT,
    LOG,
    check_run,
    package_version,
    run_dir,
    run_lock,
    sha256_file,
    write_log,
    write_summary,
)
from .store.layout import RUNS, check_layout, own_dir, remove_entry
from .sweep import RunSpec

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

SUCCESS_THRESHOLD = 0.95
"""A robot is successful if its mean payoff over the final window exceeds this (§5.3)."""


def final_window(trials: int) -> int:
    """Trials the final measures average over: 10,000, or 20 % of the trials below 50,000."""
    return min(10_000, max(1, trials // 5))


def _train_fn(train_fn: TrainFn | None) -> TrainFn:
    if train_fn is not None:
        return train_fn
    if TRAIN_FN is not None:
        return TRAIN_FN
    import onlineq

    return onlineq.train  # type: ignore[no-any-return]


def _mean(x: np.ndarray) -> float | None:
    return float(np.mean(x)) if len(x) else None


def summarise(result: Any, spec: RunSpec) -> dict[str, Any]:
    """The summary of a `TrainResult` (see the module docstring), without the file checksums."""
    payoff = np.asarray(result.payoff, dtype=np.float64)
    outcome = np.asarray(result.outcome, dtype=np.uint8)
    steps = np.asarray(result.steps, dtype=np.uint32)
    updates = np.asarray(result.updates, dtype=np.uint32)
    n = len(payoff)
    window = final_window(spec.config.trials)
    tail = slice(max(0, n - window), n)
    diverged_at = None if result.diverged_at is None else int(result.diverged_at)
    diverged = diverged_at is not None
    final_payoff = None if diverged else _mean(payoff[tail])
    goal_tail = steps[tail][outcome[tail] == 1]
    return {
        "run_id": spec.run_id,
        "replicate": spec.replicate,
        "seed": spec.seed,
        "cell": spec.cell,
        "config": spec.config.model_dump(mode="json"),
        "status": "diverged" if diverged else "ok",
        "trials": int(n),
        "final_window": window,
        "final_payoff": final_payoff,
        "successful": bool(final_payoff is not None and final_payoff > SUCCESS_THRESHOLD),
        "final_trial_length": _mean(goal_tail.astype(np.float64)),
        "final_steps": _mean(steps[tail].astype(np.float64)),
        "goals": int(np.sum(outcome == 1)),
        "crashes": int(np.sum(outcome == 2)),
        "timeouts": int(np.sum(outcome == 3)),
        "goals_final": int(np.sum(outcome[tail] == 1)),
        "crashes_final": int(np.sum(outcome[tail] == 2)),
        "timeouts_final": int(np.sum(outcome[tail] == 3)),
        "total_updates": int(updates.sum(dtype=np.int64)),
        "wall_time": float(result.wall_time),
        "diverged_at": diverged_at,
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
    )
    result.agent.save(d / AGENT)  # atomic itself (`onlineq.atomic`)
    summary["files"] = {LOG: sha256_file(d / LOG), AGENT: sha256_file(d / AGENT)}
    summary["attempt"] = uuid.uuid4().hex
    write_summary(d, summary)
    return summary
