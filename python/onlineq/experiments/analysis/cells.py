"""The paper's cells and constants that more than one study reads: one home for each.

- `TABLE3_CELL` (and its `TABLE3_RUNS`): the robot of Table 3 and Fig. 7 (§5.4), also the
  robot of the findings, the continuing world and the DQN baseline.
- `FIG8_CELL`: Fig. 8's on-line MCQ-L cell (§5.3).
- `FIG6_UPDATES`, `FIG6_WINDOW`, `payoff_at_updates`, `converged_updates`: Fig. 6's measure of
  "the payoff after 1.5 million updates" and of "converged", read by Fig. 6, the findings and
  the grid studies.
- `CIRCLE_STEPS`, `circle_world`: Fig. 7's circle world (§5.4), read by Fig. 7 and the findings.

# References
Rummery & Niranjan (1994), §5.3 (Figs. 6, 8), §5.4 (Table 3, Fig. 7).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from onlineq.experiments.sweeps.registry import Runs
from onlineq.paper_data import SUCCESS_THRESHOLD
from onlineq.plots import moving_average

__all__ = [
    "CIRCLE_STEPS",
    "FIG6_UPDATES",
    "FIG6_WINDOW",
    "FIG8_CELL",
    "TABLE3_CELL",
    "TABLE3_RUNS",
    "circle_world",
    "converged_updates",
    "payoff_at_updates",
]

TABLE3_CELL: dict[str, Any] = {"mode": "online", "rule": "mcql", "eta": 2.0, "lam": 0.25}
"""The robot of Table 3 and Fig. 7 (§5.4): on-line MCQ-L, η = 2.0, λ = 0.25."""
TABLE3_RUNS = Runs(full=(TABLE3_CELL,), quick=(TABLE3_CELL,))
"""Its one cell, full and quick."""

FIG8_CELL: dict[str, Any] = {"mode": "online", "rule": "mcql", "eta": 1.0, "lam": 0.5}
"""The robots of Fig. 8 (§6.1): MCQ-L, η = 1.0, λ = 0.5 (on-line: the paper's preferred mode),
with the base γ = 0.99 and with γ = 1.0 (the latter's cell adds ``"gamma": 1.0``)."""

FIG6_UPDATES = 1.5e6
"""The update count of the contour (§5.3), at 50,000 trials per robot."""
FIG6_WINDOW = 1000
"""Trials averaged at that point, at 50,000 trials per robot."""


def payoff_at_updates(
    payoff: np.ndarray, updates: np.ndarray, threshold: float, window: int
) -> tuple[float, int, bool]:
    """Mean payoff of the `window` trials ending where cumulative updates first reach `threshold`.

    Returns (mean payoff, index of that trial, reached). If the run never reaches `threshold`,
    the window ends at the last trial and `reached` is False.
    """
    n = len(payoff)
    if n == 0:
        return math.nan, -1, False
    cum = np.cumsum(np.asarray(updates, dtype=np.int64))
    k = int(np.searchsorted(cum, threshold, side="left"))
    reached = k < n
    k = min(k, n - 1)
    lo = max(0, k + 1 - window)
    return float(np.mean(payoff[lo : k + 1])), k, reached


def converged_updates(payoff: np.ndarray, updates: np.ndarray, window: int) -> float | None:
    """Cumulative updates at which the smoothed payoff first exceeds the success threshold."""
    sm = moving_average(payoff, window)
    idx = np.flatnonzero(sm > SUCCESS_THRESHOLD)
    if len(idx) == 0:
        return None
    cum = np.cumsum(np.asarray(updates, dtype=np.int64))
    return float(cum[min(len(cum) - 1, idx[0] + window - 1)])


CIRCLE_STEPS = 500
"""Steps allowed in the circle world (its room is 2.5 times larger)."""


def circle_world(world: Any) -> Any:
    """`world` with its room 2.5 times larger and circular obstacles: Fig. 7's circle world."""
    from onlineq.config import CirclesConfig, WorldConfig

    d = world.model_dump(mode="json")
    d["room_size"] = 2.5 * world.room_size
    d["obstacles"] = CirclesConfig().model_dump(mode="json")
    return WorldConfig.model_validate(d)
