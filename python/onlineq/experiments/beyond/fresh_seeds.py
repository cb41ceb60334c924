"""The fresh-seed check of the calibration's choice (issue 31, point 5): the chosen world's O1 and
O2, measured exactly as the calibration study measures them (`analysis.observables`), on robots
whose seeds neither the calibration nor the results used.

The calibration picked the best of noisy candidates on 10 seeds, so its chosen world's numbers
are expected to be optimistic (regression to the mean). Three sets of robots of the same world
(the calibrated one: v0.2 = today's default "paper", a point robot in a 15 × 15 room), each the
six on-line runs per seed (the three rules at (η, λ) = (2, 0.25) and (1, 0.5)), 50,000 trials,
`SEEDS` replicates:

- ``calibration``: the calibration study's own cells of the chosen point (``world = "v0.1"``
  with ``world.robot_radius = 0``, ``world.room_size = 15``), so its own seeds: the runs it chose
  on, trained again (bit for bit, same cell and replicate);
- ``results``: the paper experiments' cells (Fig. 5's on-line runs, no world key), so the seeds
  of docs/results.md;
- ``fresh``: the same world named by its frozen preset (``world = "v0.2"``), a cell no other
  study declares. Every sweep derives a run's seed from the base seed (0, `TrainConfig`'s
  default: `reproduce` has no other), the cell and the replicate (`sweeps.spec.derive_seed`,
  BLAKE2b), so these cells give seeds no other study's run has; tests/experiments/
  test_fresh_seeds.py checks it against every registered experiment's runs.

Per set: O1 (`observables.one_seed`), O2's crash and time-out rates and the goal rate of the Table
3 robot (`observables.table3_robot`: frozen, greedy, 200 steps, 1,000 test rooms of its seed),
the score, each the mean over seeds with its 95 % interval (`stats.INTERVAL_METHOD`), and the
per-robot values (a strip plot: Table 3's robots are bimodal, which a mean hides). Beside them,
the numbers the calibration recorded (docs/calibration.md §4, percentile bootstrap) and the
results' Table 3 (docs/results.md).

**Verdict rule** (written before the runs): per observable, the fresh seeds' interval *matches*
if it lies inside the calibration's tolerance band (target ± tolerance: 53.3 ± 5.33 steps,
0.5 ± 1 % crashes, 1.5 ± 2 % time-outs; docs/calibration.md §1), *misses* if it lies wholly
outside it, and is *inconclusive* otherwise. The choice "holds on fresh seeds" if all three
match, "does not hold" if any misses, "inconclusive" otherwise; "not judged" with fewer than
`verdicts.MIN_JUDGED_SEEDS` seeds. Descriptive, not judged: fresh − calibration per observable
(Welch's t interval, the sets are not paired).

# References
Rummery & Niranjan (1994), §5.1-5.2 (the task), Table 2 (trial lengths), Table 3 (failure mix).
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from onlineq import paper_data
from onlineq.config import V0_2_CHANGES
from onlineq.experiments.analysis.experiment_result import (
    ExperimentResult,
    StoreLike,
    md_table,
    open_store,
    write_result,
)
from onlineq.experiments.analysis.observables import (
    CALIBRATION_CELLS,
    RULES,
    TABLE3_ETA_LAM,
    TARGETS,
    TEST_STEPS,
    by_replicate,
    per_seed,
    score,
)
from onlineq.experiments.analysis.stats import (
    INTERVAL_METHOD,
    Estimate,
    mean_over_seeds,
    seed_bootstrap,
)
from onlineq.experiments.analysis.verdicts import MIN_JUDGED_SEEDS
from onlineq.experiments.sweeps.registry import Runs, experiment

__all__ = [
    "GROUPS",
    "OBSERVABLES",
    "RECORDED",
    "SEEDS",
    "fresh_seeds",
    "group_cells",
    "match",
    "redraw",
    "verdict",
]

NAME = "fresh_seeds"
TITLE = "The calibration's choice on fresh seeds: O1 and O2 re-measured (issue 31)"
SEEDS = 10
"""Replicates per cell: the calibration's finalists had 10 (`FINALIST_SEEDS`), the results 10."""
GROUPS: dict[str, dict[str, Any]] = {
    "calibration": {"world": "v0.1", **{f"world.{k}": v for k, v in V0_2_CHANGES.items()}},
    "results": {},
    "fresh": {"world": "v0.2"},
}
"""The three sets of robots (module docstring) as the keys their cells add to (mode, rule, η,
λ): the calibration's chosen point (v0.1 + v0.2's changes, as `calibration.STAGE_2` spelled it),
the paper experiments' cells, and the frozen preset by name."""
FIRST_SEEDS = {"calibration": SEEDS, "results": SEEDS}
"""The sets of seeds used before: only their first `SEEDS` replicates are theirs (a sweep with
``--seeds`` above 10 adds fresh seeds; their extra replicates are left out)."""
LABELS = {
    "calibration": "calibration's seeds",
    "results": "results' seeds",
    "fresh": "fresh seeds",
}
RECORDED: dict[str, dict[str, Any]] = {
    "calibration": {
        "source": "docs/calibration.md §4 (10 seeds, 95 % percentile bootstrap)",
        "length": (56.8, 56.5, 57.1),
        "crash": (0.0, 0.0, 0.0),
        "timeout": (1.5, 0.9, 2.3),
        "score": (1.15, 1.12, 1.56),
    },
    "results": {
        "source": "docs/results.md, Table 3 (10 seeds, 95 % percentile bootstrap)",
        "goal": (95.8, 92.9, 98.3),
        "crash": (0.0, 0.0, 0.0),
        "timeout": (4.2, 1.7, 7.1),
    },
}
"""What the calibration and the results recorded for the chosen world (% for rates)."""
OBSERVABLES = ("length", "crash", "timeout")
"""The scored observables: O1, O2's crash and time-out rates."""
_TOL = {
    "length": (TARGETS.length, TARGETS.length * TARGETS.tol_length),
    "crash": (TARGETS.crash, TARGETS.tol_crash),
    "timeout": (TARGETS.timeout, TARGETS.tol_timeout),
}


def group_cells(group: str, etas_lams: Sequence[tuple[float, float]]) -> list[dict[str, Any]]:
    """The on-line cells of one set of robots, the three rules at each (η, λ)."""
    pin = GROUPS[group]
    return [
        {**pin, "mode": "online", "rule": r, "eta": eta, "lam": lam}
        for eta, lam in etas_lams
        for r in RULES
    ]


RUNS = Runs(
    full=tuple(c for g in GROUPS for c in group_cells(g, CALIBRATION_CELLS)),
    quick=tuple(c for g in GROUPS for c in group_cells(g, (TABLE3_ETA_LAM,))),
    seeds=SEEDS,
)


# -- measuring --------------------------------------------------------------------------------


def _records(st: Any, group: str, quick: bool, rooms: int) -> list[dict[str, Any]]:
    """One record per robot (seed) of a set: O1, the Table 3 robot's outcome rates and anatomy."""
    cal = (TABLE3_ETA_LAM,) if quick else CALIBRATION_CELLS
    robot = {**GROUPS[group], "mode": "online", "rule": "mcql"}
    robot["eta"], robot["lam"] = TABLE3_ETA_LAM
    seeds, train, t3 = per_seed(st, group_cells(group, cal), [], robot, rooms)
    runs = by_replicate(st, robot)
    out = []
    for s, tr, t in zip(seeds, train, t3, strict=True):
        if s >= FIRST_SEEDS.get(group, math.inf):
            continue
        out.append({"replicate": s, "seed": runs[s].seed, "length": tr["length"], **t})
    return out


def _estimates(recs: Sequence[dict[str, Any]]) -> dict[str, Estimate]:
    """Mean over seeds with its interval per observable, and the score of the means (as the
    calibration study computes it)."""
    est = {k: mean_over_seeds([r[k] for r in recs]) for k in (*OBSERVABLES, "goal")}
    est["score"] = seed_bootstrap(
        [[r[k] for r in recs] for k in OBSERVABLES],
        lambda a, b, c, axis: score(
            np.mean(a, axis=axis), np.mean(b, axis=axis), np.mean(c, axis=axis)
        ),
    )
    return est


def match(e: Estimate, key: str) -> str:
    """The rule of the module docstring for one observable: matches / misses / inconclusive /
    not judged."""
    target, tol = _TOL[key]
    lo, hi = e.lo, e.hi
    if e.n < MIN_JUDGED_SEEDS or not (math.isfinite(lo) and math.isfinite(hi)):
        return "not judged"
    if target - tol <= lo and hi <= target + tol:
        return "matches"
    if hi < target - tol or lo > target + tol:
        return "misses"
    return "inconclusive"


def verdict(matches: Sequence[str]) -> tuple[str, bool | None]:
    """The overall verdict from the observables' `match` words."""
    if "not judged" in matches:
        return "not judged", None
    if all(m == "matches" for m in matches):
        return "holds", True
    if "misses" in matches:
        return "does not hold", False
    return "inconclusive", None


def _welch(a: Sequence[float], b: Sequence[float]) -> tuple[float, float, float]:
    """mean(a) − mean(b) with Welch's 95 % t interval (NaN bounds when it has none)."""
    from scipy.stats import ttest_ind

    d = float(np.mean(a) - np.mean(b))
    if len(a) < 2 or len(b) < 2 or (np.ptp(a) == 0 and np.ptp(b) == 0):
        return d, math.nan, math.nan
    ci = ttest_ind(a, b, equal_var=False).confidence_interval(0.95)
    return d, float(ci.low), float(ci.high)


# -- the figure -------------------------------------------------------------------------------

_PANELS = (
    ("length", "O1: trial length (steps)", 1.0),
    ("goal", "Table 3 robot: goals (% of rooms)", 100.0),
    ("crash", "O2: crashes (% of rooms)", 100.0),
    ("timeout", "O2: time-outs (% of rooms)", 100.0),
)


def _band(key: str) -> tuple[float, float] | None:
    if key == "goal":
        return None
    target, tol = _TOL[key]
    scale = 1.0 if key == "length" else 100.0
    return scale * target, scale * tol


def draw(records: dict[str, list[dict[str, Any]]], png: Path) -> Path:
    """The strip plot: one dot per robot (seed) per set and observable, the mean with its 95 %
    interval beside, the target ± tolerance band in green."""
    from onlineq.plots import new_figure, save

    groups = [g for g in GROUPS if records.get(g)]
    fig = new_figure(12, 3.6)
    axes = fig.subplots(1, len(_PANELS))
    jitter = np.random.default_rng(0)
    for ax, (key, title, scale) in zip(axes, _PANELS, strict=True):
        band = _band(key)
        if band is not None:
            ax.axhspan(band[0] - band[1], band[0] + band[1], color="tab:green", alpha=0.15)
            ax.axhline(band[0], color="tab:green", lw=1.0)
        else:
            ax.axhline(100 * (1 - TARGETS.crash - TARGETS.timeout), color="tab:green", lw=1.0)
        for i, g in enumerate(groups):
            ys = scale * np.array([r[key] for r in records[g]])
            xs = i + jitter.uniform(-0.12, 0.12, len(ys))
            ax.plot(xs, ys, "o", ms=4.5, alpha=0.75, color=f"C{i}", mec="black", mew=0.4)
            e = mean_over_seeds(list(ys))
            ax.plot([i + 0.28] * 2, [e.lo, e.hi], "-", color="black", lw=1.4)
            ax.plot([i + 0.28], [e.value], "_", color="black", ms=12, mew=2)
        ax.set_xticks(range(len(groups)))
        ax.set_xticklabels([LABELS[g].replace(" ", "\n", 1) for g in groups], fontsize=8)
        ax.set_xlim(-0.5, len(groups) - 0.4)
        ax.set_title(title, fontsize=9)
        ax.grid(axis="y", alpha=0.3)
        ax.tick_params(axis="y", labelsize=8)
    fig.suptitle(
        "The calibrated world (v0.2) on three sets of seeds: one dot per robot; black: mean and "
        f"95 % interval ({INTERVAL_METHOD});\ngreen: the calibration's target ± tolerance "
        "(goals: the paper's 98 %)",
        fontsize=9,
    )
    return save(fig, png)


def redraw(json_path: str | os.PathLike[str], png: str | os.PathLike[str]) -> Path:
    """The figure again from the experiment's JSON (``fresh_seeds.json``, or the copy under
    docs/data/): its per-robot records are all the figure needs."""
    data = json.loads(Path(json_path).read_text())
    return draw(data["records"], Path(png))


# -- the experiment ---------------------------------------------------------------------------


def _cell_text(e: Estimate, key: str) -> str:
    return e.text(2 if key == "score" else 1, 1.0 if key in ("length", "score") else 100.0)


def _recorded_text(group: str, key: str) -> str:
    rec = RECORDED.get(group, {}).get(key)
    d = 2 if key == "score" else 1
    return "—" if rec is None else f"{rec[0]:.{d}f} [{rec[1]:.{d}f}, {rec[2]:.{d}f}]"


def _tables(est: dict[str, dict[str, Estimate]], judged: dict[str, str]) -> str:
    keys = ("length", "crash", "timeout", "goal", "score")
    head = ["robots", "seeds", "O1 trial length", "O2 crash %", "O2 time-out %", "goal %", "score"]
    rows = []
    for g in GROUPS:
        if g in RECORDED:
            rows.append([f"{LABELS[g]}, as recorded", "10", *(_recorded_text(g, k) for k in keys)])
        if g in est:
            rows.append(
                [
                    f"{LABELS[g]}, measured here",
                    str(est[g]["length"].n),
                    *(_cell_text(est[g][k], k) for k in keys),
                ]
            )
    target = [
        "target ± tolerance (§1)",
        "",
        f"{TARGETS.length:.1f} ± {TARGETS.length * TARGETS.tol_length:.1f}",
        f"{100 * TARGETS.crash:.1f} ± {100 * TARGETS.tol_crash:.1f}",
        f"{100 * TARGETS.timeout:.1f} ± {100 * TARGETS.tol_timeout:.1f}",
        f"{100 * (1 - TARGETS.crash - TARGETS.timeout):.1f} (Table 3)",
        "0",
    ]
    rule = ["fresh seeds: the rule", "", *(judged.get(k, "—") for k in OBSERVABLES), "", ""]
    return md_table(head, [*rows, target, rule])


def _diffs(records: dict[str, list[dict[str, Any]]]) -> tuple[str, dict[str, Any]]:
    if not (records.get("fresh") and records.get("calibration")):
        return "", {}
    rows, data = [], {}
    for key in (*OBSERVABLES, "goal"):
        scale = 1.0 if key == "length" else 100.0
        a = [scale * r[key] for r in records["fresh"]]
        b = [scale * r[key] for r in records["calibration"]]
        d, lo, hi = _welch(a, b)
        data[key] = {"value": d, "ci95": [lo, hi], "method": "Welch t"}
        text = (
            f"{d:+.2f} [{lo:+.2f}, {hi:+.2f}]" if math.isfinite(lo) else f"{d:+.2f} [no interval]"
        )
        rows.append([key.replace("length", "O1 trial length"), text])
    table = md_table(["fresh − calibration's seeds (descriptive)", "Welch 95 % interval"], rows)
    return table, data


def _per_robot(records: dict[str, list[dict[str, Any]]]) -> str:
    rows = [
        [
            LABELS[g],
            str(r["replicate"]),
            str(r["seed"]),
            f"{r['length']:.1f}",
            f"{100 * r['goal']:.1f}",
            f"{100 * r['crash']:.1f}",
            f"{100 * r['timeout']:.1f}",
            f"{100 * r['loop']:.1f}",
        ]
        for g in GROUPS
        for r in records.get(g, [])
    ]
    head = ["robots", "replicate", "run seed", "O1", "goal %", "crash %", "time-out %", "loop %"]
    return md_table(head, rows)


@experiment(NAME, TITLE, group="calibration", runs=RUNS, paper=RECORDED)
def fresh_seeds(store: StoreLike, out: str | os.PathLike[str]) -> ExperimentResult:
    """The chosen world's O1 and O2 on the calibration's, the results' and fresh seeds."""
    st, out = open_store(store), Path(out)
    quick = st.config.quick
    rooms = 100 if quick else paper_data.TABLE_3_ROOMS
    records = {g: _records(st, g, quick, rooms) for g in GROUPS}
    est = {g: _estimates(r) for g, r in records.items() if r}
    judged = {k: match(est["fresh"][k], k) for k in OBSERVABLES} if "fresh" in est else {}
    word, holds = verdict(list(judged.values()) or ["not judged"])
    png = f"{NAME}.png"
    draw(records, out / png)
    diffs, diff_data = _diffs(records)
    f = est.get("fresh", {})
    text = (
        f"{word}: on {f['length'].n if f else 0} fresh seeds O1 = "
        f"{_cell_text(f['length'], 'length') if f else '—'} steps ({judged.get('length')}), "
        f"crashes {_cell_text(f['crash'], 'crash') if f else '—'} % ({judged.get('crash')}), "
        f"time-outs {_cell_text(f['timeout'], 'timeout') if f else '—'} % "
        f"({judged.get('timeout')}); the calibration recorded 56.8 steps, 0.0 % and 1.5 %."
    )
    setting = (
        f"The calibrated world (v0.2) on three sets of robots, each the six on-line runs per seed "
        f"(three rules at (η, λ) = {', '.join(str(c) for c in (CALIBRATION_CELLS))}), "
        f"{st.config.run_base().trials} trials, ≥ {SEEDS} seeds; the Table 3 robot frozen, greedy, "
        f"{TEST_STEPS} steps, on {rooms} test rooms of its seed. Intervals: 95 %, "
        f"{INTERVAL_METHOD}. The rule: the module docstring."
    )
    ours = (
        f"![{png}]({png})\n\n{_tables(est, judged)}\n\n{diffs}\n\nEvery robot:\n\n"
        f"{_per_robot(records)}"
    )
    paper = (
        "Table 3 (200 steps, greedy): 980 goals, 5 crashes, 15 time-outs of 1,000 rooms; Table 2's "
        f"trial lengths 57.8 / 52.6 / 49.6 (mean {TARGETS.length:.1f})."
    )
    data = {
        "verdict": word,
        "records": records,
        "estimates": {g: {k: e.as_dict() for k, e in es.items()} for g, es in est.items()},
        "recorded": RECORDED,
        "judged": judged,
        "fresh_minus_calibration": diff_data,
        "cells": {g: group_cells(g, CALIBRATION_CELLS) for g in GROUPS},
    }
    return write_result(
        out, NAME, ExperimentResult(NAME, TITLE, setting, ours, paper, text, holds, [png], data)
    )
