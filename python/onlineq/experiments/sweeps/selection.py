"""The sweep of a selection of the registry: `experiment_sweep` (the union of the runs the
selected experiments need) and `paper_sweep` (every paper experiment's). Their analyses on a
store are `analysis.analyse.run_experiments`.

# References
Rummery & Niranjan (1994), §5.3-§6.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from onlineq.experiments.sweeps.registry import REGISTRY, Experiment
from onlineq.experiments.sweeps.spec import SweepConfig

__all__ = ["experiment_sweep", "paper_sweep"]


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
