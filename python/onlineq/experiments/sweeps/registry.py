"""The registry: the one list of experiments. `reproduce`, `sweep --experiment`, the CLI's help,
`--quick` and the report all read it.

An experiment is one module under `onlineq.experiments` that declares itself with `@experiment`:
its name, title, group, the runs it needs (`Runs`, full and quick) or the experiments whose runs
it reads (`uses`), the paper's numbers it compares with, and its ``analyse(store, out)``: the
decorated function, which writes the experiment's files and returns its `ExperimentResult`.
Importing the module registers it; ``experiments/__init__.py`` imports every module, one line
each, in report order. See docs/experiments.md, "Adding an experiment".

This module imports nothing of onlineq (it sits below the sweep, which validates experiment
names against it) and never matplotlib.

# References
Rummery & Niranjan (1994), §5.3-§6 (the paper's experiments: group ``"paper"``).
"""

from __future__ import annotations

import json
import re
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

__all__ = [
    "GROUPS",
    "REGISTRY",
    "Experiment",
    "Runs",
    "analysed",
    "experiment",
    "names",
    "select",
]

GROUPS: tuple[str, ...] = ("paper", "calibration", "beyond", "baselines")
"""Groups with a meaning today (`reproduce` runs ``"paper"``; ``--beyond`` and ``--baselines``
add theirs). Any other lowercase name is accepted too: a new group needs no edit here."""

_NAME = re.compile(r"^[a-z][a-z0-9_]*$")

Cell = dict[str, Any]
"""`TrainConfig` field overrides of one run (dotted ``world.<field>`` keys allowed)."""


@dataclass(frozen=True)
class Runs:
    """The runs an experiment needs: explicit cells for the full and the quick run.

    - `full`, `quick`: the cells (before replicates), in order. A cell is a dict of
      `TrainConfig` field overrides, e.g. ``{"mode": "online", "rule": "mcql", "eta": 2.0,
      "lam": 0.25, "world.robot_radius": 0.05}``.
    - `seeds`: the least number of replicates per cell (a sweep with more `seeds` gives more).
    - `base`: overrides applied to every cell of this experiment on top of the sweep's base
      (they become part of the cell, so of its run id and derived seed).
    - `more_seeds`: full cells that need more replicates than `seeds`, as (cell, seeds) pairs
      (e.g. the finalists of a study); each cell must be one of `full`'s.
    """

    full: tuple[Cell, ...]
    quick: tuple[Cell, ...]
    seeds: int = 1
    base: Cell = field(default_factory=dict)
    more_seeds: tuple[tuple[Cell, int], ...] = ()

    def __post_init__(self) -> None:
        if self.seeds < 1:
            raise ValueError(f"Runs.seeds = {self.seeds}: must be >= 1")
        for cell, n in self.more_seeds:
            if cell not in self.full:
                raise ValueError(f"Runs.more_seeds: {cell} is not one of the full cells")
            if n < self.seeds:
                raise ValueError(f"Runs.more_seeds: {n} seeds for {cell}: must be >= seeds")

    def cells(self, quick: bool) -> list[Cell]:
        """The cells of the full or the quick run, each with `base` merged in first."""
        return [{**self.base, **c} for c in (self.quick if quick else self.full)]

    def cell_seeds(self, quick: bool) -> list[tuple[Cell, int]]:
        """(cell, least replicates) of the full or the quick run, `base` merged in."""
        if quick:
            return [(c, self.seeds) for c in self.cells(True)]
        more = {json.dumps(c, sort_keys=True): n for c, n in self.more_seeds}
        return [
            ({**self.base, **c}, more.get(json.dumps(c, sort_keys=True), self.seeds))
            for c in self.full
        ]


@dataclass(frozen=True)
class Experiment:
    """One registered experiment (see the module docstring)."""

    name: str
    title: str
    group: str
    analyse: Callable[..., Any]
    """``analyse(store, out) -> ExperimentResult``: writes the files, returns the verdict."""
    runs: Runs | None = None
    uses: tuple[str, ...] = ()
    """Experiments whose runs this one reads instead of declaring its own (e.g. Table 1 reads
    Fig. 4's). An experiment with `uses` and no `runs` is analysed whenever all of them are."""
    paper: Any = None
    """The paper's numbers or claims it compares with (from `onlineq.paper_data`)."""
    side: Callable[[Any], Sequence[Any]] | None = None
    """``side(store) -> [SideBatch, ...]``: the side runs it needs beyond the store's runs
    (`sweeps.side_runs`), declared from the store once its runs are complete; the sweep computes
    them on its backend, `analyse` only reads them."""

    def cells(self, quick: bool) -> list[Cell]:
        """The cells this experiment needs: its own, or those of the experiments it uses."""
        if self.runs is not None:
            return self.runs.cells(quick)
        out: list[Cell] = []
        for name in self.uses:
            for cell in REGISTRY[name].cells(quick):
                if cell not in out:
                    out.append(cell)
        return out

    def cell_seeds(self, quick: bool) -> list[tuple[Cell, int]]:
        """(cell, least replicates) of every cell it needs, its own or its uses' (the largest)."""
        if self.runs is not None:
            return self.runs.cell_seeds(quick)
        out: dict[str, tuple[Cell, int]] = {}
        for name in self.uses:
            for cell, n in REGISTRY[name].cell_seeds(quick):
                key = json.dumps(cell, sort_keys=True)
                out[key] = (cell, max(n, out.get(key, (cell, 0))[1]))
        return list(out.values())

    @property
    def derived(self) -> bool:
        """True if it reads other experiments' runs only (no `runs` of its own)."""
        return self.runs is None


REGISTRY: dict[str, Experiment] = {}
"""Every registered experiment by name, in registration (= report) order."""


def experiment(
    name: str,
    title: str,
    group: str = "paper",
    runs: Runs | None = None,
    uses: Sequence[str] = (),
    paper: Any = None,
    side: Callable[[Any], Sequence[Any]] | None = None,
) -> Callable[[Callable[..., Any]], Callable[..., Any]]:
    """Decorator: registers ``analyse(store, out)`` as the experiment `name` and returns it
    (`side`: `Experiment.side`)."""
    if not _NAME.match(name) or name == "all":
        raise ValueError(f"experiment name {name!r}: lowercase letters, digits, _ (not 'all')")
    if not _NAME.match(group):
        raise ValueError(f"experiment {name}: group {group!r}: lowercase letters, digits, _")
    if (runs is None) == (not uses):
        raise ValueError(f"experiment {name}: give exactly one of runs and uses")
    for used in uses:
        if used not in REGISTRY:
            raise ValueError(f"experiment {name}: uses {used!r}, which is not registered (yet)")

    def register(fn: Callable[..., Any]) -> Callable[..., Any]:
        if name in REGISTRY and REGISTRY[name].analyse is not fn:
            raise ValueError(f"experiment {name!r} is registered twice")
        REGISTRY[name] = Experiment(name, title, group, fn, runs, tuple(uses), paper, side)
        return fn

    return register


def analysed(names: Sequence[str]) -> list[str]:
    """`names` in registry order, plus every derived experiment (`Experiment.uses`) whose used
    experiments are all among them (the statistics once Figs. 4 and 5 are there)."""
    have = set(names)
    for exp in REGISTRY.values():
        if exp.derived and set(exp.uses) <= have:
            have.add(exp.name)
    return [n for n in REGISTRY if n in have]


def names(group: str | None = None) -> list[str]:
    """Registered names (of one group), in registry order."""
    return [n for n, e in REGISTRY.items() if group is None or e.group == group]


def select(groups: Iterable[str] = ("paper",), experiments: Iterable[str] = ()) -> list[Experiment]:
    """The experiments of `groups` plus those named in `experiments`, in registry order.

    A group with nothing registered selects nothing; an unknown experiment name is an error.
    """
    wanted_groups = set(groups)
    wanted = list(experiments)
    unknown = [n for n in wanted if n not in REGISTRY]
    if unknown:
        raise ValueError(
            f"unknown experiment(s) {', '.join(unknown)}; known: {', '.join(REGISTRY)}"
        )
    return [e for e in REGISTRY.values() if e.group in wanted_groups or e.name in wanted]
