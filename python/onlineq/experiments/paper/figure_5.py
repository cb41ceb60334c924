"""Figure 5: on-line updates over η × λ, as Fig. 4; compared with Fig. 4 when its runs are there.

Holds if on-line gives more successful robots than replay and MCQ-L is the most successful rule.

# References
Rummery & Niranjan (1994), §5.3, Fig. 5.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from onlineq import paper_data
from onlineq.experiments.analysis.experiment_result import (
    ExperimentResult,
    MissingRunsError,
    StoreLike,
    open_store,
)
from onlineq.experiments.analysis.grids import (
    RULE_NAMES,
    RULES,
    counts_text,
    grid_figure,
    grid_result,
    grid_results,
    grid_runs,
    successes,
)
from onlineq.experiments.sweeps.registry import experiment

TITLE = "Figure 5: on-line updates over η × λ"
PAPER = paper_data.CLAIMS["figure_5"]


@experiment("figure_5", TITLE, runs=grid_runs("online"), paper=PAPER)
def figure_5(store: StoreLike, out: str | os.PathLike[str]) -> ExperimentResult:
    """Fig. 5: the same as Fig. 4 with on-line updates; compared with Fig. 4 when available."""
    st, out = open_store(store), Path(out)
    data, png = grid_figure(st, out, "figure_5", "online")
    online = grid_results(st, "online")
    best_rule = max(RULES, key=lambda r: successes(online, r).successes)
    try:
        replay = grid_results(st, "replay")
    except MissingRunsError:
        replay = None
    if replay is None:
        holds = None
        verdict = (
            f"Cannot compare with replay (no replay runs); on-line successful robots: "
            f"{counts_text(online)}; the best rule is {RULE_NAMES[best_rule]}."
        )
    else:
        on = sum(successes(online, r).successes for r in RULES)
        re = sum(successes(replay, r).successes for r in RULES)
        n = sum(successes(online, r).n for r in RULES)
        spread_on = float(
            np.nanstd([c["final_payoff"] for r in RULES for c in online["rules"][r]["cells"]])
        )
        spread_re = float(
            np.nanstd([c["final_payoff"] for r in RULES for c in replay["rules"][r]["cells"]])
        )
        holds = on > re and successes(online, "mcql").successes == max(
            successes(online, r).successes for r in RULES
        )
        verdict = (
            f"{'Holds' if holds else 'Does not hold'} here: on-line gives {on}/{n} successful "
            f"robots against {re}/{n} with replay (spread of final payoffs over the grid "
            f"{spread_on:.3f} vs {spread_re:.3f}), and the most successful on-line rule is "
            f"{RULE_NAMES[best_rule]} (paper: 64 vs 27 of 108, MCQ-L best)."
        )
    return grid_result(st, out, "figure_5", TITLE, "online", PAPER, verdict, holds, (data, png))
