"""Figure 4: backward replay over η × λ, for each rule: contour of the final payoff and a sample
training curve (the best cell).

Holds if MCQ-L and Q(λ) both give more successful robots than standard Q-learning.

# References
Rummery & Niranjan (1994), §5.3, Fig. 4.
"""

from __future__ import annotations

import os
from pathlib import Path

from onlineq import paper_data
from onlineq.experiments.analysis.experiment_result import ExperimentResult, StoreLike, open_store
from onlineq.experiments.analysis.grids import (
    RULES,
    counts_text,
    grid_figure,
    grid_result,
    grid_results,
    grid_runs,
    successes,
)
from onlineq.experiments.sweeps.registry import experiment

TITLE = "Figure 4: backward replay over η × λ"
PAPER = paper_data.CLAIMS["figure_4"]


@experiment("figure_4", TITLE, runs=grid_runs("replay"), paper=PAPER)
def figure_4(store: StoreLike, out: str | os.PathLike[str]) -> ExperimentResult:
    """Fig. 4: backward replay, contour of the final payoff per rule + sample training curves."""
    st, out = open_store(store), Path(out)
    data, png = grid_figure(st, out, "figure_4", "replay")
    grid = grid_results(st, "replay")
    succ = {r: successes(grid, r).successes for r in RULES}
    holds = succ["mcql"] > succ["standard"] and succ["qlambda"] > succ["standard"]
    verdict = (
        f"{'Holds' if holds else 'Does not hold'} here: with replay, successful robots are "
        f"{counts_text(grid)}; MCQ-L and Q(λ) "
        f"{'both beat' if holds else 'do not both beat'} standard Q-learning "
        f"(paper: 1, 12, 14 of 36)."
    )
    return grid_result(st, out, "figure_4", TITLE, "replay", PAPER, verdict, holds, (data, png))
