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
from onlineq.experiments.sweeps.store import Store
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


def _cells(st: Store, rule: str, m: dict[str, Any]) -> tuple[np.ndarray, list[dict[str, Any]]]:
    """One rule's payoff after `m["threshold"]` updates per cell: the contour's z and the cells."""
    etas, lams = m["etas"], m["lams"]
    z = np.full((len(lams), len(etas)), np.nan)
    cells = []
    for i, lam in enumerate(lams):
        for j, eta in enumerate(etas):
            vals, reached = [], []
            for r in find_runs(st, grid_cell("online", rule, eta, lam)):
                log = st.log(r.run_id)
                v, _, ok = payoff_at_updates(
                    log["payoff"], log["updates"], m["threshold"], m["window"]
                )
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
    return z, cells


def _sample(st: Store, s: dict[str, Any], sw: int) -> dict[str, Any]:
    """A rule's Fig. 5 sample run against updates: its log, and where it converged."""
    log, max_steps = sample_log(st, s)
    cum = np.cumsum(log["updates"].astype(np.int64))
    converged = {
        "eta": s["eta"],
        "lam": s["lam"],
        "run_id": s["run_ids"][0],
        "updates": converged_updates(log["payoff"], log["updates"], sw),
        "total_updates": int(cum[-1]) if len(cum) else 0,
    }
    return {"log": log, "max_steps": max_steps, "cum": cum, "converged": converged}


def measure(st: Store) -> dict[str, Any]:
    """Fig. 6's numbers from the store: the payoff after 1.5 M updates (scaled) of every cell
    and rule, and each rule's sample run against updates."""
    trials = st.config.run_base().trials
    scale = trials / FULL_TRIALS
    grid = grid_results(st, "online")
    m: dict[str, Any] = {
        "trials": trials,
        "threshold": FIG6_UPDATES * scale,
        "window": max(1, round(FIG6_WINDOW * scale)),
        "sw": smoothing_window(trials),
        "etas": grid["etas"],
        "lams": grid["lams"],
        "marked": grid["rules"]["mcql"]["sample"],
    }
    m["rules"] = {}
    for rule in RULES:
        z, cells = _cells(st, rule, m)
        m["rules"][rule] = {
            "cells": cells,
            "z": z,
            "above": sum(c["above"] for c in cells),
            "robots": sum(c["n"] for c in cells),
        }
    m["samples"] = {r: _sample(st, grid["rules"][r]["sample"], m["sw"]) for r in RULES}
    m["converged"] = {r: m["samples"][r]["converged"] for r in RULES}
    return m


_COLORS = {"standard": "tab:red", "qlambda": "tab:orange", "mcql": "tab:blue"}


def draw(m: dict[str, Any], out: Path) -> str:
    """The contour of MCQ-L's payoff after the updates beside the sample curves against them."""
    threshold = m["threshold"]
    # the contour wide enough for the 6 x 6 grid's values at 8.5 pt (`plots.VALUE_FONTSIZE`)
    fig = new_figure(12, 5.5)
    ax_c, ax_u = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1.3, 1.2]})
    plot = contour(
        ax_c,
        m["etas"],
        m["lams"],
        m["rules"]["mcql"]["z"],
        marked=(m["marked"]["eta"], m["marked"]["lam"]),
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
    for rule in RULES:
        sample, c = m["samples"][rule], m["converged"][rule]
        curves(
            ax_u,
            sample["cum"],
            sample["log"]["payoff"],
            sample["log"]["steps"],
            sample["max_steps"],
            m["sw"],
            label=f"{RULE_NAMES[rule]} η={c['eta']:g} λ={c['lam']:g}",
            color=_COLORS[rule],
            xlabel="updates",
        )
    ax_u.axvline(threshold, color="grey", lw=0.8, ls="--", label=f"{threshold / 1e6:g} M updates")
    legend_beside(ax_u)
    ax_u.set_title(
        f"Fig. 5 sample curves against updates (smoothed over {m['sw']} trials)", fontsize=9
    )
    save(fig, out / "figure_6.png")
    return "figure_6.png"


def judge(m: dict[str, Any]) -> tuple[str, bool, bool]:
    """(verdict, the counts hold, MCQ-L converged fastest) as §5.3 words them."""
    threshold, rules, converged = m["threshold"], m["rules"], m["converged"]
    above = {r: rules[r]["above"] for r in RULES}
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
        + ", ".join(f"{RULE_NAMES[r]} {above[r]}/{rules[r]['robots']}" for r in RULES)
        + f" robots average > {SUCCESS_THRESHOLD:g} (paper: standard 0, Q(λ) 3, MCQ-L most); the "
        f"sample curves first exceed {SUCCESS_THRESHOLD:g} at {conv_text} (MCQ-L fastest: "
        f"{'yes' if conv_ok else 'no'}; paper: MCQ-L < 1 M, Q(λ) > 2 M, standard 4 M)."
    )
    return verdict, holds, conv_ok


def table(m: dict[str, Any]) -> str:
    """Per rule: robots above the threshold after the updates, and its sample's convergence."""
    threshold, rules, converged = m["threshold"], m["rules"], m["converged"]
    return md_table(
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
                f"{rules[r]['above']}/{rules[r]['robots']}",
                f"η={converged[r]['eta']:g}, λ={converged[r]['lam']:g}",
                fmt(converged[r]["updates"] / 1e6 if converged[r]["updates"] else None, 2),
                fmt(converged[r]["total_updates"] / 1e6, 2),
            ]
            for r in RULES
        ],
    )


def data(m: dict[str, Any]) -> dict[str, Any]:
    """The JSON record of Fig. 6."""
    return {
        "updates_threshold": m["threshold"],
        "window": m["window"],
        "smoothing_window": m["sw"],
        "etas": m["etas"],
        "lams": m["lams"],
        "rules": {r: {k: m["rules"][r][k] for k in ("cells", "above", "robots")} for r in RULES},
        "converged": m["converged"],
    }


@experiment("figure_6", TITLE, runs=grid_runs("online"), paper=PAPER)
def figure_6(store: StoreLike, out: str | os.PathLike[str]) -> ExperimentResult:
    """Fig. 6: on-line MCQ-L: contour of the payoff after 1.5 M updates; curves vs updates."""
    st, out = open_store(store), Path(out)
    m = measure(st)
    png = draw(m, out)
    verdict, holds, conv_ok = judge(m)
    return write_result(
        out,
        "figure_6",
        ExperimentResult(
            "figure_6",
            TITLE,
            setting(st, "online") + f" Payoff after {m['threshold']:g} updates: mean payoff of "
            f"the {m['window']} trials ending at the trial where the cumulative updates reach it.",
            f"![{png}]({png})\n\n{table(m)}",
            claims(PAPER),
            verdict,
            holds and conv_ok,
            [png],
            data(m),
        ),
    )
