"""The paper's own results as data: Tables 1-3 as printed, and what Figs. 4-8 show.

Rummery & Niranjan (1994), *On-line Q-learning using connectionist systems*, §5.3-§6. The report
(`onlineq.report`) sets our results beside these. Numbers are copied from the tables exactly;
the figures are only given as plots in the paper, so their findings are kept as the sentences the
text states, with the numbers the text gives.
"""

from __future__ import annotations

from typing import Any

__all__ = [
    "CLAIMS",
    "FIGURE_6",
    "SUCCESS_THRESHOLD",
    "TABLE_1",
    "TABLE_2",
    "TABLE_3",
    "TABLE_3_ROOMS",
    "TABLE_ROWS",
]

SUCCESS_THRESHOLD = 0.95
"""A "successful robot" averages more than this payoff over its last 10,000 trials (§5.3): the one
definition, used by the run summaries (`onlineq.summary`), the experiments and the contour
figures' marked level (`onlineq.plots.contour`)."""

TABLE_ROWS = ("standard", "qlambda", "mcql")
"""Row order of Tables 1 and 2 (Standard, Q(λ), MCQ-L)."""

TABLE_1: dict[str, dict[str, float]] = {
    "standard": {"successful": 1, "updates_millions": 6.0, "trial_length": 75.1},
    "qlambda": {"successful": 12, "updates_millions": 3.8, "trial_length": 51.6},
    "mcql": {"successful": 14, "updates_millions": 3.0, "trial_length": 53.3},
}
"""Table 1: backward replay; successful robots from 36 (η, λ) combinations, updates taken
(millions), trial length (steps)."""

TABLE_2: dict[str, dict[str, float]] = {
    "standard": {"successful": 18, "updates_millions": 5.1, "trial_length": 57.8},
    "qlambda": {"successful": 22, "updates_millions": 4.0, "trial_length": 52.6},
    "mcql": {"successful": 24, "updates_millions": 2.4, "trial_length": 49.6},
}
"""Table 2: on-line updates; same columns as Table 1."""

TABLE_3: list[dict[str, Any]] = [
    {"max_steps": 100, "temperature": 0.0, "payoff": 0.984, "goal": 962, "crash": 5, "timeout": 23},
    {
        "max_steps": 100,
        "temperature": 0.01,
        "payoff": 0.981,
        "goal": 960,
        "crash": 9,
        "timeout": 21,
    },
    {"max_steps": 200, "temperature": 0.0, "payoff": 0.991, "goal": 980, "crash": 5, "timeout": 15},
    {"max_steps": 200, "temperature": 0.01, "payoff": 0.993, "goal": 989, "crash": 9, "timeout": 2},
    {"max_steps": 500, "temperature": 0.0, "payoff": 0.991, "goal": 980, "crash": 5, "timeout": 15},
    {"max_steps": 500, "temperature": 0.01, "payoff": 0.993, "goal": 990, "crash": 9, "timeout": 1},
]
"""Table 3: the on-line MCQ-L robot (η = 2.0, λ = 0.25, 50,000 training rooms) tested on 1,000
new rooms; temperature 0.0 is "none". As printed: the two 100-step rows sum to 990, not 1,000
(the other rows sum to 1,000)."""

TABLE_3_ROOMS = 1000
"""Test rooms of Table 3."""

CLAIMS: dict[str, list[str]] = {
    "figure_4": [
        "With backward replay the final payoff is very sensitive to η and λ.",
        "Standard Q-learning produces only one truly successful robot (of 36).",
        "MCQ-L and Q(λ) perform far better than standard Q-learning.",
    ],
    "figure_5": [
        "On-line updating shows far less sensitivity to η and λ than backward replay.",
        "The number and quality of successful robots is greatly increased on-line.",
        "The best results are for MCQ-L robots trained on-line.",
    ],
    "table_1": [
        "Replay: successful robots standard 1, Q(λ) 12, MCQ-L 14 (of 36).",
    ],
    "table_2": [
        "On-line: successful robots standard 18, Q(λ) 22, MCQ-L 24 (of 36); MCQ-L needs the "
        "fewest updates (2.4 M) and the shortest trials (49.6 steps).",
    ],
    "figure_6": [
        "MCQ-L robots converge in well under 1 million updates, Q(λ) in over 2 million, "
        "standard Q-learning in 4 million.",
        "After 1.5 million updates no standard robot, and only 3 (η, λ) combinations for Q(λ), "
        "average a payoff above 0.95.",
    ],
    "table_3": [
        "With 100 steps the robot fails about 2 % of the time through time-outs; 1.5 % with "
        "200 steps, with no real improvement from 500.",
        "A little exploration (T = 0.01) helps even when fully trained (fewer time-outs).",
    ],
    "figure_7": [
        "The trained robot reaches the goal in a typical training room and, without further "
        "training, in a novel circle world 2.5 times larger.",
    ],
    "figure_8": [
        "The undiscounted robot (γ = 1) does considerably worse, especially in the number of "
        "steps per trial, than with γ = 0.99.",
    ],
    "statistics": [
        "On-line is more robust than replay (§6.2).",
        "MCQ-L and Q(λ) beat standard Q-learning (§6.3). The paper states these from one robot "
        "per cell, without intervals.",
    ],
}
"""The findings the paper's text states, per experiment."""

FIGURE_6 = {
    "updates": 1.5e6,
    "successful_after_1_5M": {"standard": 0, "qlambda": 3},
    "converged_updates": {
        "mcql": (None, 1.0e6),
        "qlambda": (2.0e6, None),
        "standard": (4.0e6, None),
    },
}
"""Fig. 6 in numbers: cells averaging > 0.95 after 1.5 M updates (MCQ-L's are the contour; the
others "virtually blank"), and the updates to converge as (more than, less than) bounds."""
