"""Figures 4 and 5: the η × λ grid of each rule, backward replay (Fig. 4) and on-line (Fig. 5):
a contour of the final payoff per rule beside a sample training curve (the best cell). One
implementation, two experiments: they differ in the mode and in the claim judged.

- Fig. 4 holds if MCQ-L and Q(λ) both give more successful robots than standard Q-learning.
- Fig. 5 holds if on-line gives more successful robots than replay (when the replay runs are
  there) and MCQ-L is the most successful on-line rule.

# References
Rummery & Niranjan (1994), §5.3, Figs. 4-5.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from onlineq import paper_data
from onlineq.experiments.analysis.experiment_result import (
    ExperimentResult,
    MissingRunsError,
    StoreLike,
    claims,
    fmt,
    md_table,
    open_store,
    write_result,
)
from onlineq.experiments.analysis.grids import (
    RULE_NAMES,
    RULES,
    counts_text,
    grid_results,
    grid_runs,
    sample_log,
    setting,
    successes,
)
from onlineq.experiments.sweeps.registry import experiment
from onlineq.experiments.sweeps.store import Store
from onlineq.plots import (
    contour,
    contour_colorbar,
    curves,
    legend_below,
    new_figure,
    save,
    smoothing_window,
)

__all__ = ["contour_md", "draw", "figure_4", "figure_5", "grid_data"]

Grid = dict[str, Any]


def draw(store: Store, grid: Grid, out: Path, name: str, mode: str) -> str:
    """Contour of the final payoff per rule beside its sample curve; returns the PNG's name."""
    trials = store.config.run_base().trials
    window = smoothing_window(trials)
    # the contours wide and tall enough for the paper's 6 x 6 grid's values at 8.5 pt
    # (`plots.VALUE_FONTSIZE`, legible in the report's HTML)
    fig = new_figure(11, 12)
    axes = fig.subplots(len(RULES), 2, gridspec_kw={"width_ratios": [1.2, 1]})
    plots, handles = [], []
    for row, rule in enumerate(RULES):
        r = grid["rules"][rule]
        s = r["sample"]
        plot = contour(
            axes[row, 0],
            grid["etas"],
            grid["lams"],
            r["z"],
            marked=(s["eta"], s["lam"]),
            title=f"{RULE_NAMES[rule]} ({mode}): final payoff",
            failed=r["failed"],
        )
        plots.append(plot)
        handles += plot.handles
        log, max_steps = sample_log(store, s)
        handles += curves(
            axes[row, 1],
            np.arange(len(log["payoff"])),
            log["payoff"],
            log["steps"],
            max_steps,
            window,
            xlabel="trials",
        )
        axes[row, 1].set_title(
            f"{RULE_NAMES[rule]}: the + cell, η = {s['eta']:g}, λ = {s['lam']:g} "
            f"(smoothed over {window} trials)",
            fontsize=8,
        )
    drawn = [p for p in plots if p.filled is not None]
    if drawn:
        with_line = [p for p in drawn if p.threshold is not None]
        contour_colorbar(fig, (with_line or drawn)[0], axes[:, 0], label="final payoff")
    legend_below(fig, handles)
    fig.suptitle(f"{name.replace('_', ' ').title()}: {mode}, {trials} trials per robot")
    png = f"{name}.png"
    save(fig, out / png)
    return png


def grid_data(store: Store, grid: Grid, mode: str) -> dict[str, Any]:
    """The JSON record of Fig. 4 or 5: every cell per rule and the sample cell."""
    trials = store.config.run_base().trials
    return {
        "mode": mode,
        "etas": grid["etas"],
        "lams": grid["lams"],
        "trials": trials,
        "final_window": store.summary(grid["rules"]["mcql"]["cells"][0]["run_ids"][0])[
            "final_window"
        ],
        "smoothing_window": smoothing_window(trials),
        "seeds": store.config.seeds,
        "rules": {
            rule: {
                "cells": grid["rules"][rule]["cells"],
                "sample": {k: grid["rules"][rule]["sample"][k] for k in ("eta", "lam", "run_ids")},
            }
            for rule in RULES
        },
    }


def contour_md(data: dict[str, Any], png: str) -> str:
    """The figure and its per-rule summary table."""
    rows = []
    for rule in RULES:
        cells = data["rules"][rule]["cells"]
        vals = np.array([c["final_payoff"] for c in cells], dtype=float)
        rows.append(
            [
                RULE_NAMES[rule],
                f"{sum(c['successful'] for c in cells)}/{sum(c['n'] for c in cells)}",
                fmt(float(np.nanmean(vals)) if np.isfinite(vals).any() else None),
                fmt(float(np.nanmin(vals)) if np.isfinite(vals).any() else None),
                fmt(float(np.nanmax(vals)) if np.isfinite(vals).any() else None),
                str(sum(c["diverged"] for c in cells)),
            ]
        )
    table = md_table(["rule", "successful", "mean final payoff", "min", "max", "diverged"], rows)
    return f"![{png}]({png})\n\n{table}"


def judge_figure_4(st: Store, replay: Grid) -> tuple[str, bool | None]:
    """Fig. 4: with replay, do MCQ-L and Q(λ) both beat standard Q-learning?"""
    succ = {r: successes(replay, r).successes for r in RULES}
    holds = succ["mcql"] > succ["standard"] and succ["qlambda"] > succ["standard"]
    verdict = (
        f"{'Holds' if holds else 'Does not hold'} here: with replay, successful robots are "
        f"{counts_text(replay)}; MCQ-L and Q(λ) "
        f"{'both beat' if holds else 'do not both beat'} standard Q-learning "
        f"(paper: 1, 12, 14 of 36)."
    )
    return verdict, holds


def _spread(grid: Grid) -> float:
    return float(np.nanstd([c["final_payoff"] for r in RULES for c in grid["rules"][r]["cells"]]))


def judge_figure_5(st: Store, online: Grid) -> tuple[str, bool | None]:
    """Fig. 5: does on-line beat replay (when its runs are there), MCQ-L being the best rule?"""
    best_rule = max(RULES, key=lambda r: successes(online, r).successes)
    try:
        replay = grid_results(st, "replay")
    except MissingRunsError:
        return (
            f"Cannot compare with replay (no replay runs); on-line successful robots: "
            f"{counts_text(online)}; the best rule is {RULE_NAMES[best_rule]}."
        ), None
    on = sum(successes(online, r).successes for r in RULES)
    re = sum(successes(replay, r).successes for r in RULES)
    n = sum(successes(online, r).n for r in RULES)
    holds = on > re and successes(online, "mcql").successes == max(
        successes(online, r).successes for r in RULES
    )
    verdict = (
        f"{'Holds' if holds else 'Does not hold'} here: on-line gives {on}/{n} successful "
        f"robots against {re}/{n} with replay (spread of final payoffs over the grid "
        f"{_spread(online):.3f} vs {_spread(replay):.3f}), and the most successful on-line rule "
        f"is {RULE_NAMES[best_rule]} (paper: 64 vs 27 of 108, MCQ-L best)."
    )
    return verdict, holds


Judge = Callable[[Store, Grid], "tuple[str, bool | None]"]


def _analyse(
    store: StoreLike, out: str | os.PathLike[str], name: str, mode: str, judge: Judge
) -> ExperimentResult:
    """Fig. 4 or 5: measure the grid, draw it, judge it, write it."""
    st, out = open_store(store), Path(out)
    grid = grid_results(st, mode)
    png = draw(st, grid, out, name, mode)
    data = grid_data(st, grid, mode)
    verdict, holds = judge(st, grid)
    title, paper = _TITLES[name], paper_data.CLAIMS[name]
    ours, where = contour_md(data, png), setting(st, mode)
    result = ExperimentResult(name, title, where, ours, claims(paper), verdict, holds, [png], data)
    return write_result(out, name, result)


_TITLES = {
    "figure_4": "Figure 4: backward replay over η × λ",
    "figure_5": "Figure 5: on-line updates over η × λ",
}


@experiment(
    "figure_4", _TITLES["figure_4"], runs=grid_runs("replay"), paper=paper_data.CLAIMS["figure_4"]
)
def figure_4(store: StoreLike, out: str | os.PathLike[str]) -> ExperimentResult:
    """Fig. 4: backward replay, contour of the final payoff per rule + sample training curves."""
    return _analyse(store, out, "figure_4", "replay", judge_figure_4)


@experiment(
    "figure_5", _TITLES["figure_5"], runs=grid_runs("online"), paper=paper_data.CLAIMS["figure_5"]
)
def figure_5(store: StoreLike, out: str | os.PathLike[str]) -> ExperimentResult:
    """Fig. 5: the same as Fig. 4 with on-line updates; compared with Fig. 4 when available."""
    return _analyse(store, out, "figure_5", "online", judge_figure_5)
