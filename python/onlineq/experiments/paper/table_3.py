"""Table 3: the best on-line MCQ-L robot (η = 2, λ = 0.25) tested without learning on new rooms,
with maximum trial lengths 100, 200, 500, greedy or at T = 0.01.

The test rooms come from the run seed's ``"test-rooms"`` stream, never the training rooms; the
same rooms for all six settings.

# References
Rummery & Niranjan (1994), §5.4, Table 3.
"""

from __future__ import annotations

import os
from pathlib import Path

from onlineq import paper_data
from onlineq.experiments.analysis.cells import TABLE3_CELL, TABLE3_RUNS
from onlineq.experiments.analysis.experiment_result import (
    ExperimentResult,
    StoreLike,
    find_runs,
    fmt,
    load_agent,
    md_table,
    open_store,
    write_result,
)
from onlineq.experiments.analysis.stats import mean_over_seeds
from onlineq.experiments.sweeps.registry import experiment

__all__ = ["table_3"]

TITLE = "Table 3: the best robot tested on new rooms"
PAPER = paper_data.TABLE_3
TABLE3_STEPS = (100, 200, 500)
TABLE3_TEMPS = (0.0, 0.01)


def temperature_text(t: float) -> str:
    """A test's exploration as Table 3's "Exploration value T" column says it: "greedy" for
    T = 0 (the paper's "none": no exploration, the greedy action at every step), else T."""
    return "greedy" if t == 0 else f"{t:g}"


@experiment("table_3", TITLE, runs=TABLE3_RUNS, paper=PAPER)
def table_3(store: StoreLike, out: str | os.PathLike[str]) -> ExperimentResult:
    """Table 3: the on-line MCQ-L robot (η = 2, λ = 0.25) tested without learning on new rooms."""
    import onlineq

    st, out = open_store(store), Path(out)
    runs = find_runs(st, dict(TABLE3_CELL))
    rooms = 100 if st.config.quick else paper_data.TABLE_3_ROOMS
    robots = []
    for r in runs:
        agent = load_agent(st, r.run_id)
        rows = []
        for m in TABLE3_STEPS:
            for t in TABLE3_TEMPS:
                ev = onlineq.evaluate(
                    agent,
                    rooms=rooms,
                    max_steps=m,
                    temperature=t,
                    world=r.config.world,
                    seed=r.seed,
                )
                rows.append(
                    {
                        "max_steps": m,
                        "temperature": t,
                        "payoff": ev.mean_payoff,
                        "goal": ev.goal,
                        "crash": ev.crash,
                        "timeout": ev.timeout,
                        "rooms": rooms,
                    }
                )
        robots.append({"run_id": r.run_id, "seed": r.seed, "rows": rows})
    main = robots[0]["rows"]
    md_rows = []
    for row, p in zip(main, paper_data.TABLE_3, strict=True):
        md_rows.append(
            [
                str(row["max_steps"]),
                temperature_text(row["temperature"]),
                fmt(row["payoff"]),
                str(row["goal"]),
                str(row["crash"]),
                str(row["timeout"]),
                f"{p['payoff']:.3f} / {p['goal']} / {p['crash']} / {p['timeout']}",
            ]
        )
    ours = md_table(
        [
            "max steps",
            "T",
            "mean payoff",
            "goal",
            "crash",
            "timeout (safe)",
            "paper: payoff / goal / crash / safe",
        ],
        md_rows,
    )
    if len(robots) > 1:
        across = []
        for k, row in enumerate(main):
            est = {
                m: mean_over_seeds(
                    [rb["rows"][k][m] / (rooms if m != "payoff" else 1) for rb in robots]
                )
                for m in ("payoff", "goal", "crash", "timeout")
            }
            across.append(
                [
                    str(row["max_steps"]),
                    temperature_text(row["temperature"]),
                    est["payoff"].text(3),
                    est["goal"].text(1, 100.0),
                    est["crash"].text(1, 100.0),
                    est["timeout"].text(1, 100.0),
                ]
            )
        ours += (
            f"\n\nAcross the {len(robots)} robots (one per seed, each on its own seed's test "
            "rooms): "
            "mean [95 % bootstrap interval over seeds]:\n\n"
            + md_table(["max steps", "T", "mean payoff", "goal %", "crash %", "timeout %"], across)
        )
    by = {(r["max_steps"], r["temperature"]): r for r in main}
    goal_rate = by[(200, 0.0)]["goal"] / rooms
    t100, t200, t500 = (by[(m, 0.0)]["timeout"] for m in TABLE3_STEPS)
    explore_helps = by[(200, 0.01)]["timeout"] <= by[(200, 0.0)]["timeout"]
    holds = goal_rate >= 0.95 and t100 >= t200 >= t500 and explore_helps
    verdict = (
        f"{'Holds' if holds else 'Does not hold'} here: at 200 steps greedy the robot reaches "
        f"the goal in {goal_rate:.1%} of {rooms} rooms (paper 98.0 %); time-outs fall "
        f"{t100} → {t200} → {t500} with 100 → 200 → 500 steps (paper 23 → 15 → 15); with "
        f"T = 0.01 at 200 steps there are {by[(200, 0.01)]['timeout']} time-outs against "
        f"{by[(200, 0.0)]['timeout']} greedy (paper 2 vs 15)."
    )
    data = {"rooms": rooms, "robots": robots, "paper": paper_data.TABLE_3}
    return write_result(
        out,
        "table_3",
        ExperimentResult(
            "table_3",
            TITLE,
            f"On-line MCQ-L, η = 2.0, λ = 0.25, {runs[0].config.trials} training rooms; tested "
            f"without learning on {rooms} new rooms (its seed's test-rooms stream), max trial "
            "length 100 / 200 / 500, greedy or T = 0.01.",
            ours,
            md_table(
                ["max steps", "T", "payoff", "goal", "crash", "safe"],
                [
                    [
                        str(p["max_steps"]),
                        temperature_text(p["temperature"]),
                        f"{p['payoff']:.3f}",
                        str(p["goal"]),
                        str(p["crash"]),
                        str(p["timeout"]),
                    ]
                    for p in paper_data.TABLE_3
                ],
            ),
            verdict,
            holds,
            [],
            data,
        ),
    )
