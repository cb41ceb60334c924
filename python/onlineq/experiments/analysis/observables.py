"""The calibration's task observables O1 and O2 (docs/calibration.md §1), measured per seed: one
definition for every study that reads them (the calibration study, issue 10, and its fresh-seed
check, issue 31 point 5).

- O1: the mean steps of the goal trials in the final window of the on-line runs of one seed
  (`one_seed`), pooled over the three rules at the `CALIBRATION_CELLS`;
- O2: the crash and time-out rates of the Table 3 robot (on-line MCQ-L, `TABLE3_ETA_LAM`) frozen,
  greedy, `TEST_STEPS` steps, on its seed's test rooms (`table3_robot`, with its failure anatomy);
- `TARGETS` (the paper's numbers: 53.3 steps, 0.5 % crashes, 1.5 % time-outs) and `score`.

# References
Rummery & Niranjan (1994), §5.1-5.2 (the task), Tables 1-2 (trial lengths), Table 3 (failure mix).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from onlineq import paper_data
from onlineq.experiments.analysis.experiment_result import find_runs

__all__ = [
    "ANATOMY_KINDS",
    "CALIBRATION_CELLS",
    "RULES",
    "TABLE3_ETA_LAM",
    "TARGETS",
    "TEST_STEPS",
    "Targets",
    "by_replicate",
    "mean_or_nan",
    "one_seed",
    "per_seed",
    "score",
    "table3_robot",
]

RULES = paper_data.TABLE_ROWS
CALIBRATION_CELLS: tuple[tuple[float, float], ...] = ((2.0, 0.25), (1.0, 0.5))
"""(η, λ) of the calibration runs: the Table 3 robot's cell and the Fig. 8 robots' cell."""
TABLE3_ETA_LAM = (2.0, 0.25)
TEST_STEPS = 200
ANATOMY_KINDS = ("head_on", "outside_arc", "between_rays", "wall", "early", "loop", "no_loop")
"""Failure classes of the Table 3 robot reported per candidate (`onlineq.anatomy`)."""


@dataclass(frozen=True)
class Targets:
    """The calibration targets and tolerances of docs/calibration.md §1."""

    length: float
    crash: float
    timeout: float
    tol_length: float = 0.10
    tol_crash: float = 0.010
    tol_timeout: float = 0.020


_ROW_200 = next(r for r in paper_data.TABLE_3 if r["max_steps"] == 200 and not r["temperature"])
TARGETS = Targets(
    length=float(np.mean([paper_data.TABLE_2[r]["trial_length"] for r in RULES])),
    crash=_ROW_200["crash"] / paper_data.TABLE_3_ROOMS,
    timeout=_ROW_200["timeout"] / paper_data.TABLE_3_ROOMS,
)
"""O1 = the mean of Table 2's trial lengths (53.3); O2 = Table 3's 200-step greedy row."""


def score(length: Any, crash: Any, timeout: Any, targets: Targets = TARGETS) -> Any:
    """The calibration score of docs/calibration.md §1 (element-wise on arrays)."""
    return (
        np.abs(length / targets.length - 1.0) / targets.tol_length
        + np.abs(crash - targets.crash) / targets.tol_crash
        + np.abs(timeout - targets.timeout) / targets.tol_timeout
    )


def by_replicate(st: Any, cell: dict[str, Any]) -> dict[int, Any]:
    """The store's runs of `cell` by replicate index."""
    return {r.replicate: r for r in find_runs(st, cell)}


def table3_robot(st: Any, run: Any, rooms: int) -> dict[str, float]:
    """The Table 3 robot frozen, greedy, `TEST_STEPS` steps, on its seed's test rooms: outcome
    rates and the failure anatomy (shares of the rooms)."""
    import onlineq

    a = onlineq.anatomy(
        onlineq.Agent.load(st.agent_path(run.run_id)),
        rooms=rooms,
        max_steps=TEST_STEPS,
        temperature=0.0,
        world=run.config.world,
        seed=run.seed,
    )
    c = a.counts
    return {k: c[k] / rooms for k in ("goal", "crash", "timeout", *ANATOMY_KINDS)}


def mean_or_nan(values: list[float]) -> float:
    """The mean, or NaN for no value."""
    return float(np.mean(values)) if values else math.nan


def one_seed(
    st: Any, s: int, online: list[dict[int, Any]], replay: list[dict[int, Any]]
) -> dict[str, Any]:
    """Seed `s`'s training observables: O1 (the on-line runs' final goal-trial length), the
    on-line runs' goal / crash / time-out mix over the final window, the replay runs' length."""
    ss = [st.summary(c[s].run_id) for c in online if s in c]
    lengths = [x["final_trial_length"] for x in ss if x["final_trial_length"] is not None]
    n_final = sum(x["final_window"] for x in ss)
    cols = {"goal": "goals_final", "crash": "crashes_final", "timeout": "timeouts_final"}
    rl = [
        st.summary(c[s].run_id)["final_trial_length"]
        for c in replay
        if s in c and st.summary(c[s].run_id)["final_trial_length"] is not None
    ]
    return {
        "length": mean_or_nan(lengths),
        "mix": {
            k: sum(x[col] for x in ss) / n_final if n_final else math.nan for k, col in cols.items()
        },
        "replay_length": mean_or_nan(rl),
    }


def per_seed(
    st: Any,
    online_cells: Sequence[dict[str, Any]],
    replay_cells: Sequence[dict[str, Any]],
    robot_cell: dict[str, Any],
    rooms: int,
) -> tuple[list[int], list[dict[str, Any]], list[dict[str, float]]]:
    """Per replicate of the Table 3 robot's cell: the replicates, their training observables
    (`one_seed`: O1 and the rest) and their Table 3 robots (`table3_robot`: O2 and the anatomy)."""
    online = [by_replicate(st, c) for c in online_cells]
    replay = [by_replicate(st, c) for c in replay_cells]
    robot = by_replicate(st, robot_cell)
    seeds = sorted(robot)
    train = [one_seed(st, s, online, replay) for s in seeds]
    t3 = [table3_robot(st, robot[s], rooms) for s in seeds]
    return seeds, train, t3
