"""The η × λ grids of Figs. 4-6 and Tables 1-2: their cells, results, figures and tables.

Figures 4 and 5 (and Tables 1, 2, Fig. 6 and the statistics, which read them) are the η × λ grid
for each rule, replay and on-line. This module is the machinery they share: the cells, the runs,
the results per cell and rule, the sample run, the setting paragraph. The figures and tables are
the studies' (`paper.grid_figures`: Figs. 4-5; `paper.rule_tables`: Tables 1-2; `paper.figure_6`).

Choices where the paper is open (also in docs/experiments.md):

- Final payoff: mean over the last 10,000 trials (the last 20 % of shorter runs, `final_window`).
- Sample curves (Figs. 4-6): per rule, the cell with the highest final payoff (mean over seeds;
  the first in grid order on ties), replicate 0; smoothed over `smoothing_window(trials)` trials.
- Tables 1-2: "updates taken" and "trial length" are means over the successful robots of a rule
  (total updates of the run, and mean steps of the goal trials in the final window;
  `paper.rule_tables`).

# References
Rummery & Niranjan (1994), §5.3, Figs. 4-6, Tables 1-2.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from onlineq.experiments.analysis.experiment_result import (
    final_value,
    nanmean,
    summaries,
)
from onlineq.experiments.analysis.stats import Rate
from onlineq.experiments.sweeps.registry import Runs
from onlineq.experiments.sweeps.store import Store
from onlineq.paper_data import TABLE_ROWS

__all__ = [
    "PAPER_ETAS",
    "PAPER_LAMS",
    "QUICK_ETAS",
    "QUICK_LAMS",
    "RULES",
    "RULE_NAMES",
    "axes",
    "counts_text",
    "grid_cell",
    "grid_results",
    "grid_runs",
    "sample_log",
    "setting",
    "successes",
]

RULES: tuple[str, ...] = TABLE_ROWS
"""The paper's three update rules, in the order of Tables 1 and 2 (`paper_data.TABLE_ROWS`)."""
RULE_NAMES = {"standard": "Standard", "qlambda": "Q(λ)", "mcql": "MCQ-L"}
"""The rules' names as the paper writes them."""
PAPER_ETAS: tuple[float, ...] = (0.1, 0.5, 1.0, 2.0, 3.0, 4.0)
"""η values of the contour plots of Figs. 4-6 (§5.3)."""
PAPER_LAMS: tuple[float, ...] = (0.0, 0.25, 0.5, 0.75, 0.85, 1.0)
"""λ values of the contour plots of Figs. 4-6 (§5.3)."""
QUICK_ETAS: tuple[float, ...] = (0.5, 2.0, 4.0)
"""η values of the `quick` 3 × 3 sub-grid."""
QUICK_LAMS: tuple[float, ...] = (0.0, 0.5, 1.0)
"""λ values of the `quick` 3 × 3 sub-grid."""


def _cells(mode: str, etas: tuple[float, ...], lams: tuple[float, ...]) -> tuple[dict, ...]:
    return tuple(
        {"mode": mode, "rule": rule, "eta": eta, "lam": lam}
        for rule in RULES
        for lam in lams
        for eta in etas
    )


def grid_runs(mode: str) -> Runs:
    """The runs of one grid (``"replay"``: Fig. 4, ``"online"``: Fig. 5): every rule × λ × η."""
    return Runs(
        full=_cells(mode, PAPER_ETAS, PAPER_LAMS), quick=_cells(mode, QUICK_ETAS, QUICK_LAMS)
    )


def axes(store: Store) -> tuple[list[float], list[float]]:
    """The (η, λ) values of the store's grid: the paper's, or the quick sub-grid."""
    if store.config.quick:
        return list(QUICK_ETAS), list(QUICK_LAMS)
    return list(PAPER_ETAS), list(PAPER_LAMS)


def grid_cell(mode: str, rule: str, eta: float, lam: float) -> dict[str, Any]:
    """The cell of one grid point."""
    return {"mode": mode, "rule": rule, "eta": float(eta), "lam": float(lam)}


def grid_results(store: Store, mode: str) -> dict[str, Any]:
    """Per rule: the cells (mean final payoff over seeds, successes) and the sample cell."""
    etas, lams = axes(store)
    rules: dict[str, Any] = {}
    for rule in RULES:
        cells = []
        z = np.full((len(lams), len(etas)), np.nan)
        failed = np.zeros_like(z, dtype=bool)
        for i, lam in enumerate(lams):
            for j, eta in enumerate(etas):
                ss = summaries(store, grid_cell(mode, rule, eta, lam))
                vals = [final_value(s) for s in ss]
                z[i, j] = nanmean(vals)
                failed[i, j] = all(s["status"] == "diverged" for s in ss)
                cells.append(
                    {
                        "eta": eta,
                        "lam": lam,
                        "final_payoff": z[i, j],
                        "final_payoffs": vals,
                        "successful": sum(bool(s["successful"]) for s in ss),
                        "diverged": sum(s["status"] == "diverged" for s in ss),
                        "n": len(ss),
                        "run_ids": [s["run_id"] for s in ss],
                    }
                )
        best = max(
            range(len(cells)),
            key=lambda k: (
                cells[k]["final_payoff"] if math.isfinite(cells[k]["final_payoff"]) else -1.0,
                -k,
            ),
        )
        rules[rule] = {"cells": cells, "z": z, "failed": failed, "sample": cells[best]}
    return {"mode": mode, "etas": etas, "lams": lams, "rules": rules}


def successes(grid: dict[str, Any], rule: str) -> Rate:
    """Successful robots of a rule over the whole grid."""
    cells = grid["rules"][rule]["cells"]
    return Rate(sum(c["successful"] for c in cells), sum(c["n"] for c in cells))


def sample_log(store: Store, sample: dict[str, Any]) -> tuple[dict[str, np.ndarray], int]:
    """The log of the sample cell's first replicate and its maximum trial length."""
    rid = sample["run_ids"][0]
    cfg = store.spec(rid).config
    return store.log(rid), cfg.world.max_steps


def counts_text(grid: dict[str, Any]) -> str:
    """Successful robots per rule, as text."""
    return ", ".join(f"{RULE_NAMES[r]} {successes(grid, r).text()}" for r in RULES)


def setting(st: Store, mode: str) -> str:
    """The "Setting." paragraph of the grid experiments."""
    base = st.config.run_base()
    etas, lams = axes(st)
    return (
        f"{'Backward replay' if mode == 'replay' else 'On-line'} updates; η ∈ "
        f"{{{', '.join(f'{e:g}' for e in etas)}}} × λ ∈ {{{', '.join(f'{v:g}' for v in lams)}}}"
        f" for each rule; {base.trials} trials per robot, T {base.t_start:g} → {base.t_end:g} "
        f"over {base.t_trials} trials, γ = {base.gamma:g}, {base.world.max_steps}-step trials; "
        f"{st.config.seeds} seed(s) per cell; final payoff over the last "
        f"{min(10_000, max(1, base.trials // 5))} trials."
    )
