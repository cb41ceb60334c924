"""Table 1: successful robots, updates taken and final trial length per rule, backward replay.

Its runs are those of Fig. 4 (the same grid). Holds if the successful robots rank
MCQ-L ≥ Q(λ) ≥ standard with MCQ-L above standard.

# References
Rummery & Niranjan (1994), §5.3, Table 1.
"""

from __future__ import annotations

import os
from pathlib import Path

from onlineq import paper_data
from onlineq.experiments.analysis.experiment_result import ExperimentResult, StoreLike, open_store
from onlineq.experiments.analysis.grids import grid_runs, rule_table
from onlineq.experiments.sweeps.registry import experiment

TITLE = "Table 1: successful robots, backward replay"
PAPER = paper_data.TABLE_1


@experiment("table_1", TITLE, runs=grid_runs("replay"), paper=PAPER)
def table_1(store: StoreLike, out: str | os.PathLike[str]) -> ExperimentResult:
    """Table 1: successful robots, updates and trial length per rule, backward replay."""
    return rule_table(open_store(store), Path(out), "table_1", TITLE, "replay", PAPER)
