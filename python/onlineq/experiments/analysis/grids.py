"""The η × λ grids of Figs. 4-6 and Tables 1-2: their cells, results, figures and tables.

Figures 4 and 5 (and Tables 1, 2, Fig. 6 and the statistics, which read them) are the η × λ grid
for each rule, replay and on-line. This module is the machinery they share; each experiment is a
thin module of its own (`figure_4`, `figure_5`, `table_1`, `table_2`, `figure_6`).

Choices where the paper is open (also in docs/experiments.md):

- Final payoff: mean over the last 10,000 trials (the last 20 % of shorter runs, `final_window`).
- Sample curves (Figs. 4-6): per rule, the cell with the highest final payoff (mean over seeds;
  the first in grid order on ties), replicate 0; smoothed over `smoothing_window(trials)` trials.
- Tables 1-2: "updates taken" and "trial length" are means over the successful robots of a rule
  (total updates of the run, and mean steps of the goal trials in the final window).

# References
Rummery & Niranjan (1994), §5.3, Figs. 4-6, Tables 1-2.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from onlineq.experiments.analysis.experiment_result import (
    ExperimentResult,
    claims,
    final_value,
    fmt,
    md_table,
    nanmean,
    summaries,
    write_result,
)
from onlineq.experiments.analysis.stats import Rate
from onlineq.experiments.sweeps.registry import Runs
from onlineq.experiments.sweeps.store import Store
from onlineq.paper_data import SUCCESS_THRESHOLD, TABLE_ROWS
from onlineq.plots import (
    contour,
    contour_colorbar,
    curves,
    legend_below,
    new_figure,
    save,
    smoothing_window,
)

__all__ = [
    "PAPER_ETAS",
    "PAPER_LAMS",
    "QUICK_ETAS",
    "QUICK_LAMS",
    "RULES",
    "RULE_NAMES",
    "axes",
    "contour_md",
    "counts_text",
    "grid_cell",
    "grid_figure",
    "grid_result",
    "grid_results",
    "grid_runs",
    "rule_table",
    "sample_log",
    "setting",
    "successes",
]

RULES: tuple[str, ...] = TABLE_ROWS
"""The paper's three update rules, in the order of Tables 1 and 2 (`paper_data.TABLE_ROWS`)."""
RULE_NAMES = {"standard": "Standard", "qlambda": "Q(λ)", "mcql": "MCQ-L"}
"""The rules' names as the paper writes them."""
PAPER_ETAS: tuple[float, ...] = (0.1, 0.5, 1.0, 2.0, 3.0, 4.0)
"""η values of the contour plots of Figs. 4-6 (§5.3)."""
PAPER_LAMS: tuple[float, ...] = (0.0, 0.25, 0.5, 0.75, 0.85, 1.0)
"""λ values of the contour plots of Figs. 4-6 (§5.3)."""
QUICK_ETAS: tuple[float, ...] = (0.5, 2.0, 4.0)
"""η values of the `quick` 3 × 3 sub-grid."""
QUICK_LAMS: tuple[float, ...] = (0.0, 0.5, 1.0)
"""λ values of the `quick` 3 × 3 sub-grid."""


def _cells(mode: str, etas: tuple[float, ...], lams: tuple[float, ...]) -> tuple[dict, ...]:
    return tuple(
        {"mode": mode, "rule": rule, "eta": eta, "lam": lam}
        for rule in RULES
        for lam in lams
        for eta in etas
    )


def grid_runs(mode: str) -> Runs:
    """The runs of one grid (``"replay"``: Fig. 4, ``"online"``: Fig. 5): every rule × λ × η."""
    return Runs(
        full=_cells(mode, PAPER_ETAS, PAPER_LAMS), quick=_cells(mode, QUICK_ETAS, QUICK_LAMS)
    )


def axes(store: Store) -> tuple[list[float], list[float]]:
    """The (η, λ) values of the store's grid: the paper's, or the quick sub-grid."""
    if store.config.quick:
        return list(QUICK_ETAS), list(QUICK_LAMS)
    return list(PAPER_ETAS), list(PAPER_LAMS)


def grid_cell(mode: str, rule: str, eta: float, lam: float) -> dict[str, Any]:
    """The cell of one grid point."""
    return {"mode": mode, "rule": rule, "eta": float(eta), "lam": float(lam)}


def grid_results(store: Store, mode: str) -> dict[str, Any]:
    """Per rule: the cells (mean final payoff over seeds, successes) and the sample cell."""
    etas, lams = axes(store)
    rules: dict[str, Any] = {}
    for rule in RULES:
        cells = []
        z = np.full((len(lams), len(etas)), np.nan)
        failed = np.zeros_like(z, dtype=bool)
        for i, lam in enumerate(lams):
            for j, eta in enumerate(etas):
                ss = summaries(store, grid_cell(mode, rule, eta, lam))
                vals = [final_value(s) for s in ss]
                z[i, j] = nanmean(vals)
                failed[i, j] = all(s["status"] == "diverged" for s in ss)
                cells.append(
                    {
                        "eta": eta,
                        "lam": lam,
                        "final_payoff": z[i, j],
                        "final_payoffs": vals,
                        "successful": sum(bool(s["successful"]) for s in ss),
                        "diverged": sum(s["status"] == "diverged" for s in ss),
                        "n": len(ss),
                        "run_ids": [s["run_id"] for s in ss],
                    }
                )
        best = max(
            range(len(cells)),
            key=lambda k: (
                cells[k]["final_payoff"] if math.isfinite(cells[k]["final_payoff"]) else -1.0,
                -k,
            ),
        )
        rules[rule] = {"cells": cells, "z": z, "failed": failed, "sample": cells[best]}
    return {"mode": mode, "etas": etas, "lams": lams, "rules": rules}


def successes(grid: dict[str, Any], rule: str) -> Rate:
    """Successful robots of a rule over the whole grid."""
    cells = grid["rules"][rule]["cells"]
    return Rate(sum(c["successful"] for c in cells), sum(c["n"] for c in cells))


def sample_log(store: Store, sample: dict[str, Any]) -> tuple[dict[str, np.ndarray], int]:
    """The log of the sample cell's first replicate and its maximum trial length."""
    rid = sample["run_ids"][0]
    cfg = store.spec(rid).config
    return store.log(rid), cfg.world.max_steps


def grid_figure(
    store: Store, out: Path, name: str, mode: str, xaxis: str = "trials"
) -> tuple[dict[str, Any], str]:
    """Figs. 4-5: contour of the final payoff per rule + sample curves; returns (data, png)."""
    grid = grid_results(store, mode)
    trials = store.config.run_base().trials
    window = smoothing_window(trials)
    fig = new_figure(11, 10.5)
    axes = fig.subplots(len(RULES), 2, gridspec_kw={"width_ratios": [1, 1.4]})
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
    data = {
        "mode": mode,
        "etas": grid["etas"],
        "lams": grid["lams"],
        "trials": trials,
        "final_window": store.summary(grid["rules"]["mcql"]["cells"][0]["run_ids"][0])[
            "final_window"
        ],
        "smoothing_window": window,
        "seeds": store.config.seeds,
        "rules": {
            rule: {
                "cells": grid["rules"][rule]["cells"],
                "sample": {k: grid["rules"][rule]["sample"][k] for k in ("eta", "lam", "run_ids")},
            }
            for rule in RULES
        },
    }
    return data, png


def grid_result(
    st: Store,
    out: Path,
    name: str,
    title: str,
    mode: str,
    paper: list[str],
    verdict: str,
    holds: bool | None,
    figure: tuple[dict[str, Any], str],
) -> ExperimentResult:
    """Writes and returns the result of Fig. 4 or 5 from its `grid_figure` (data, png)."""
    data, png = figure
    ours, where = contour_md(data, png), setting(st, mode)
    result = ExperimentResult(name, title, where, ours, claims(paper), verdict, holds, [png], data)
    return write_result(out, name, result)


def counts_text(grid: dict[str, Any]) -> str:
    """Successful robots per rule, as text."""
    return ", ".join(f"{RULE_NAMES[r]} {successes(grid, r).text()}" for r in RULES)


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


def setting(st: Store, mode: str) -> str:
    """The "Setting." paragraph of the grid experiments."""
    base = st.config.run_base()
    etas, lams = axes(st)
    return (
        f"{'Backward replay' if mode == 'replay' else 'On-line'} updates; η ∈ "
        f"{{{', '.join(f'{e:g}' for e in etas)}}} × λ ∈ {{{', '.join(f'{v:g}' for v in lams)}}}"
        f" for each rule; {base.trials} trials per robot, T {base.t_start:g} → {base.t_end:g} "
        f"over {base.t_trials} trials, γ = {base.gamma:g}, {base.world.max_steps}-step trials; "
        f"{st.config.seeds} seed(s) per cell; final payoff over the last "
        f"{min(10_000, max(1, base.trials // 5))} trials."
    )


def rule_table(
    st: Store, out: Path, name: str, title: str, mode: str, paper: dict[str, Any]
) -> ExperimentResult:
    """Tables 1 and 2: successful robots, updates taken and trial length per rule (§5.3)."""
    grid = grid_results(st, mode)
    rows, md_rows = [], []
    for rule in RULES:
        ss = [st.summary(rid) for c in grid["rules"][rule]["cells"] for rid in c["run_ids"]]
        good = [s for s in ss if s["successful"]]
        rate = Rate(len(good), len(ss))
        upd = nanmean([s["total_updates"] / 1e6 for s in good])
        length = nanmean(
            [s["final_trial_length"] for s in good if s["final_trial_length"] is not None]
        )
        rows.append(
            {
                "rule": rule,
                "successful": rate.successes,
                "robots": rate.n,
                "cells": len(grid["rules"][rule]["cells"]),
                "rate": rate.p,
                "rate_ci95": list(rate.ci),
                "updates_millions": upd,
                "trial_length": length,
                "updates_millions_all": nanmean([s["total_updates"] / 1e6 for s in ss]),
                "diverged": sum(s["status"] == "diverged" for s in ss),
                "run_ids": [s["run_id"] for s in ss],
            }
        )
        p = paper[rule]
        md_rows.append(
            [
                RULE_NAMES[rule],
                rate.text() if st.config.seeds > 1 else f"{rate.successes} (of {rate.n})",
                fmt(upd, 2),
                fmt(length, 1),
                f"{p['successful']} (of 36)",
                f"{p['updates_millions']:.1f}",
                f"{p['trial_length']:.1f}",
            ]
        )
    ours = md_table(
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
    data = {
        "mode": mode,
        "threshold": SUCCESS_THRESHOLD,
        "seeds": st.config.seeds,
        "rows": rows,
        "paper": paper,
    }
    caption = (
        f"Successful robots (mean payoff > {SUCCESS_THRESHOLD:g} over the final window); updates "
        "taken (millions) "
        "and final trial length (mean steps of the goal trials in the final window), both "
        "averaged over the successful robots."
    )
    return write_result(
        out,
        name,
        ExperimentResult(
            name,
            title,
            setting(st, mode),
            f"{caption}\n\n{ours}",
            md_table(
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
            ),
            verdict,
            holds,
            [],
            data,
        ),
    )
