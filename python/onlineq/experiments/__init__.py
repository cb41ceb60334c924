"""Reproducing the paper: sweeps, a crash-safe results store, backends, and the experiments.

- `SweepConfig` (`sweep`): a grid, explicit cells, or experiments by name, validated up front;
  `expand()` gives the runs, each with a stable id and a derived seed.
- `run_sweep` (`runner`): run a sweep on a backend (`LocalBackend`, `RayBackend`) into a `Store`
  (`store`), resuming where it stopped; each run is `run.run_one`.
- The experiments, one module each (`figure_4` ... `figure_8`, `table_1` ... `table_3`,
  `statistics`), registered in `registry.REGISTRY` by the imports below: the one list of
  experiments. `run_experiments` analyses a store; `reproduce` (in `onlineq.report`, the layer
  above) sweeps a selection and writes the report.

Adding an experiment: one new module with an ``@experiment(...)``-decorated ``analyse(store,
out)``, plus one import line below (see docs/experiments.md, "Adding an experiment").

# References
Rummery & Niranjan (1994), §5.3-§6, Figs. 4-8, Tables 1-3.
"""

from __future__ import annotations

from typing import Any

from .backends import LocalBackend, RayBackend

# The registry: one line per experiment, in report order (importing a module registers it).
# isort: off
from .figure_4 import figure_4 as figure_4
from .figure_5 import figure_5 as figure_5
from .table_1 import table_1 as table_1
from .table_2 import table_2 as table_2
from .figure_6 import figure_6 as figure_6
from .table_3 import table_3 as table_3
from .figure_7 import figure_7 as figure_7
from .figure_8 import figure_8 as figure_8
from .statistics import statistics as statistics
from .findings import findings as findings
from .calibration import calibration as calibration
from .replay_targets import replay_targets as replay_targets
from .robustness import robustness as robustness
from .replay_momentum import replay_momentum as replay_momentum
from .continuing_world import continuing_world as continuing_world
from .tabular_rules import tabular_rules as tabular_rules
from .modern_rules import modern_rules as modern_rules
from .dqn_baseline import dqn_baseline as dqn_baseline
# isort: on

from .registry import REGISTRY, Experiment, Runs, experiment, select
from .result import ExperimentResult, MissingRunsError
from .runner import SweepReport, run_one, run_sweep
from .selection import experiment_sweep, paper_sweep, run_experiments
from .store import (
    NotAStoreError,
    Store,
    StoreError,
    StoreMismatchError,
    StoreVersionError,
)
from .sweep import RunSpec, SweepConfig, derive_seed

EXPERIMENTS: tuple[str, ...] = tuple(
    e.name for e in REGISTRY.values() if e.group == "paper" and not e.derived
)
"""The paper's experiments with runs of their own, in the paper's order (``"all"``)."""


def __getattr__(name: str) -> Any:
    """`reproduce`, forwarded from `onlineq.report` on first use.

    `reproduce` sweeps and then writes the report, so it lives in the report layer, above this
    package; this lazy forward keeps its historical name ``onlineq.experiments.reproduce``
    without an import of the report here (the one allowed upward edge of the import graph, see
    tests/test_import_graph.py).
    """
    if name == "reproduce":
        from onlineq.report import reproduce

        return reproduce
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = [
    "EXPERIMENTS",
    "REGISTRY",
    "Experiment",
    "ExperimentResult",
    "LocalBackend",
    "MissingRunsError",
    "NotAStoreError",
    "RayBackend",
    "RunSpec",
    "Runs",
    "Store",
    "StoreError",
    "StoreMismatchError",
    "StoreVersionError",
    "SweepConfig",
    "SweepReport",
    "derive_seed",
    "experiment",
    "experiment_sweep",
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
    "select",
    "statistics",
    "table_1",
    "table_2",
    "table_3",
]
