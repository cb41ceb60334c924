"""`reproduce`: a selection of the registry as one sweep into ``out/store``, then the report.

`reproduce(out, ...)` selects experiments from the registry (group ``"paper"`` by default), runs
them as one sweep into ``out/store`` and writes the report (`onlineq.report.write_report`): one
section per selected experiment, in registry order. It sits above the report, the studies and
the engine, and is what ``onlineq reproduce`` calls.
"""

from __future__ import annotations

import os
import time
from collections.abc import Mapping, Sequence
from pathlib import Path

from onlineq import interrupts
from onlineq.atomic import clean_leftovers
from onlineq.experiments import select
from onlineq.experiments.sweeps.runner import run_sweep
from onlineq.experiments.sweeps.selection import experiment_sweep
from onlineq.report import write_report

__all__ = ["default_out", "reproduce"]


def default_out(quick: bool = False, world: str | None = None, extra: Sequence[str] = ()) -> Path:
    """``out/reproduce`` (``-quick``), then ``-<world>`` when a world preset is named, then
    ``-<name>`` per group or experiment added to the default selection."""
    name = "reproduce" + ("-quick" if quick else "")
    name += f"-{world}" if world is not None else ""
    name += "".join(f"-{x}" for x in extra)
    return Path("out") / name


def reproduce(
    out: str | os.PathLike[str] | None = None,
    quick: bool = False,
    seeds: int = 1,
    experiment_seeds: Mapping[str, int] | None = None,
    backend: str = "local",
    workers: int | None = None,
    address: str | None = None,
    progress: bool = True,
    world: str | None = None,
    groups: Sequence[str] = ("paper",),
    experiments: Sequence[str] = (),
    extend: bool = False,
    tensorboard: bool = False,
) -> Path | None:
    """Runs the selected experiments as one sweep into ``out/store``, then writes the report.

    The selection is every registered experiment of `groups` plus those named in `experiments`
    (`onlineq.experiments.select`); a group with nothing registered selects nothing, and says so.
    `experiment_seeds` gives named experiments other replicates than `seeds`
    (`SweepConfig.experiment_seeds`). `world` names a world preset
    (`onlineq.config.world_from`) every run uses. `out` defaults to `default_out`. Returns the
    path of ``report.md``, or None if nothing was selected. Re-running resumes: complete runs
    are kept; with `extend`, a store of a smaller selection (fewer seeds, fewer experiments) is
    grown to this one (`run_sweep`). `tensorboard`: see `run_sweep`. Ctrl-C during the sweep
    raises `SweepInterrupted` (its message says how many runs are complete). The report phase
    stops at its next file after a Ctrl-C or SIGTERM of the command line, even one a weakref
    callback swallowed (`onlineq.interrupts.checkpoints`); the temporary files of a report
    killed before are removed first (`onlineq.atomic.clean_leftovers`).
    """
    t0 = time.perf_counter()
    chosen = select(groups, experiments)
    for group in groups:
        if not any(e.group == group for e in chosen):
            print(f"no experiment registered in group {group!r}; it selects nothing", flush=True)
    if not chosen:
        print("nothing selected; nothing to do", flush=True)
        return None
    cfg = experiment_sweep(
        chosen, quick=quick, seeds=seeds, world=world, experiment_seeds=experiment_seeds
    )
    out = Path(out) if out is not None else default_out(quick, world)
    report = run_sweep(
        cfg,
        out / "store",
        backend=backend,
        workers=workers,
        address=address,
        progress=progress,
        extend=extend,
        tensorboard=tensorboard,
    )
    for line in report.lines():
        print(line, flush=True)
    names = [e.name for e in chosen]
    clean_leftovers(out)  # a report killed while writing its figures (issue 33)
    with interrupts.checkpoints():
        return write_report(out / "store", out, wall_time=time.perf_counter() - t0, names=names)
