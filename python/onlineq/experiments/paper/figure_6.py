"""Figure 6: on-line, the payoff after 1.5 million updates over η × λ (MCQ-L) and the sample
curves of Fig. 5 against updates.

Choices where the paper is open (also in docs/experiments.md):

- "Payoff after 1.5 M updates": the mean payoff of the 1,000 trials ending with the first trial at
  which the cumulative update count reaches 1.5 million. Both numbers scale with trials / 50,000
  in shorter runs (quick mode). A run that never reaches it uses its last trials, and is flagged
  (``reached: false``).
- "Converged" (Fig. 6 text): the cumulative updates at which the smoothed payoff first exceeds
  0.95.

# References
Rummery & Niranjan (1994), §5.3, Fig. 6.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

import numpy as np

from onlineq import paper_data
from onlineq.experiments.analysis.cells import (
    FIG6_UPDATES,
    FIG6_WINDOW,
    converged_updates,
    payoff_at_updates,
)
from onlineq.experiments.analysis.experiment_result import (
    ExperimentResult,
    StoreLike,
    claims,
    find_runs,
    fmt,
    md_table,
    millions,
    nanmean,
    open_store,
    write_result,
)
from onlineq.experiments.analysis.grids import (
    RULE_NAMES,
    RULES,
    grid_cell,
    grid_results,
    grid_runs,
    sample_log,
    setting,
)
from onlineq.experiments.sweeps.registry import experiment
from onlineq.experiments.sweeps.spec import FULL_TRIALS
from onlineq.paper_data import SUCCESS_THRESHOLD
from onlineq.plots import (
    contour,
    contour_colorbar,
    curves,
    legend_beside,
    new_figure,
    save,
    smoothing_window,
)

__all__ = ["figure_6"]

TITLE = "Figure 6: payoff after 1.5 million updates (on-line)"
PAPER = paper_data.CLAIMS["figure_6"]


@experiment("figure_6", TITLE, runs=grid_runs("online"), paper=PAPER)
def figure_6(store: StoreLike, out: str | os.PathLike[str]) -> ExperimentResult:
    """Fig. 6: on-line MCQ-L: contour of the payoff after 1.5 M updates; curves vs updates."""
    st, out = open_store(store), Path(out)
    trials = st.config.run_base().trials
    scale = trials / FULL_TRIALS
    threshold = FIG6_UPDATES * scale
    window = max(1, round(FIG6_WINDOW * scale))
    grid = grid_results(st, "online")
    etas, lams = grid["etas"], grid["lams"]
    per_rule: dict[str, Any] = {}
    for rule in RULES:
        z = np.full((len(lams), len(etas)), np.nan)
        cells = []
        for i, lam in enumerate(lams):
            for j, eta in enumerate(etas):
                vals, reached = [], []
                for r in find_runs(st, grid_cell("online", rule, eta, lam)):
                    log = st.log(r.run_id)
                    v, _, ok = payoff_at_updates(log["payoff"], log["updates"], threshold, window)
                    vals.append(v)
                    reached.append(ok)
                z[i, j] = nanmean(vals)
                cells.append(
                    {
                        "eta": eta,
                        "lam": lam,
                        "payoff": z[i, j],
                        "payoffs": vals,
                        "reached": reached,
                        "above": sum(v > SUCCESS_THRESHOLD for v in vals if math.isfinite(v)),
                        "n": len(vals),
                    }
                )
        per_rule[rule] = {
            "cells": cells,
            "z": z,
            "above": sum(c["above"] for c in cells),
            "robots": sum(c["n"] for c in cells),
        }
    fig = new_figure(12, 5)
    ax_c, ax_u = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1, 1.5]})
    sample = grid["rules"]["mcql"]["sample"]
    plot = contour(
        ax_c,
        etas,
        lams,
        per_rule["mcql"]["z"],
        marked=(sample["eta"], sample["lam"]),
        title=f"MCQ-L on-line: payoff after {threshold / 1e6:g} M updates",
    )
    contour_colorbar(fig, plot, ax_c, label=f"payoff after {threshold / 1e6:g} M updates")
    ax_c.legend(
        handles=plot.handles,
        loc="upper center",
        bbox_to_anchor=(0.5, -0.14),
        ncol=2,
        fontsize=7,
        frameon=False,
    )
    sw = smoothing_window(trials)
    converged: dict[str, Any] = {}
    colors = {"standard": "tab:red", "qlambda": "tab:orange", "mcql": "tab:blue"}
    for rule in RULES:
        s = grid["rules"][rule]["sample"]
        log, max_steps = sample_log(st, s)
        cum = np.cumsum(log["updates"].astype(np.int64))
        curves(
            ax_u,
            cum,
            log["payoff"],
            log["steps"],
            max_steps,
            sw,
            label=f"{RULE_NAMES[rule]} η={s['eta']:g} λ={s['lam']:g}",
            color=colors[rule],
            xlabel="updates",
        )
        converged[rule] = {
            "eta": s["eta"],
            "lam": s["lam"],
            "run_id": s["run_ids"][0],
            "updates": converged_updates(log["payoff"], log["updates"], sw),
            "total_updates": int(cum[-1]) if len(cum) else 0,
        }
    ax_u.axvline(threshold, color="grey", lw=0.8, ls="--", label=f"{threshold / 1e6:g} M updates")
    legend_beside(ax_u)
    ax_u.set_title(f"Fig. 5 sample curves against updates (smoothed over {sw} trials)", fontsize=9)
    save(fig, out / "figure_6.png")
    above = {r: per_rule[r]["above"] for r in RULES}
    order = [r for r in RULES if converged[r]["updates"] is not None]
    conv_text = ", ".join(f"{RULE_NAMES[r]} {millions(converged[r]['updates'])} M" for r in RULES)
    holds = above["mcql"] > above["qlambda"] >= above["standard"]
    conv_ok = (
        len(order) == 3
        and converged["mcql"]["updates"] < converged["qlambda"]["updates"]
        and converged["mcql"]["updates"] < converged["standard"]["updates"]
    )
    verdict = (
        f"{'Holds' if holds else 'Does not hold'} here: after {threshold / 1e6:g} M updates, "
        + ", ".join(f"{RULE_NAMES[r]} {above[r]}/{per_rule[r]['robots']}" for r in RULES)
        + f" robots average > {SUCCESS_THRESHOLD:g} (paper: standard 0, Q(λ) 3, MCQ-L most); the "
        f"sample curves first exceed {SUCCESS_THRESHOLD:g} at {conv_text} (MCQ-L fastest: "
        f"{'yes' if conv_ok else 'no'}; paper: MCQ-L < 1 M, Q(λ) > 2 M, standard 4 M)."
    )
    ours = md_table(
        [
            "rule",
            f"robots > {SUCCESS_THRESHOLD:g} after {threshold / 1e6:g} M updates",
            "sample cell",
            "sample converged at (M updates)",
            "sample total updates (M)",
        ],
        [
            [
                RULE_NAMES[r],
                f"{above[r]}/{per_rule[r]['robots']}",
                f"η={converged[r]['eta']:g}, λ={converged[r]['lam']:g}",
                fmt(converged[r]["updates"] / 1e6 if converged[r]["updates"] else None, 2),
                fmt(converged[r]["total_updates"] / 1e6, 2),
            ]
            for r in RULES
        ],
    )
    data = {
        "updates_threshold": threshold,
        "window": window,
        "smoothing_window": sw,
        "etas": etas,
        "lams": lams,
        "rules": {
            r: {"cells": per_rule[r]["cells"], "above": above[r], "robots": per_rule[r]["robots"]}
            for r in RULES
        },
        "converged": converged,
    }
    return write_result(
        out,
        "figure_6",
        ExperimentResult(
            "figure_6",
            TITLE,
            setting(st, "online") + f" Payoff after {threshold:g} updates: mean payoff of the "
            f"{window} trials ending at the trial where the cumulative updates reach it.",
            f"![figure_6.png](figure_6.png)\n\n{ours}",
            claims(PAPER),
            verdict,
            holds and conv_ok,
            ["figure_6.png"],
            data,
        ),
    )
