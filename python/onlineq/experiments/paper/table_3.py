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
from typing import Any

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
from onlineq.experiments.sweeps.spec import RunSpec
from onlineq.experiments.sweeps.store import Store

__all__ = ["table_3"]

TITLE = "Table 3: the best robot tested on new rooms"
PAPER = paper_data.TABLE_3
TABLE3_STEPS = (100, 200, 500)
TABLE3_TEMPS = (0.0, 0.01)


def temperature_text(t: float) -> str:
    """A test's exploration as Table 3's "Exploration value T" column says it: "greedy" for
    T = 0 (the paper's "none": no exploration, the greedy action at every step), else T."""
    return "greedy" if t == 0 else f"{t:g}"


def _tests(st: Store, run: RunSpec, rooms: int) -> dict[str, Any]:
    """One robot's six tests on `rooms` new rooms of its seed, frozen (`onlineq.evaluate`)."""
    import onlineq

    agent = load_agent(st, run.run_id)
    rows = []
    for m in TABLE3_STEPS:
        for t in TABLE3_TEMPS:
            ev = onlineq.evaluate(
                agent,
                rooms=rooms,
                max_steps=m,
                temperature=t,
                world=run.config.world,
                seed=run.seed,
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
    return {"run_id": run.run_id, "seed": run.seed, "rows": rows}


def measure(st: Store) -> dict[str, Any]:
    """Every Table 3 robot's tests (one robot per seed)."""
    runs = find_runs(st, dict(TABLE3_CELL))
    rooms = 100 if st.config.quick else paper_data.TABLE_3_ROOMS
    robots = [_tests(st, r, rooms) for r in runs]
    return {"rooms": rooms, "trials": runs[0].config.trials, "robots": robots}


def _first_robot_table(main: list[dict[str, Any]]) -> str:
    rows = [
        [
            str(row["max_steps"]),
            temperature_text(row["temperature"]),
            fmt(row["payoff"]),
            str(row["goal"]),
            str(row["crash"]),
            str(row["timeout"]),
            f"{p['payoff']:.3f} / {p['goal']} / {p['crash']} / {p['timeout']}",
        ]
        for row, p in zip(main, paper_data.TABLE_3, strict=True)
    ]
    header = ["max steps", "T", "mean payoff", "goal", "crash", "timeout (safe)"]
    return md_table([*header, "paper: payoff / goal / crash / safe"], rows)


def _across_table(robots: list[dict[str, Any]], rooms: int) -> str:
    across = []
    for k, row in enumerate(robots[0]["rows"]):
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
    return (
        f"\n\nAcross the {len(robots)} robots (one per seed, each on its own seed's test "
        "rooms): "
        "mean [95 % interval over seeds, Student t]:\n\n"
        + md_table(["max steps", "T", "mean payoff", "goal %", "crash %", "timeout %"], across)
    )


def tables(m: dict[str, Any]) -> str:
    """The first robot beside the paper; the mean over robots when there are several."""
    ours = _first_robot_table(m["robots"][0]["rows"])
    if len(m["robots"]) > 1:
        ours += _across_table(m["robots"], m["rooms"])
    return ours


def judge(m: dict[str, Any]) -> tuple[str, bool]:
    """§5.4's claims on the first robot: goals, time-outs falling with steps, T = 0.01 helping."""
    rooms = m["rooms"]
    by = {(r["max_steps"], r["temperature"]): r for r in m["robots"][0]["rows"]}
    goal_rate = by[(200, 0.0)]["goal"] / rooms
    t100, t200, t500 = (by[(s, 0.0)]["timeout"] for s in TABLE3_STEPS)
    explore_helps = by[(200, 0.01)]["timeout"] <= by[(200, 0.0)]["timeout"]
    holds = goal_rate >= 0.95 and t100 >= t200 >= t500 and explore_helps
    verdict = (
        f"{'Holds' if holds else 'Does not hold'} here: at 200 steps greedy the robot reaches "
        f"the goal in {goal_rate:.1%} of {rooms} rooms (paper 98.0 %); time-outs fall "
        f"{t100} → {t200} → {t500} with 100 → 200 → 500 steps (paper 23 → 15 → 15); with "
        f"T = 0.01 at 200 steps there are {by[(200, 0.01)]['timeout']} time-outs against "
        f"{by[(200, 0.0)]['timeout']} greedy (paper 2 vs 15)."
    )
    return verdict, holds


def paper_table() -> str:
    """Table 3 as the paper prints it."""
    return md_table(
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
    )


@experiment("table_3", TITLE, runs=TABLE3_RUNS, paper=PAPER)
def table_3(store: StoreLike, out: str | os.PathLike[str]) -> ExperimentResult:
    """Table 3: the on-line MCQ-L robot (η = 2, λ = 0.25) tested without learning on new rooms."""
    st, out = open_store(store), Path(out)
    m = measure(st)
    verdict, holds = judge(m)
    setting = (
        f"On-line MCQ-L, η = 2.0, λ = 0.25, {m['trials']} training rooms; tested without "
        f"learning on {m['rooms']} new rooms (its seed's test-rooms stream), max trial length "
        "100 / 200 / 500, greedy or T = 0.01."
    )
    data = {"rooms": m["rooms"], "robots": m["robots"], "paper": paper_data.TABLE_3}
    return write_result(
        out,
        "table_3",
        ExperimentResult(
            "table_3", TITLE, setting, tables(m), paper_table(), verdict, holds, [], data
        ),
    )
