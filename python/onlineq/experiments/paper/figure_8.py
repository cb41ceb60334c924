"""Figure 8: the effect of the discount factor: MCQ-L (η = 1, λ = 0.5) with γ = 0.99 and γ = 1.0,
payoff and steps against trials. Both robots on-line (the paper does not say; on-line is its
preferred mode).

# References
Rummery & Niranjan (1994), §6.1, Fig. 8.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from onlineq import paper_data
from onlineq.experiments.analysis.cells import FIG8_CELL
from onlineq.experiments.analysis.experiment_result import (
    ExperimentResult,
    StoreLike,
    claims,
    final_value,
    find_runs,
    fmt,
    md_table,
    nanmean,
    open_store,
    write_result,
)
from onlineq.experiments.sweeps.registry import Runs, experiment
from onlineq.experiments.sweeps.store import Store
from onlineq.plots import curves, legend_beside, new_figure, save, smoothing_window

__all__ = ["figure_8"]

TITLE = "Figure 8: the effect of the discount factor γ"
PAPER = paper_data.CLAIMS["figure_8"]
_VARIANTS = (FIG8_CELL, {**FIG8_CELL, "gamma": 1.0})
FIG8_RUNS = Runs(full=_VARIANTS, quick=_VARIANTS)


def _variant(st: Store, cell: dict[str, Any]) -> dict[str, Any]:
    """One γ's robots: the first's log (the curve) and the means over its seeds."""
    runs = find_runs(st, cell)
    ss = [st.summary(r.run_id) for r in runs]
    cfg = runs[0].config
    row = {
        "gamma": cfg.gamma,
        "run_ids": [s["run_id"] for s in ss],
        "final_payoff": nanmean([final_value(s) for s in ss]),
        "final_steps": nanmean([s["final_steps"] for s in ss if s["final_steps"] is not None]),
        "timeouts_final": float(np.mean([s["timeouts_final"] for s in ss])),
        "final_window": ss[0]["final_window"],
    }
    return {"row": row, "log": st.log(runs[0].run_id), "config": cfg}


def measure(st: Store) -> dict[str, Any]:
    """Both γ's robots (γ = 0.99 first), keyed by γ as written (``"0.99"``, ``"1"``)."""
    variants = [_variant(st, cell) for cell in FIG8_RUNS.cells(st.config.quick)]
    cfg = variants[0]["config"]
    return {
        "variants": {f"{v['config'].gamma:g}": v for v in variants},
        "trials": cfg.trials,
        "window": smoothing_window(cfg.trials),
    }


def draw(m: dict[str, Any], out: Path) -> str:
    """Payoff and normalised steps against trials, one colour per γ."""
    fig = new_figure(9.5, 4.5)
    ax = fig.subplots()
    for v, color in zip(m["variants"].values(), ("tab:blue", "tab:red"), strict=True):
        log, cfg = v["log"], v["config"]
        curves(
            ax,
            np.arange(len(log["payoff"])),
            log["payoff"],
            log["steps"],
            cfg.world.max_steps,
            m["window"],
            label=f"γ = {cfg.gamma:g}",
            color=color,
        )
    legend_beside(ax, fontsize=8)
    ax.set_title(
        f"MCQ-L on-line, η = 1.0, λ = 0.5 (smoothed over {m['window']} trials)", fontsize=9
    )
    save(fig, out / "figure_8.png")
    return "figure_8.png"


def judge(rows: dict[str, dict[str, Any]]) -> tuple[str, bool]:
    """Holds if γ = 1 ends with a lower payoff and more steps than γ = 0.99 (§6.1)."""
    d, u = rows["0.99"], rows["1"]
    holds = u["final_payoff"] < d["final_payoff"] and u["final_steps"] > d["final_steps"]
    verdict = (
        f"{'Holds' if holds else 'Does not hold'} here: over the final {d['final_window']} "
        f"trials γ = 1 gives payoff {fmt(u['final_payoff'])} and {fmt(u['final_steps'], 1)} "
        f"steps per trial, against {fmt(d['final_payoff'])} and {fmt(d['final_steps'], 1)} "
        "with γ = 0.99 (paper: the undiscounted robot is clearly worse, above all in steps)."
    )
    return verdict, holds


@experiment("figure_8", TITLE, runs=FIG8_RUNS, paper=PAPER)
def figure_8(store: StoreLike, out: str | os.PathLike[str]) -> ExperimentResult:
    """Fig. 8: MCQ-L (η = 1, λ = 0.5) with γ = 0.99 and γ = 1.0, payoff and steps vs trials."""
    st, out = open_store(store), Path(out)
    m = measure(st)
    png = draw(m, out)
    rows = {k: v["row"] for k, v in m["variants"].items()}
    verdict, holds = judge(rows)
    ours = md_table(
        ["γ", "final payoff", "mean steps (final window)", "time-outs (final window)"],
        [
            [k, fmt(v["final_payoff"]), fmt(v["final_steps"], 1), fmt(v["timeouts_final"], 1)]
            for k, v in rows.items()
        ],
    )
    return write_result(
        out,
        "figure_8",
        ExperimentResult(
            "figure_8",
            TITLE,
            f"MCQ-L on-line, η = 1.0, λ = 0.5, γ = 0.99 and 1.0, {m['trials']} trials.",
            f"![{png}]({png})\n\n{ours}",
            claims(PAPER),
            verdict,
            holds,
            [png],
            {"variants": rows, "smoothing_window": m["window"]},
        ),
    )
