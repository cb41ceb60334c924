"""The paper's experiments, one function each, reading a store and writing their own files.

Each of `figure_4`, `figure_5`, `table_1`, `table_2`, `figure_6`, `table_3`, `figure_7`,
`figure_8` takes ``(store, out)`` (a `Store` or its directory, and an output directory), writes
``<name>.png`` (figures), ``<name>.json`` (the numbers) and ``<name>.md`` (ours beside the
paper's), and returns an `ExperimentResult` for the report. `statistics` adds the measured
comparisons that go beyond the paper. `reproduce` runs the whole paper as one sweep and writes
the report.

Choices where the paper is open (also in docs/experiments.md):

- Final payoff: mean over the last 10,000 trials (the last 20 % of shorter runs, `final_window`).
- Sample curves (Figs. 4-6): per rule, the cell with the highest final payoff (mean over seeds;
  the first in grid order on ties), replicate 0; smoothed over `smoothing_window(trials)` trials.
- Fig. 6, "payoff after 1.5 M updates": the mean payoff of the 1,000 trials ending with the first
  trial at which the cumulative update count reaches 1.5 million. Both numbers scale with
  trials / 50,000 in shorter runs (quick mode). A run that never reaches it uses its last trials,
  and is flagged (``reached: false``).
- "Converged" (Fig. 6 text): the cumulative updates at which the smoothed payoff first exceeds
  0.95.
- Tables 1-2: "updates taken" and "trial length" are means over the successful robots of a rule
  (total updates of the run, and mean steps of the goal trials in the final window).
- Table 3 and Fig. 7 test rooms come from the run seed's ``"test-rooms"`` stream, never the
  training rooms; the same rooms for all six settings of Table 3.
- Fig. 7: the first test room (index 0, 1, ...) in which the robot reaches the goal, and the
  same for the circle world (500 steps allowed there: the room is 2.5 times larger); the figure's
  title says which index it is. The verdict uses the goal rates over as many rooms as Table 3:
  it holds if the robot reaches at least 90 % of training-like goals and, in the circle world, at
  least 0.8 times that rate.
- Fig. 8: both robots on-line (the paper does not say; on-line is its preferred mode).
"""

from __future__ import annotations

import json
import math
import os
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from onlineq import paper_data

from .plotting import contour, curves, moving_average, new_figure, save, smoothing_window
from .runner import SUCCESS_THRESHOLD
from .stats import Comparison, Rate, compare
from .store import Store, StoreError, atomic_write_bytes
from .sweep import (
    EXPERIMENTS,
    FIG8_CELL,
    FULL_TRIALS,
    PAPER_ETAS,
    PAPER_LAMS,
    QUICK_ETAS,
    QUICK_LAMS,
    RULES,
    TABLE3_CELL,
    RunSpec,
    SweepConfig,
)

__all__ = [
    "EXPERIMENT_FUNCTIONS",
    "ExperimentResult",
    "MissingRunsError",
    "figure_4",
    "figure_5",
    "figure_6",
    "figure_7",
    "figure_8",
    "paper_sweep",
    "payoff_at_updates",
    "reproduce",
    "run_experiments",
    "statistics",
    "table_1",
    "table_2",
    "table_3",
]

RULE_NAMES = {"standard": "Standard", "qlambda": "Q(λ)", "mcql": "MCQ-L"}
FIG6_UPDATES = 1.5e6
FIG6_WINDOW = 1000
TABLE3_STEPS = (100, 200, 500)
TABLE3_TEMPS = (0.0, 0.01)
CIRCLE_STEPS = 500


class MissingRunsError(StoreError):
    """An experiment's runs are not (all) in the store, or not complete."""


@dataclass
class ExperimentResult:
    """One experiment's outcome, as the report shows it."""

    name: str
    title: str
    setting: str
    ours: str
    """Markdown: our table or numbers."""
    paper: str
    """Markdown: what the paper reports."""
    verdict: str
    """One sentence, computed from the data: does the paper's finding hold here?"""
    holds: bool | None
    files: list[str] = field(default_factory=list)
    data: dict[str, Any] = field(default_factory=dict)


# -- helpers ---------------------------------------------------------------------------------


def _store(store: Store | str | os.PathLike[str]) -> Store:
    return store if isinstance(store, Store) else Store.open(store)


def _axes(store: Store) -> tuple[list[float], list[float]]:
    if store.config.quick:
        return list(QUICK_ETAS), list(QUICK_LAMS)
    return list(PAPER_ETAS), list(PAPER_LAMS)


def _runs(store: Store, cell: dict[str, Any]) -> list[RunSpec]:
    runs = store.find(cell)
    if not runs:
        raise MissingRunsError(
            f"{store.path}: no run for cell {cell}; this store's sweep does not include the "
            "experiment (sweep it with the paper's experiments, e.g. `onlineq reproduce`)"
        )
    for r in runs:
        chk = store.check(r.run_id)
        if chk.state != "complete":
            raise MissingRunsError(
                f"run {r.run_id} is {chk.state} ({chk.reason}); re-run the sweep to complete it"
            )
    return runs


def _summaries(store: Store, cell: dict[str, Any]) -> list[dict[str, Any]]:
    return [store.summary(r.run_id) for r in _runs(store, cell)]


def _value(s: dict[str, Any]) -> float:
    v = s["final_payoff"]
    return math.nan if v is None else float(v)


def _nanmean(values: list[float]) -> float:
    arr = np.asarray(values, dtype=np.float64)
    arr = arr[np.isfinite(arr)]
    return float(arr.mean()) if len(arr) else math.nan


def _cell(mode: str, rule: str, eta: float, lam: float) -> dict[str, Any]:
    return {"mode": mode, "rule": rule, "eta": float(eta), "lam": float(lam)}


def _write(out: Path, name: str, result: ExperimentResult) -> ExperimentResult:
    out.mkdir(parents=True, exist_ok=True)
    atomic_write_bytes(
        out / f"{name}.json",
        (json.dumps(_jsonable(result.data), indent=1, allow_nan=False) + "\n").encode(),
    )
    md = (
        f"## {result.title}\n\n**Setting.** {result.setting}\n\n**Ours.**\n\n{result.ours}\n\n"
        f"**Paper.**\n\n{result.paper}\n\n**Verdict.** {result.verdict}\n"
    )
    atomic_write_bytes(out / f"{name}.md", md.encode())
    result.files = [f for f in result.files if f] + [f"{name}.json", f"{name}.md"]
    return result


def _jsonable(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def _fmt(v: float | None, digits: int = 3) -> str:
    return "—" if v is None or not math.isfinite(v) else f"{v:.{digits}f}"


def _millions(v: float | None) -> str:
    return "—" if v is None else f"{v / 1e6:.2f}"


def _md_table(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


def _grid(store: Store, mode: str) -> dict[str, Any]:
    """Per rule: the cells (mean final payoff over seeds, successes) and the sample cell."""
    etas, lams = _axes(store)
    rules: dict[str, Any] = {}
    for rule in RULES:
        cells = []
        z = np.full((len(lams), len(etas)), np.nan)
        failed = np.zeros_like(z, dtype=bool)
        for i, lam in enumerate(lams):
            for j, eta in enumerate(etas):
                ss = _summaries(store, _cell(mode, rule, eta, lam))
                vals = [_value(s) for s in ss]
                z[i, j] = _nanmean(vals)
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


def _successes(grid: dict[str, Any], rule: str) -> Rate:
    cells = grid["rules"][rule]["cells"]
    return Rate(sum(c["successful"] for c in cells), sum(c["n"] for c in cells))


def _sample_log(store: Store, sample: dict[str, Any]) -> tuple[dict[str, np.ndarray], int]:
    rid = sample["run_ids"][0]
    cfg = store.spec(rid).config
    return store.log(rid), cfg.world.max_steps


def _grid_figure(
    store: Store, out: Path, name: str, mode: str, xaxis: str = "trials"
) -> tuple[dict[str, Any], str]:
    grid = _grid(store, mode)
    trials = store.config.run_base().trials
    window = smoothing_window(trials)
    fig = new_figure(10, 10)
    axes = fig.subplots(len(RULES), 2, gridspec_kw={"width_ratios": [1, 1.4]})
    cs = None
    for row, rule in enumerate(RULES):
        r = grid["rules"][rule]
        s = r["sample"]
        cs = contour(
            axes[row, 0],
            grid["etas"],
            grid["lams"],
            r["z"],
            marked=(s["eta"], s["lam"]),
            title=f"{RULE_NAMES[rule]} ({mode}): final payoff",
            failed=r["failed"],
        )
        log, max_steps = _sample_log(store, s)
        curves(
            axes[row, 1],
            np.arange(len(log["payoff"])),
            log["payoff"],
            log["steps"],
            max_steps,
            window,
            xlabel="trials",
        )
        axes[row, 1].set_title(
            f"{RULE_NAMES[rule]}, η = {s['eta']:g}, λ = {s['lam']:g} "
            f"(smoothed over {window} trials; dotted: steps / {max_steps})",
            fontsize=8,
        )
    if cs is not None:
        fig.colorbar(cs, ax=axes[:, 0], shrink=0.6, label="payoff")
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


def _counts_text(grid: dict[str, Any]) -> str:
    return ", ".join(f"{RULE_NAMES[r]} {_successes(grid, r).text()}" for r in RULES)


def _contour_md(data: dict[str, Any], png: str) -> str:
    rows = []
    for rule in RULES:
        cells = data["rules"][rule]["cells"]
        vals = np.array([c["final_payoff"] for c in cells], dtype=float)
        rows.append(
            [
                RULE_NAMES[rule],
                f"{sum(c['successful'] for c in cells)}/{sum(c['n'] for c in cells)}",
                _fmt(float(np.nanmean(vals)) if np.isfinite(vals).any() else None),
                _fmt(float(np.nanmin(vals)) if np.isfinite(vals).any() else None),
                _fmt(float(np.nanmax(vals)) if np.isfinite(vals).any() else None),
                str(sum(c["diverged"] for c in cells)),
            ]
        )
    table = _md_table(["rule", "successful", "mean final payoff", "min", "max", "diverged"], rows)
    return f"![{png}]({png})\n\n{table}"


# -- Figures 4 and 5, Tables 1 and 2 ---------------------------------------------------------


def figure_4(
    store: Store | str | os.PathLike[str], out: str | os.PathLike[str]
) -> ExperimentResult:
    """Fig. 4: backward replay, contour of the final payoff per rule + sample training curves."""
    st, out = _store(store), Path(out)
    data, png = _grid_figure(st, out, "figure_4", "replay")
    grid = _grid(st, "replay")
    succ = {r: _successes(grid, r).successes for r in RULES}
    holds = succ["mcql"] > succ["standard"] and succ["qlambda"] > succ["standard"]
    verdict = (
        f"{'Holds' if holds else 'Does not hold'} here: with replay, successful robots are "
        f"{_counts_text(grid)}; MCQ-L and Q(λ) "
        f"{'both beat' if holds else 'do not both beat'} standard Q-learning "
        f"(paper: 1, 12, 14 of 36)."
    )
    return _write(
        out,
        "figure_4",
        ExperimentResult(
            "figure_4",
            "Figure 4: backward replay over η × λ",
            _setting(st, "replay"),
            _contour_md(data, png),
            "\n".join(f"- {c}" for c in paper_data.CLAIMS["figure_4"]),
            verdict,
            holds,
            [png],
            data,
        ),
    )


def figure_5(
    store: Store | str | os.PathLike[str], out: str | os.PathLike[str]
) -> ExperimentResult:
    """Fig. 5: the same as Fig. 4 with on-line updates; compared with Fig. 4 when available."""
    st, out = _store(store), Path(out)
    data, png = _grid_figure(st, out, "figure_5", "online")
    online = _grid(st, "online")
    best_rule = max(RULES, key=lambda r: _successes(online, r).successes)
    try:
        replay = _grid(st, "replay")
    except MissingRunsError:
        replay = None
    if replay is None:
        holds = None
        verdict = (
            f"Cannot compare with replay (no replay runs); on-line successful robots: "
            f"{_counts_text(online)}; the best rule is {RULE_NAMES[best_rule]}."
        )
    else:
        on = sum(_successes(online, r).successes for r in RULES)
        re = sum(_successes(replay, r).successes for r in RULES)
        n = sum(_successes(online, r).n for r in RULES)
        spread_on = float(
            np.nanstd([c["final_payoff"] for r in RULES for c in online["rules"][r]["cells"]])
        )
        spread_re = float(
            np.nanstd([c["final_payoff"] for r in RULES for c in replay["rules"][r]["cells"]])
        )
        holds = on > re and _successes(online, "mcql").successes == max(
            _successes(online, r).successes for r in RULES
        )
        verdict = (
            f"{'Holds' if holds else 'Does not hold'} here: on-line gives {on}/{n} successful "
            f"robots against {re}/{n} with replay (spread of final payoffs over the grid "
            f"{spread_on:.3f} vs {spread_re:.3f}), and the most successful on-line rule is "
            f"{RULE_NAMES[best_rule]} (paper: 64 vs 27 of 108, MCQ-L best)."
        )
    return _write(
        out,
        "figure_5",
        ExperimentResult(
            "figure_5",
            "Figure 5: on-line updates over η × λ",
            _setting(st, "online"),
            _contour_md(data, png),
            "\n".join(f"- {c}" for c in paper_data.CLAIMS["figure_5"]),
            verdict,
            holds,
            [png],
            data,
        ),
    )


def _table(st: Store, out: Path, name: str, mode: str, paper: dict[str, Any]) -> ExperimentResult:
    grid = _grid(st, mode)
    rows, md_rows = [], []
    for rule in RULES:
        ss = [st.summary(rid) for c in grid["rules"][rule]["cells"] for rid in c["run_ids"]]
        good = [s for s in ss if s["successful"]]
        rate = Rate(len(good), len(ss))
        upd = _nanmean([s["total_updates"] / 1e6 for s in good])
        length = _nanmean(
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
                "updates_millions_all": _nanmean([s["total_updates"] / 1e6 for s in ss]),
                "diverged": sum(s["status"] == "diverged" for s in ss),
                "run_ids": [s["run_id"] for s in ss],
            }
        )
        p = paper[rule]
        md_rows.append(
            [
                RULE_NAMES[rule],
                rate.text() if st.config.seeds > 1 else f"{rate.successes} (of {rate.n})",
                _fmt(upd, 2),
                _fmt(length, 1),
                f"{p['successful']} (of 36)",
                f"{p['updates_millions']:.1f}",
                f"{p['trial_length']:.1f}",
            ]
        )
    ours = _md_table(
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
        "Successful robots (mean payoff > 0.95 over the final window); updates taken (millions) "
        "and final trial length (mean steps of the goal trials in the final window), both "
        "averaged over the successful robots."
    )
    return _write(
        out,
        name,
        ExperimentResult(
            name,
            f"Table {name[-1]}: successful robots, "
            + ("backward replay" if mode == "replay" else "on-line"),
            _setting(st, mode),
            f"{caption}\n\n{ours}",
            _md_table(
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


def table_1(store: Store | str | os.PathLike[str], out: str | os.PathLike[str]) -> ExperimentResult:
    """Table 1: successful robots, updates and trial length per rule, backward replay."""
    return _table(_store(store), Path(out), "table_1", "replay", paper_data.TABLE_1)


def table_2(store: Store | str | os.PathLike[str], out: str | os.PathLike[str]) -> ExperimentResult:
    """Table 2: successful robots, updates and trial length per rule, on-line."""
    return _table(_store(store), Path(out), "table_2", "online", paper_data.TABLE_2)


# -- Figure 6 --------------------------------------------------------------------------------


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


def _converged_updates(payoff: np.ndarray, updates: np.ndarray, window: int) -> float | None:
    """Cumulative updates at which the smoothed payoff first exceeds the success threshold."""
    sm = moving_average(payoff, window)
    idx = np.flatnonzero(sm > SUCCESS_THRESHOLD)
    if len(idx) == 0:
        return None
    cum = np.cumsum(np.asarray(updates, dtype=np.int64))
    return float(cum[min(len(cum) - 1, idx[0] + window - 1)])


def figure_6(
    store: Store | str | os.PathLike[str], out: str | os.PathLike[str]
) -> ExperimentResult:
    """Fig. 6: on-line MCQ-L: contour of the payoff after 1.5 M updates; curves vs updates."""
    st, out = _store(store), Path(out)
    trials = st.config.run_base().trials
    scale = trials / FULL_TRIALS
    threshold = FIG6_UPDATES * scale
    window = max(1, round(FIG6_WINDOW * scale))
    grid = _grid(st, "online")
    etas, lams = grid["etas"], grid["lams"]
    per_rule: dict[str, Any] = {}
    for rule in RULES:
        z = np.full((len(lams), len(etas)), np.nan)
        cells = []
        for i, lam in enumerate(lams):
            for j, eta in enumerate(etas):
                vals, reached = [], []
                for r in _runs(st, _cell("online", rule, eta, lam)):
                    log = st.log(r.run_id)
                    v, _, ok = payoff_at_updates(log["payoff"], log["updates"], threshold, window)
                    vals.append(v)
                    reached.append(ok)
                z[i, j] = _nanmean(vals)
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
    fig = new_figure(11, 4.5)
    ax_c, ax_u = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1, 1.5]})
    sample = grid["rules"]["mcql"]["sample"]
    cs = contour(
        ax_c,
        etas,
        lams,
        per_rule["mcql"]["z"],
        marked=(sample["eta"], sample["lam"]),
        title=f"MCQ-L on-line: payoff after {threshold / 1e6:g} M updates",
    )
    if cs is not None:
        fig.colorbar(cs, ax=ax_c, shrink=0.8)
    sw = smoothing_window(trials)
    converged: dict[str, Any] = {}
    colors = {"standard": "tab:red", "qlambda": "tab:orange", "mcql": "tab:blue"}
    for rule in RULES:
        s = grid["rules"][rule]["sample"]
        log, max_steps = _sample_log(st, s)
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
            "updates": _converged_updates(log["payoff"], log["updates"], sw),
            "total_updates": int(cum[-1]) if len(cum) else 0,
        }
    ax_u.axvline(threshold, color="grey", lw=0.8, ls="--")
    ax_u.legend(fontsize=7, loc="lower right")
    ax_u.set_title(f"Fig. 5 sample curves against updates (smoothed over {sw} trials)", fontsize=9)
    save(fig, out / "figure_6.png")
    above = {r: per_rule[r]["above"] for r in RULES}
    order = [r for r in RULES if converged[r]["updates"] is not None]
    conv_text = ", ".join(f"{RULE_NAMES[r]} {_millions(converged[r]['updates'])} M" for r in RULES)
    holds = above["mcql"] > above["qlambda"] >= above["standard"]
    conv_ok = (
        len(order) == 3
        and converged["mcql"]["updates"] < converged["qlambda"]["updates"]
        and converged["mcql"]["updates"] < converged["standard"]["updates"]
    )
    verdict = (
        f"{'Holds' if holds else 'Does not hold'} here: after {threshold / 1e6:g} M updates, "
        + ", ".join(f"{RULE_NAMES[r]} {above[r]}/{per_rule[r]['robots']}" for r in RULES)
        + " robots average > 0.95 (paper: standard 0, Q(λ) 3, MCQ-L most); the sample curves "
        f"first exceed 0.95 at {conv_text} (MCQ-L fastest: {'yes' if conv_ok else 'no'}; paper: "
        "MCQ-L < 1 M, Q(λ) > 2 M, standard 4 M)."
    )
    ours = _md_table(
        [
            "rule",
            f"robots > 0.95 after {threshold / 1e6:g} M updates",
            "sample cell",
            "sample converged at (M updates)",
            "sample total updates (M)",
        ],
        [
            [
                RULE_NAMES[r],
                f"{above[r]}/{per_rule[r]['robots']}",
                f"η={converged[r]['eta']:g}, λ={converged[r]['lam']:g}",
                _fmt(converged[r]["updates"] / 1e6 if converged[r]["updates"] else None, 2),
                _fmt(converged[r]["total_updates"] / 1e6, 2),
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
    return _write(
        out,
        "figure_6",
        ExperimentResult(
            "figure_6",
            "Figure 6: payoff after 1.5 million updates (on-line)",
            _setting(st, "online") + f" Payoff after {threshold:g} updates: mean payoff of the "
            f"{window} trials ending at the trial where the cumulative updates reach it.",
            f"![figure_6.png](figure_6.png)\n\n{ours}",
            "\n".join(f"- {c}" for c in paper_data.CLAIMS["figure_6"]),
            verdict,
            holds and conv_ok,
            ["figure_6.png"],
            data,
        ),
    )


# -- Table 3 and Figure 7 --------------------------------------------------------------------


def _agent(st: Store, run_id: str) -> Any:
    import onlineq

    return onlineq.Agent.load(st.agent_path(run_id))


def table_3(store: Store | str | os.PathLike[str], out: str | os.PathLike[str]) -> ExperimentResult:
    """Table 3: the on-line MCQ-L robot (η = 2, λ = 0.25) tested without learning on new rooms."""
    import onlineq

    st, out = _store(store), Path(out)
    runs = _runs(st, dict(TABLE3_CELL))
    rooms = 100 if st.config.quick else paper_data.TABLE_3_ROOMS
    robots = []
    for r in runs:
        agent = _agent(st, r.run_id)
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
                "none" if row["temperature"] == 0 else f"{row['temperature']:g}",
                _fmt(row["payoff"]),
                str(row["goal"]),
                str(row["crash"]),
                str(row["timeout"]),
                f"{p['payoff']:.3f} / {p['goal']} / {p['crash']} / {p['timeout']}",
            ]
        )
    ours = _md_table(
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
            vals = [rb["rows"][k]["payoff"] for rb in robots]
            across.append(
                [
                    str(row["max_steps"]),
                    f"{row['temperature']:g}",
                    f"{np.mean(vals):.3f} [{min(vals):.3f}, {max(vals):.3f}]",
                ]
            )
        ours += f"\n\nAcross {len(robots)} robots (seeds):\n\n" + _md_table(
            ["max steps", "T", "mean payoff [min, max]"], across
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
    return _write(
        out,
        "table_3",
        ExperimentResult(
            "table_3",
            "Table 3: the best robot tested on new rooms",
            f"On-line MCQ-L, η = 2.0, λ = 0.25, {runs[0].config.trials} training rooms; tested "
            f"without learning on {rooms} new rooms (its seed's test-rooms stream), max trial "
            "length 100 / 200 / 500, greedy or T = 0.01.",
            ours,
            _md_table(
                ["max steps", "T", "payoff", "goal", "crash", "safe"],
                [
                    [
                        str(p["max_steps"]),
                        "none" if p["temperature"] == 0 else "0.01",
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


def _circle_world(world: Any) -> Any:
    from onlineq.config import CirclesConfig, WorldConfig

    d = world.model_dump(mode="json")
    d["room_size"] = 2.5 * world.room_size
    d["obstacles"] = CirclesConfig().model_dump(mode="json")
    return WorldConfig.model_validate(d)


def _first_goal(
    agent: Any, world: Any, seed: int, max_steps: int, tries: int = 50
) -> dict[str, Any]:
    import onlineq

    first = None
    for index in range(tries):
        traj = onlineq.trajectory(
            agent, world=world, seed=seed, index=index, temperature=0.0, max_steps=max_steps
        )
        traj["index"] = index
        if first is None:
            first = traj
        if traj["outcome"] == 1:
            return traj
    assert first is not None
    return first


def figure_7(
    store: Store | str | os.PathLike[str], out: str | os.PathLike[str]
) -> ExperimentResult:
    """Fig. 7: the Table 3 robot's trajectory in a training room and in the circle world."""
    import onlineq
    from onlineq.plots import draw_room

    st, out = _store(store), Path(out)
    run = _runs(st, dict(TABLE3_CELL))[0]
    agent = _agent(st, run.run_id)
    world = run.config.world
    circle = _circle_world(world)
    fig = new_figure(11, 5.5)
    axes = fig.subplots(1, 2)
    shown = {}
    outcome_names = {1: "goal", 2: "crash", 3: "timeout"}
    for ax, (label, w, steps) in zip(
        axes,
        [("training room", world, world.max_steps), ("circle world", circle, CIRCLE_STEPS)],
        strict=True,
    ):
        traj = _first_goal(agent, w, run.seed, steps)
        poses = np.asarray(traj["poses"])
        draw_room(
            ax,
            traj["room"],
            pose=tuple(poses[-1]) if len(poses) else None,
            robot_radius=w.robot_radius,
            goal_radius=w.goal_radius,
            trail=poses[:, :2] if len(poses) else None,
            title=f"{label}: test room {traj['index']}, {outcome_names.get(traj['outcome'])}"
            f" in {max(0, len(poses) - 1)} steps",
        )
        shown[label] = {
            "index": traj["index"],
            "outcome": traj["outcome"],
            "payoff": traj["payoff"],
            "steps": max(0, len(poses) - 1),
        }
    save(fig, out / "figure_7.png")
    rooms = 100 if st.config.quick else paper_data.TABLE_3_ROOMS
    ev = onlineq.evaluate(
        agent, rooms=rooms, max_steps=CIRCLE_STEPS, temperature=0.0, world=circle, seed=run.seed
    )
    ev_train = onlineq.evaluate(
        agent, rooms=rooms, max_steps=world.max_steps, temperature=0.0, world=world, seed=run.seed
    )
    rate, rate_train = ev.goal / rooms, ev_train.goal / rooms
    holds = rate_train >= 0.9 and rate >= 0.8 * rate_train
    verdict = (
        f"{'Holds' if holds else 'Does not hold'} here: the robot reaches the goal in "
        f"{rate_train:.0%} of {rooms} training-like rooms and {rate:.0%} of {rooms} circle-world "
        f"rooms (greedy, {CIRCLE_STEPS} steps there; 'holds' = at least 90 % in training rooms "
        "and at least 0.8 times that rate in circle rooms); the figure shows the first test "
        "room of each where it reaches the goal (index in the titles)."
    )
    data = {
        "run_id": run.run_id,
        "shown": shown,
        "circle_goal_rate": rate,
        "training_goal_rate": rate_train,
        "rooms": rooms,
        "circle": {"goal": ev.goal, "crash": ev.crash, "timeout": ev.timeout},
    }
    return _write(
        out,
        "figure_7",
        ExperimentResult(
            "figure_7",
            "Figure 7: trajectories in a training room and in the circle world",
            f"The Table 3 robot ({run.run_id}); circle world: room {circle.room_size:g} wide "
            "(2.5 times the training room), circular obstacles, no further training.",
            "![figure_7.png](figure_7.png)\n\n"
            + _md_table(
                ["world", "goal rate (greedy)", "shown room", "outcome", "steps"],
                [
                    [
                        k,
                        f"{(rate_train if k == 'training room' else rate):.0%} of {rooms}",
                        str(v["index"]),
                        str(outcome_names.get(v["outcome"])),
                        str(v["steps"]),
                    ]
                    for k, v in shown.items()
                ],
            ),
            "\n".join(f"- {c}" for c in paper_data.CLAIMS["figure_7"]),
            verdict,
            holds,
            ["figure_7.png"],
            data,
        ),
    )


# -- Figure 8 --------------------------------------------------------------------------------


def figure_8(
    store: Store | str | os.PathLike[str], out: str | os.PathLike[str]
) -> ExperimentResult:
    """Fig. 8: MCQ-L (η = 1, λ = 0.5) with γ = 0.99 and γ = 1.0, payoff and steps vs trials."""
    st, out = _store(store), Path(out)
    variants = [dict(FIG8_CELL), {**FIG8_CELL, "gamma": 1.0}]
    fig = new_figure(8, 4.5)
    ax = fig.subplots()
    rows = {}
    for cell, color in zip(variants, ("tab:blue", "tab:red"), strict=True):
        runs = _runs(st, cell)
        ss = [st.summary(r.run_id) for r in runs]
        log = st.log(runs[0].run_id)
        cfg = runs[0].config
        window = smoothing_window(cfg.trials)
        curves(
            ax,
            np.arange(len(log["payoff"])),
            log["payoff"],
            log["steps"],
            cfg.world.max_steps,
            window,
            label=f"γ = {cfg.gamma:g}",
            color=color,
        )
        rows[f"{cfg.gamma:g}"] = {
            "gamma": cfg.gamma,
            "run_ids": [s["run_id"] for s in ss],
            "final_payoff": _nanmean([_value(s) for s in ss]),
            "final_steps": _nanmean([s["final_steps"] for s in ss if s["final_steps"] is not None]),
            "timeouts_final": float(np.mean([s["timeouts_final"] for s in ss])),
            "final_window": ss[0]["final_window"],
        }
    ax.legend(fontsize=8, loc="center right")
    ax.set_title(
        f"MCQ-L on-line, η = 1.0, λ = 0.5 (smoothed over {window} trials; dotted: steps / max)",
        fontsize=9,
    )
    save(fig, out / "figure_8.png")
    d, u = rows["0.99"], rows["1"]
    holds = u["final_payoff"] < d["final_payoff"] and u["final_steps"] > d["final_steps"]
    verdict = (
        f"{'Holds' if holds else 'Does not hold'} here: over the final {d['final_window']} "
        f"trials γ = 1 gives payoff {_fmt(u['final_payoff'])} and {_fmt(u['final_steps'], 1)} "
        f"steps per trial, against {_fmt(d['final_payoff'])} and {_fmt(d['final_steps'], 1)} "
        "with γ = 0.99 (paper: the undiscounted robot is clearly worse, above all in steps)."
    )
    ours = _md_table(
        ["γ", "final payoff", "mean steps (final window)", "time-outs (final window)"],
        [
            [k, _fmt(v["final_payoff"]), _fmt(v["final_steps"], 1), _fmt(v["timeouts_final"], 1)]
            for k, v in rows.items()
        ],
    )
    return _write(
        out,
        "figure_8",
        ExperimentResult(
            "figure_8",
            "Figure 8: the effect of the discount factor γ",
            f"MCQ-L on-line, η = 1.0, λ = 0.5, γ = 0.99 and 1.0, {cfg.trials} trials.",
            f"![figure_8.png](figure_8.png)\n\n{ours}",
            "\n".join(f"- {c}" for c in paper_data.CLAIMS["figure_8"]),
            verdict,
            holds,
            ["figure_8.png"],
            {"variants": rows, "smoothing_window": window},
        ),
    )


# -- statistics beyond the paper -------------------------------------------------------------


def statistics(
    store: Store | str | os.PathLike[str], out: str | os.PathLike[str]
) -> ExperimentResult:
    """Measured comparisons: on-line vs replay per rule, MCQ-L and Q(λ) vs standard per mode."""
    st, out = _store(store), Path(out)
    grids = {m: _grid(st, m) for m in ("online", "replay")}
    comps: list[Comparison] = []
    for rule in RULES:
        comps.append(
            compare(
                f"on-line {RULE_NAMES[rule]}",
                _successes(grids["online"], rule),
                f"replay {RULE_NAMES[rule]}",
                _successes(grids["replay"], rule),
            )
        )
    pooled = {
        m: Rate(
            sum(_successes(grids[m], r).successes for r in RULES),
            sum(_successes(grids[m], r).n for r in RULES),
        )
        for m in grids
    }
    comps.append(
        compare("on-line (all rules)", pooled["online"], "replay (all rules)", pooled["replay"])
    )
    for mode in ("online", "replay"):
        for rule in ("mcql", "qlambda"):
            comps.append(
                compare(
                    f"{mode} {RULE_NAMES[rule]}",
                    _successes(grids[mode], rule),
                    f"{mode} Standard",
                    _successes(grids[mode], "standard"),
                )
            )
    rates = [
        [f"{m} {RULE_NAMES[r]}", _successes(grids[m], r).text()]
        for m in ("online", "replay")
        for r in RULES
    ]
    ours = (
        "Success rates (Wilson 95 % intervals):\n\n"
        + _md_table(["group", "successful"], rates)
        + "\n\nComparisons (difference of rates, Newcombe 95 % interval):\n\n"
        + "\n".join(f"- {c.text()}" for c in comps)
    )
    online_better = comps[3].verdict == "higher"
    beats = [c for c in comps[4:] if c.verdict == "higher"]
    verdict = (
        f"On-line vs replay over all rules: {comps[3].diff:+.2f} "
        f"[{comps[3].ci[0]:+.2f}, {comps[3].ci[1]:+.2f}] "
        f"({'on-line measurably more robust' if online_better else 'no clear difference'}); "
        f"{len(beats)} of 4 rule-vs-standard comparisons show a clear advantage over standard."
    )
    n_per = pooled["online"].n // len(RULES)
    data = {
        "seeds": st.config.seeds,
        "robots_per_rule_and_mode": n_per,
        "comparisons": [
            {
                "a": c.label_a,
                "b": c.label_b,
                "a_successes": c.a.successes,
                "a_n": c.a.n,
                "b_successes": c.b.successes,
                "b_n": c.b.n,
                "diff": c.diff,
                "ci95": list(c.ci),
                "verdict": c.verdict,
            }
            for c in comps
        ],
    }
    return _write(
        out,
        "statistics",
        ExperimentResult(
            "statistics",
            "Beyond the paper: measured comparisons",
            f"{st.config.seeds} seed(s) per cell, {n_per} robots per rule and mode. A rate is "
            "the fraction of robots with final payoff > 0.95; with one seed the robots differ "
            "by (η, λ), so a rate measures robustness to the parameters.",
            ours,
            "- On-line is more robust than replay (§6.2).\n- MCQ-L and Q(λ) beat standard "
            "Q-learning (§6.3). The paper states these from one robot per cell, without "
            "intervals.",
            verdict,
            online_better and len(beats) >= 2,
            [],
            data,
        ),
    )


# -- the whole paper -------------------------------------------------------------------------

ExperimentFn = Callable[[Store | str | os.PathLike[str], str | os.PathLike[str]], ExperimentResult]

EXPERIMENT_FUNCTIONS: dict[str, ExperimentFn] = {
    "figure_4": figure_4,
    "figure_5": figure_5,
    "table_1": table_1,
    "table_2": table_2,
    "figure_6": figure_6,
    "table_3": table_3,
    "figure_7": figure_7,
    "figure_8": figure_8,
}
assert tuple(EXPERIMENT_FUNCTIONS) == EXPERIMENTS


def _setting(st: Store, mode: str) -> str:
    base = st.config.run_base()
    etas, lams = _axes(st)
    return (
        f"{'Backward replay' if mode == 'replay' else 'On-line'} updates; η ∈ "
        f"{{{', '.join(f'{e:g}' for e in etas)}}} × λ ∈ {{{', '.join(f'{v:g}' for v in lams)}}}"
        f" for each rule; {base.trials} trials per robot, T {base.t_start:g} → {base.t_end:g} "
        f"over {base.t_trials} trials, γ = {base.gamma:g}, {base.world.max_steps}-step trials; "
        f"{st.config.seeds} seed(s) per cell; final payoff over the last "
        f"{min(10_000, max(1, base.trials // 5))} trials."
    )


def run_experiments(
    store: Store | str | os.PathLike[str],
    out: str | os.PathLike[str],
    names: list[str] | None = None,
) -> list[ExperimentResult]:
    """Runs the named experiment functions (default: every one whose runs the store holds).

    With `names` None, experiments whose runs are missing are skipped; named ones raise. The
    statistics section is added when both grids are present.
    """
    st = _store(store)
    wanted = names if names is not None else st.config.experiment_names
    unknown = [n for n in wanted if n not in EXPERIMENT_FUNCTIONS and n != "statistics"]
    if unknown:
        raise ValueError(
            f"unknown experiment(s) {', '.join(unknown)}; known: {', '.join(EXPERIMENTS)}"
        )
    results = []
    for name in wanted:
        fn = statistics if name == "statistics" else EXPERIMENT_FUNCTIONS[name]
        results.append(fn(st, out))
    if names is None and {"figure_4", "figure_5"} <= set(wanted):
        results.append(statistics(st, out))
    return results


def paper_sweep(quick: bool = False, seeds: int = 1) -> SweepConfig:
    """The sweep of every paper experiment (the union of their runs: 217 per seed, 57 quick)."""
    return SweepConfig(
        name="paper-quick" if quick else "paper",
        experiments=list(EXPERIMENTS),
        quick=quick,
        seeds=seeds,
    )


def reproduce(
    out: str | os.PathLike[str],
    quick: bool = False,
    seeds: int = 1,
    backend: str = "local",
    workers: int | None = None,
    address: str | None = None,
    progress: bool = True,
) -> Path:
    """Runs every experiment of the paper as one sweep into ``out/store``, then the report.

    Returns the path of ``report.md``. Re-running resumes: complete runs are kept.
    """
    from onlineq.report import write_report

    from .runner import run_sweep

    t0 = time.perf_counter()
    out = Path(out)
    cfg = paper_sweep(quick=quick, seeds=seeds)
    report = run_sweep(
        cfg, out / "store", backend=backend, workers=workers, address=address, progress=progress
    )
    for line in report.lines():
        print(line, flush=True)
    return write_report(out / "store", out, wall_time=time.perf_counter() - t0)
