"""Running the analyses of registered experiments on a store: `run_experiments`, in registry
order, with the derived experiments their runs allow (`registry.analysed`).

# References
Rummery & Niranjan (1994), §5.3-§6.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

from onlineq.experiments.analysis.experiment_result import ExperimentResult, StoreLike, open_store
from onlineq.experiments.sweeps.registry import REGISTRY, analysed

__all__ = ["analysed_only", "run_experiments"]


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
