"""Choosing and running experiments from the registry: `paper_sweep`, `experiment_sweep` (the
sweep of a selection) and `run_experiments` (their analyses on a store).

# References
Rummery & Niranjan (1994), §5.3-§6.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path

from .registry import REGISTRY, Experiment
from .result import ExperimentResult, StoreLike, open_store
from .sweep import SweepConfig

__all__ = ["analysed", "experiment_sweep", "paper_sweep", "run_experiments"]


def analysed(names: Sequence[str]) -> list[str]:
    """`names` in registry order, plus every derived experiment (`Experiment.uses`) whose used
    experiments are all among them (the statistics once Figs. 4 and 5 are there)."""
    have = set(names)
    for exp in REGISTRY.values():
        if exp.derived and set(exp.uses) <= have:
            have.add(exp.name)
    return [n for n in REGISTRY if n in have]


def experiment_sweep(
    selected: Sequence[Experiment],
    quick: bool = False,
    seeds: int = 1,
    world: str | None = None,
    name: str | None = None,
    experiment_seeds: Mapping[str, int] | None = None,
) -> SweepConfig:
    """The one sweep of the union of the runs the `selected` experiments need.

    The sweep names the experiments with runs of their own; a derived one (`Experiment.uses`) is
    named only when not all the experiments it uses are (else it is analysed from theirs anyway).
    Its name: the groups, ``-quick``, ``-<world>`` (``paper-quick`` for the quick paper).
    `experiment_seeds`: `SweepConfig.experiment_seeds`.
    """
    own = {e.name for e in selected if not e.derived}
    listed = [e.name for e in selected if not e.derived or not set(e.uses) <= own]
    if name is None:
        groups = "-".join(sorted({e.group for e in selected})) or "none"
        name = groups + ("-quick" if quick else "") + (f"-{world}" if world is not None else "")
    return SweepConfig(
        name=name,
        experiments=listed,
        quick=quick,
        seeds=seeds,
        experiment_seeds=dict(experiment_seeds or {}),
        world=world,
    )


def paper_sweep(quick: bool = False, seeds: int = 1, world: str | None = None) -> SweepConfig:
    """The sweep of every paper experiment (the union of their runs: 217 per seed, 57 quick),
    optionally on a named world preset (`onlineq.config.world_from`)."""
    return experiment_sweep(
        [e for e in REGISTRY.values() if e.group == "paper"], quick=quick, seeds=seeds, world=world
    )


def run_experiments(
    store: StoreLike,
    out: str | os.PathLike[str],
    names: Sequence[str] | None = None,
) -> list[ExperimentResult]:
    """Runs the named experiments' analyses (default: every one the store's sweep names, plus
    the derived ones their runs allow), in registry order; returns their results."""
    st = open_store(store)
    unknown = [n for n in names or () if n not in REGISTRY]
    if unknown:
        raise ValueError(
            f"unknown experiment(s) {', '.join(unknown)}; known: {', '.join(REGISTRY)}"
        )
    wanted = analysed(st.config.experiment_names) if names is None else analysed_only(names)
    Path(out).mkdir(parents=True, exist_ok=True)  # the figures are written into it directly
    return [REGISTRY[n].analyse(st, out) for n in wanted]


def analysed_only(names: Sequence[str]) -> list[str]:
    """`names` in registry order (no derived experiment added)."""
    return [n for n in REGISTRY if n in set(names)]
