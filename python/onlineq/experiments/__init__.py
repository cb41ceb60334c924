"""Reproducing the paper: sweeps, a crash-safe results store, backends, figures and tables.

- `SweepConfig` (`sweep`): a grid or the paper's experiments by name, validated up front;
  `expand()` gives the runs, each with a stable id and a derived seed.
- `run_sweep` / `run_one` (`runner`): run a sweep on a backend (`LocalBackend`, `RayBackend`)
  into a `Store` (`store`), resuming where it stopped.
- `figure_4` ... `figure_8`, `table_1` ... `table_3`, `reproduce` (`paper`): the experiments.

# References
Rummery & Niranjan (1994), §5.3-§6, Figs. 4-8, Tables 1-3.
"""

from __future__ import annotations

from .backends import LocalBackend, RayBackend
from .paper import (
    ExperimentResult,
    figure_4,
    figure_5,
    figure_6,
    figure_7,
    figure_8,
    paper_sweep,
    reproduce,
    run_experiments,
    statistics,
    table_1,
    table_2,
    table_3,
)
from .runner import SweepReport, run_one, run_sweep
from .store import NotAStoreError, Store, StoreError, StoreMismatchError, StoreVersionError
from .sweep import EXPERIMENTS, RunSpec, SweepConfig, derive_seed

__all__ = [
    "EXPERIMENTS",
    "ExperimentResult",
    "LocalBackend",
    "NotAStoreError",
    "RayBackend",
    "RunSpec",
    "Store",
    "StoreError",
    "StoreMismatchError",
    "StoreVersionError",
    "SweepConfig",
    "SweepReport",
    "derive_seed",
    "figure_4",
    "figure_5",
    "figure_6",
    "figure_7",
    "figure_8",
    "paper_sweep",
    "reproduce",
    "run_experiments",
    "run_one",
    "run_sweep",
    "statistics",
    "table_1",
    "table_2",
    "table_3",
]
