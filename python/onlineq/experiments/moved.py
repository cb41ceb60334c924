"""The modules that moved when `onlineq.experiments` was split by layer, and their old names.

Until onlineq 1.2 each old module name still imports (``import onlineq.experiments.stats``,
``from onlineq.experiments.sweep import SweepConfig``): it is a thin alias of the new module
whose first use of a name warns with a `DeprecationWarning` naming the new home. `MOVED` is
the one table of the moves; docs/experiments.md ("Layout") prints it.

An alias is a module object of its own that forwards every attribute to the new module (the
objects are the same: ``onlineq.experiments.stats.Estimate is
onlineq.experiments.analysis.stats.Estimate``), installed in `sys.modules` when the package is
imported, so an old-style import never loads a second copy of a module. The new module itself
is imported on first use, by name (`importlib`), so this module imports nothing of the lab.
"""

from __future__ import annotations

import importlib
import sys
import types
import warnings
from typing import Any

__all__ = ["MOVED", "RENAMED", "forward", "install_aliases"]

_PKG = "onlineq.experiments"

MOVED: dict[str, str | tuple[str, ...]] = {
    # the sweep engine
    "sweep": "sweeps.spec",
    "registry": "sweeps.registry",
    "run": "sweeps.job",
    "runner": "sweeps.runner",
    "backends": "sweeps.backends",
    "reaper": "sweeps.reaper",
    "side": "sweeps.side_runs",
    "selection": ("sweeps.selection", "analysis.analyse", "sweeps.registry"),
    "store": "sweeps.store",
    "store.errors": "sweeps.store.errors",
    "store.layout": "sweeps.store.layout",
    "store.locks": "sweeps.store.locks",
    "store.runfiles": "sweeps.store.runfiles",
    # statistics and shared analysis
    "stats": ("analysis.stats", "analysis.verdicts"),
    "grids": "analysis.grids",
    "grid_variants": "analysis.grid_studies",
    "result": "analysis.experiment_result",
    # the paper's experiments
    "figure_4": "paper.grid_figures",
    "figure_5": "paper.grid_figures",
    "figure_6": "paper.figure_6",
    "figure_7": "paper.figure_7",
    "figure_8": "paper.figure_8",
    "table_1": "paper.rule_tables",
    "table_2": "paper.rule_tables",
    "table_3": "paper.table_3",
    "statistics": "paper.seed_statistics",
    "findings": "paper.findings",
    # beyond the paper
    "calibration": "beyond.calibration",
    "replay_targets": "beyond.replay_targets",
    "robustness": "beyond.robustness",
    "replay_momentum": "beyond.replay_momentum",
    "continuing_world": "beyond.continuing_world",
    "tabular_rules": "beyond.tabular_rules",
    "modern_rules": "beyond.modern_rules",
    "dqn_baseline": "beyond.dqn_baseline",
}
"""Old module name (under `onlineq.experiments`) -> its new name (under the same package), or
the new names of the modules its contents went to, searched in order."""


RENAMED: dict[str, str] = {
    "onlineq.experiments.reproduce": "onlineq.reproduce.reproduce",
    "onlineq.report.reproduce": "onlineq.reproduce.reproduce",
    "onlineq.report.default_out": "onlineq.reproduce.default_out",
}
"""Old dotted name of a function -> its new one: the functions that moved up a layer (their old
modules hand them out through `forward`, by name, never importing the layer above)."""


def forward(module: str, name: str) -> Any:
    """``module.name`` from its new home (`RENAMED`), with a `DeprecationWarning`; the
    `AttributeError` of a module `__getattr__` for any other name."""
    new = RENAMED.get(f"{module}.{name}")
    if new is None:
        raise AttributeError(f"module {module!r} has no attribute {name!r}")
    home, _, attr = new.rpartition(".")
    warnings.warn(
        f"{module}.{name} moved to {new} (the old name goes in onlineq 1.2)",
        DeprecationWarning,
        stacklevel=3,
    )
    return getattr(importlib.import_module(home), attr)


class _Alias(types.ModuleType):
    """The old name of a moved module: forwards each attribute, warning once per name."""

    def __init__(self, old: str, new: tuple[str, ...]) -> None:
        super().__init__(old, f"Deprecated alias of {', '.join(new)}.")
        self._targets = new
        self._warned: set[str] = set()

    def _home(self, name: str) -> Any:
        for target in self._targets:
            module = importlib.import_module(target)
            if hasattr(module, name):
                return module
        raise AttributeError(f"module {self.__name__!r} has no attribute {name!r}")

    def __getattr__(self, name: str) -> Any:
        if name.startswith("__") and name.endswith("__"):
            raise AttributeError(name)
        home = self._home(name)
        if name not in self._warned:
            self._warned.add(name)
            warnings.warn(
                f"{self.__name__} moved to {home.__name__}: import {name} from there "
                "(the old name goes in onlineq 1.2)",
                DeprecationWarning,
                stacklevel=2,
            )
        return getattr(home, name)

    def __dir__(self) -> list[str]:
        return sorted({n for t in self._targets for n in dir(importlib.import_module(t))})


def install_aliases() -> None:
    """Put an alias module in `sys.modules` for every old name that is not loaded yet."""
    for old, new in MOVED.items():
        targets = tuple(f"{_PKG}.{t}" for t in ((new,) if isinstance(new, str) else new))
        sys.modules.setdefault(f"{_PKG}.{old}", _Alias(f"{_PKG}.{old}", targets))
