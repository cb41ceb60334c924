"""Table 2: successful robots, updates taken and final trial length per rule, on-line.

Its runs are those of Fig. 5 (the same grid). Holds if the successful robots rank
MCQ-L ≥ Q(λ) ≥ standard with MCQ-L above standard.

# References
Rummery & Niranjan (1994), §5.3, Table 2.
"""

from __future__ import annotations

import os
from pathlib import Path

from onlineq import paper_data
from onlineq.experiments.analysis.experiment_result import ExperimentResult, StoreLike, open_store
from onlineq.experiments.analysis.grids import grid_runs, rule_table
from onlineq.experiments.sweeps.registry import experiment

TITLE = "Table 2: successful robots, on-line"
PAPER = paper_data.TABLE_2


@experiment("table_2", TITLE, runs=grid_runs("online"), paper=PAPER)
def table_2(store: StoreLike, out: str | os.PathLike[str]) -> ExperimentResult:
    """Table 2: successful robots, updates and trial length per rule, on-line."""
    return rule_table(open_store(store), Path(out), "table_2", TITLE, "online", PAPER)
