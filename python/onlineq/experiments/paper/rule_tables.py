"""Tables 1 and 2: successful robots, updates taken and final trial length per rule, backward
replay (Table 1, the runs of Fig. 4) and on-line (Table 2, the runs of Fig. 5). One
implementation, two experiments.

Each holds if the successful robots rank MCQ-L ≥ Q(λ) ≥ standard with MCQ-L above standard.
"Updates taken" and "trial length" are means over the successful robots of a rule (total updates
of the run, and mean steps of the goal trials in the final window).

# References
Rummery & Niranjan (1994), §5.3, Tables 1-2.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from onlineq import paper_data
from onlineq.experiments.analysis.experiment_result import (
    ExperimentResult,
    StoreLike,
    fmt,
    md_table,
    nanmean,
    open_store,
    write_result,
)
from onlineq.experiments.analysis.grids import RULE_NAMES, RULES, grid_results, grid_runs, setting
from onlineq.experiments.analysis.stats import Rate
from onlineq.experiments.sweeps.registry import experiment
from onlineq.experiments.sweeps.store import Store
from onlineq.paper_data import SUCCESS_THRESHOLD

__all__ = ["measure", "table_1", "table_2"]


def _row(st: Store, rule: str, cells: list[dict[str, Any]]) -> dict[str, Any]:
    """One rule's robots over the grid: successes, and the updates and length of the good ones."""
    ss = [st.summary(rid) for c in cells for rid in c["run_ids"]]
    good = [s for s in ss if s["successful"]]
    rate = Rate(len(good), len(ss))
    return {
        "rule": rule,
        "successful": rate.successes,
        "robots": rate.n,
        "cells": len(cells),
        "rate": rate.p,
        "rate_ci95": list(rate.ci),
        "updates_millions": nanmean([s["total_updates"] / 1e6 for s in good]),
        "trial_length": nanmean(
            [s["final_trial_length"] for s in good if s["final_trial_length"] is not None]
        ),
        "updates_millions_all": nanmean([s["total_updates"] / 1e6 for s in ss]),
        "diverged": sum(s["status"] == "diverged" for s in ss),
        "run_ids": [s["run_id"] for s in ss],
    }


def measure(st: Store, mode: str) -> list[dict[str, Any]]:
    """One row per rule, in the tables' order."""
    grid = grid_results(st, mode)
    return [_row(st, rule, grid["rules"][rule]["cells"]) for rule in RULES]


def ours(rows: list[dict[str, Any]], paper: dict[str, Any], seeds: int) -> str:
    """Our rows beside the paper's, under the caption saying what each column is."""
    md_rows = []
    for x in rows:
        rate, p = Rate(x["successful"], x["robots"]), paper[x["rule"]]
        md_rows.append(
            [
                RULE_NAMES[x["rule"]],
                rate.text() if seeds > 1 else f"{rate.successes} (of {rate.n})",
                fmt(x["updates_millions"], 2),
                fmt(x["trial_length"], 1),
                f"{p['successful']} (of 36)",
                f"{p['updates_millions']:.1f}",
                f"{p['trial_length']:.1f}",
            ]
        )
    table = md_table(
        [
            "rule",
            "successful robots",
            "updates (M)",
            "trial length",
            "paper: successful",
            "paper: updates (M)",
            "paper: length",
        ],
        md_rows,
    )
    caption = (
        f"Successful robots (mean payoff > {SUCCESS_THRESHOLD:g} over the final window); updates "
        "taken (millions) "
        "and final trial length (mean steps of the goal trials in the final window), both "
        "averaged over the successful robots."
    )
    return f"{caption}\n\n{table}"


def judge(rows: list[dict[str, Any]], paper: dict[str, Any]) -> tuple[str, bool]:
    """Holds if MCQ-L ≥ Q(λ) ≥ standard in successful robots, MCQ-L above standard."""
    order = sorted(RULES, key=lambda r: next(x["successful"] for x in rows if x["rule"] == r))
    paper_order = sorted(RULES, key=lambda r: paper[r]["successful"])
    succ = {x["rule"]: x["successful"] for x in rows}
    holds = succ["mcql"] >= succ["qlambda"] >= succ["standard"] and succ["mcql"] > succ["standard"]
    verdict = (
        f"{'Holds' if holds else 'Does not hold'} here: successful robots "
        + ", ".join(f"{RULE_NAMES[r]} {succ[r]}" for r in RULES)
        + f" of {rows[0]['robots']} (ascending: {', '.join(RULE_NAMES[r] for r in order)}; "
        f"paper: {', '.join(RULE_NAMES[r] for r in paper_order)})."
    )
    return verdict, holds


def paper_table(paper: dict[str, Any]) -> str:
    """The paper's table."""
    return md_table(
        ["rule", "successful (of 36)", "updates (M)", "trial length"],
        [
            [
                RULE_NAMES[r],
                str(paper[r]["successful"]),
                str(paper[r]["updates_millions"]),
                str(paper[r]["trial_length"]),
            ]
            for r in RULES
        ],
    )


def _analyse(
    store: StoreLike, out: str | os.PathLike[str], name: str, mode: str, paper: dict[str, Any]
) -> ExperimentResult:
    """Table 1 or 2: measure, judge, write."""
    st, out = open_store(store), Path(out)
    rows = measure(st, mode)
    verdict, holds = judge(rows, paper)
    data = {
        "mode": mode,
        "threshold": SUCCESS_THRESHOLD,
        "seeds": st.config.seeds,
        "rows": rows,
        "paper": paper,
    }
    text = ours(rows, paper, st.config.seeds)
    return write_result(
        out,
        name,
        ExperimentResult(
            name,
            _TITLES[name],
            setting(st, mode),
            text,
            paper_table(paper),
            verdict,
            holds,
            [],
            data,
        ),
    )


_TITLES = {
    "table_1": "Table 1: successful robots, backward replay",
    "table_2": "Table 2: successful robots, on-line",
}


@experiment("table_1", _TITLES["table_1"], runs=grid_runs("replay"), paper=paper_data.TABLE_1)
def table_1(store: StoreLike, out: str | os.PathLike[str]) -> ExperimentResult:
    """Table 1: successful robots, updates and trial length per rule, backward replay."""
    return _analyse(store, out, "table_1", "replay", paper_data.TABLE_1)


@experiment("table_2", _TITLES["table_2"], runs=grid_runs("online"), paper=paper_data.TABLE_2)
def table_2(store: StoreLike, out: str | os.PathLike[str]) -> ExperimentResult:
    """Table 2: successful robots, updates and trial length per rule, on-line."""
    return _analyse(store, out, "table_2", "online", paper_data.TABLE_2)
