"""The lab: the paper's experiments and the studies beyond it, with the engine that runs them.

Three layers, each a package; a layer imports only the layers below it:

- `sweeps` (the engine): `SweepConfig` (`sweeps.spec`: a grid, explicit cells, or experiments
  by name, validated up front; `expand()` gives the runs, each with a stable id and a derived
  seed), the registry of experiments (`sweeps.registry`), `run_sweep` (`sweeps.runner`) on a
  backend (`LocalBackend`, `RayBackend`: `sweeps.backends`, reaped by `sweeps.reaper`) into a
  `Store` (`sweeps.store`), one run (`sweeps.job`), and the side runs (`sweeps.side_runs`).
- `analysis`: statistics (`analysis.stats`), the paper's shared cells (`analysis.cells`), the
  grid machinery (`analysis.grids`, `analysis.grid_studies`), the findings' measures
  (`analysis.paper_findings`) and `ExperimentResult` (`analysis.experiment_result`).
- the studies: `paper` (`figure_4` ... `figure_8`, `table_1` ... `table_3`, `statistics`,
  `findings`) and `beyond` (calibration, robustness, the replay protocols, modern rules, the
  continuing world, the discrete tasks, the DQN baseline). No study imports another.

This package's face registers every study in report order (the imports below: the one list of
experiments) and re-exports the engine's names. `run_experiments` analyses a store;
`reproduce` (`onlineq.reproduce`, the layer above) sweeps a selection and writes the report.
The modules' old flat names still import, with a `DeprecationWarning` (`moved.MOVED`).

Adding an experiment: one new module under `paper/` or `beyond/` with an
``@experiment(...)``-decorated ``analyse(store, out)``, plus one import line below (see
docs/experiments.md, "Adding an experiment").

# References
Rummery & Niranjan (1994), §5.3-§6, Figs. 4-8, Tables 1-3.
"""

from __future__ import annotations

import sys
from typing import Any

from .moved import MOVED, forward, install_aliases
from .sweeps.backends import LocalBackend, RayBackend

# The registry: one line per experiment, in report order (importing a module registers it).
# isort: off
from .paper.grid_figures import figure_4 as figure_4
from .paper.grid_figures import figure_5 as figure_5
from .paper.rule_tables import table_1 as table_1
from .paper.rule_tables import table_2 as table_2
from .paper.figure_6 import figure_6 as figure_6
from .paper.table_3 import table_3 as table_3
from .paper.figure_7 import figure_7 as figure_7
from .paper.figure_8 import figure_8 as figure_8
from .paper.seed_statistics import statistics as statistics
from .paper.findings import findings as findings
from .beyond.calibration import calibration as calibration
from .beyond.fresh_seeds import fresh_seeds as fresh_seeds
from .beyond.replay_targets import replay_targets as replay_targets
from .beyond.replay_updates import replay_updates as replay_updates
from .beyond.robustness import robustness as robustness
from .beyond.replay_momentum import replay_momentum as replay_momentum
from .beyond.continuing_world import continuing_world as continuing_world
from .beyond.tabular_rules import tabular_rules as tabular_rules
from .beyond.modern_rules import modern_rules as modern_rules
from .beyond.dqn_baseline import dqn_baseline as dqn_baseline
# isort: on

from .analysis.analyse import run_experiments
from .analysis.experiment_result import ExperimentResult, MissingRunsError
from .sweeps.registry import REGISTRY, Experiment, Runs, experiment, select
from .sweeps.runner import SweepReport, run_one, run_sweep
from .sweeps.selection import experiment_sweep, paper_sweep
from .sweeps.spec import RunSpec, SweepConfig, derive_seed
from .sweeps.store import (
    NotAStoreError,
    Store,
    StoreError,
    StoreMismatchError,
    StoreVersionError,
)

EXPERIMENTS: tuple[str, ...] = tuple(
    e.name for e in REGISTRY.values() if e.group == "paper" and not e.derived
)
"""The paper's experiments with runs of their own, in the paper's order (``"all"``)."""


install_aliases()


def __getattr__(name: str) -> Any:
    """The old names: a moved module (`moved.MOVED`) or a moved function (`moved.RENAMED`),
    with a `DeprecationWarning`."""
    if name in MOVED:
        return sys.modules[f"{__name__}.{name}"]
    return forward(__name__, name)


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
    "run_experiments",
    "run_one",
    "run_sweep",
    "select",
    "statistics",
    "table_1",
    "table_2",
    "table_3",
]
