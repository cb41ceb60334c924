"""The paper's findings as measures: each a difference Δ with a 95 % interval and a verdict.

The list (`FINDINGS`), the verdict rule (`judge`) and the measures (`measure_findings`,
`measure_replay_findings`) of the findings table; the `findings` experiment (paper/) draws and
writes them, and the robustness study (beyond/) measures them per world. The rules are fixed in
docs/results.md, "How each finding is judged".

Every finding is a quantity Δ whose sign the paper claims. Grid comparisons are paired by
(η, λ) cell: Δ is the mean over cells of the per-cell difference of the means over seeds, and its
interval comes from resampling replicate indices (`stats.paired_by_cell`, SciPy's bootstrap).
Robot-level findings (Table 3, Figs. 7-8) take one number per seed and resample seeds
(`stats.seed_bootstrap`). The verdict: *holds* if the interval lies on the paper's side of 0,
*does not hold* if it lies on the other side or within ± the finding's margin, else
*inconclusive*; with fewer than `MIN_SEEDS` seeds nothing is judged.

`measure_findings(store, world=None)` computes them from a store; `world` selects the cells
pinned to a world preset (``{"world": name, ...}``), which is how the robustness table reuses it.

# References
Rummery & Niranjan (1994), Tables 1-3, Figs. 4-8, §5.3-§6.3.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from onlineq import paper_data
from onlineq.experiments.analysis import verdicts
from onlineq.experiments.analysis.cells import (
    CIRCLE_STEPS,
    FIG6_UPDATES,
    FIG6_WINDOW,
    FIG8_CELL,
    TABLE3_CELL,
    circle_world,
    payoff_at_updates,
)
from onlineq.experiments.analysis.experiment_result import (
    find_runs,
)
from onlineq.experiments.analysis.grids import RULES, axes, grid_cell
from onlineq.experiments.analysis.stats import (
    INTERVAL_METHOD,
    MIN_JUDGED_SEEDS,
    PERCENTILE,
    Estimate,
    mean_over_seeds,
    paired_by_cell,
    seed_bootstrap,
)
from onlineq.experiments.sweeps.job import SUCCESS_THRESHOLD
from onlineq.experiments.sweeps.spec import FULL_TRIALS

__all__ = [
    "FAMILY",
    "FINDINGS",
    "MIN_SEEDS",
    "REPLAY_KEYS",
    "Finding",
    "World",
    "judge",
    "judge_findings",
    "measure_findings",
    "measure_replay_findings",
]

MIN_SEEDS = MIN_JUDGED_SEEDS
"""Fewer seeds than this: the findings are shown, not judged (`verdicts`)."""


@dataclass(frozen=True)
class Finding:
    """One of the paper's findings: what Δ is, the sign the paper claims, the margin."""

    key: str
    claim: str
    quantity: str
    sign: int
    """+1: the paper claims Δ > 0; −1: Δ < 0."""
    margin: float
    unit: str = ""


FINDINGS: tuple[Finding, ...] = (
    Finding(
        "1", "replay: MCQ-L beats standard (Table 1)", "success rate MCQ-L − standard", 1, 0.05
    ),
    Finding("2", "replay: Q(λ) beats standard (Table 1)", "success rate Q(λ) − standard", 1, 0.05),
    Finding(
        "3", "on-line: MCQ-L beats standard (Table 2)", "success rate MCQ-L − standard", 1, 0.05
    ),
    Finding("4", "on-line: Q(λ) beats standard (Table 2)", "success rate Q(λ) − standard", 1, 0.05),
    Finding("5", "on-line: MCQ-L is the best rule (Table 2)", "success rate MCQ-L − Q(λ)", 1, 0.05),
    Finding(
        "6", "on-line is more robust than replay (§6.2)", "success rate on-line − replay", 1, 0.05
    ),
    Finding("6a", "… with standard Q-learning", "success rate on-line − replay, standard", 1, 0.05),
    Finding("6b", "… with Q(λ)", "success rate on-line − replay, Q(λ)", 1, 0.05),
    Finding("6c", "… with MCQ-L", "success rate on-line − replay, MCQ-L", 1, 0.05),
    Finding(
        "7",
        "on-line is less sensitive to η and λ (Figs. 4-5)",
        "s.d. over cells of the final payoff, replay − on-line",
        1,
        0.01,
    ),
    Finding(
        "8",
        "MCQ-L converges in fewer updates than Q(λ) (Fig. 6)",
        "rate above 0.95 at 1.5 M updates, MCQ-L − Q(λ)",
        1,
        0.05,
    ),
    Finding(
        "9",
        "Q(λ) converges in fewer updates than standard (Fig. 6)",
        "rate above 0.95 at 1.5 M updates, Q(λ) − standard",
        1,
        0.05,
    ),
    Finding(
        "10",
        "MCQ-L takes fewer updates than Q(λ) (Table 2)",
        "total updates, MCQ-L − Q(λ)",
        -1,
        0.1,
        " M",
    ),
    Finding(
        "11",
        "Q(λ) takes fewer updates than standard (Table 2)",
        "total updates, Q(λ) − standard",
        -1,
        0.1,
        " M",
    ),
    Finding(
        "12",
        "the Table 3 robot reaches the goal in ≥ 95 % of new rooms (calibrated on)",
        "goal rate − 0.95 (frozen, greedy, 200 steps)",
        1,
        0.01,
    ),
    Finding(
        "13",
        "a little exploration helps the trained robot (Table 3)",
        "mean payoff at T = 0.01 − greedy (200 steps, same rooms)",
        1,
        0.002,
    ),
    Finding(
        "14",
        "time-outs fall from 100 to 200 steps (Table 3)",
        "time-out rate at 100 − at 200 steps (greedy)",
        1,
        0.002,
    ),
    Finding(
        "15",
        "the robot generalises to the circle world (Fig. 7)",
        "goal rate circle / training-like − 0.8",
        1,
        0.05,
    ),
    Finding(
        "16",
        "γ = 1 gives longer trials than γ = 0.99 (Fig. 8)",
        "mean steps per trial, γ = 1 − 0.99",
        1,
        2.0,
        " steps",
    ),
    Finding(
        "17",
        "γ = 1 gives a lower payoff than γ = 0.99 (Fig. 8)",
        "final payoff, γ = 1 − 0.99",
        -1,
        0.005,
    ),
)
"""The findings of docs/results.md, in its order."""


def judge(est: Estimate, sign: int, margin: float, seeds: int) -> str:
    """The verdict of a finding: `verdicts.judge` on the claim of its `sign` (the one rule and
    degenerate-case policy of every verdict), with `seeds` the seeds it was measured on."""
    return _claim(est, sign, margin, seeds).verdict()


def _claim(est: Estimate, sign: int, margin: float, seeds: int) -> verdicts.Claim:
    from dataclasses import replace

    return verdicts.Claim(
        replace(est, n=min(est.n, seeds)), ">" if sign > 0 else "<", margin, min_seeds=MIN_SEEDS
    )


FAMILY = "paper findings"
"""The family of the findings table (Holm, docs/results.md "The revised verdict rules")."""


def judge_findings(
    findings: list[Finding],
    est: dict[str, Estimate],
    old: dict[str, Estimate],
    seeds: dict[str, int],
) -> list[dict[str, Any]]:
    """The findings as one family: per finding its estimate (`INTERVAL_METHOD`), the verdict by
    the revised rule, unadjusted and Holm-adjusted over the family, the p-values, and the old
    verdict (the rule of 2026-12-15 on the percentile bootstrap `old`, as published)."""
    claims = [_claim(est[f.key], f.sign, f.margin, seeds[f.key]) for f in findings]
    family = verdicts.judge_family(claims)
    return [
        {
            "finding": f,
            "estimate": est[f.key],
            "seeds": seeds[f.key],
            **j,
            "old_estimate": old[f.key],
            "old_verdict": _old_verdict(old[f.key], f, seeds[f.key]),
        }
        for f, j in zip(findings, family, strict=True)
    ]


def _old_verdict(e: Estimate, f: Finding, seeds: int) -> str:
    c = _claim(e, f.sign, f.margin, seeds)
    return verdicts.judge_preregistered(c.estimate, c.claim, c.margin, MIN_SEEDS)


# -- the data -----------------------------------------------------------------------------------


World = str | dict[str, Any] | None
"""Where the findings are measured: None (the sweep's own cells), a preset name (cells pinned to
it, ``{"world": name}``) or the pinning cell keys themselves (``{"world": "v0.1",
"world.room_size": 15.0}``)."""


def _pin(world: World) -> dict[str, Any]:
    """The cell keys that pin `world` (none for the sweep's own cells)."""
    return {} if world is None else {"world": world} if isinstance(world, str) else dict(world)


def _pinned(cell: dict[str, Any], world: World) -> dict[str, Any]:
    return {**_pin(world), **cell}


def _replicates(st: Any, cell: dict[str, Any]) -> list[Any]:
    return sorted(find_runs(st, cell), key=lambda r: r.replicate)


def _grid(st: Any, mode: str, rule: str, world: World, fig6: bool) -> dict[str, np.ndarray]:
    """(cells, seeds) arrays of one rule's grid: success, final payoff, updates, and (on-line)
    whether the payoff at 1.5 M updates exceeds the threshold (Fig. 6)."""
    etas, lams = axes(st)
    cells = [_pinned(grid_cell(mode, rule, e, lam), world) for lam in lams for e in etas]
    runs = [_replicates(st, c) for c in cells]
    n = min(len(r) for r in runs)
    scale = st.config.run_base().trials / FULL_TRIALS
    out = {k: np.full((len(cells), n), np.nan) for k in ("success", "payoff", "updates", "above")}
    for i, rr in enumerate(runs):
        for s, r in enumerate(rr[:n]):
            sm = st.summary(r.run_id)
            out["success"][i, s] = float(bool(sm["successful"]))
            fp = sm["final_payoff"]
            out["payoff"][i, s] = math.nan if fp is None else float(fp)
            out["updates"][i, s] = sm["total_updates"] / 1e6
            if fig6:
                log = st.log(r.run_id)
                v, _, _ = payoff_at_updates(
                    log["payoff"],
                    log["updates"],
                    FIG6_UPDATES * scale,
                    max(1, round(FIG6_WINDOW * scale)),
                )
                out["above"][i, s] = float(math.isfinite(v) and v > SUCCESS_THRESHOLD)
    return out


def _spread_difference(
    replay: list[np.ndarray], online: list[np.ndarray], method: str = INTERVAL_METHOD
) -> Estimate:
    """s.d. over the cells of all rules of the cell-mean final payoff, replay − on-line."""
    from onlineq.experiments.analysis.stats import replicate_bootstrap

    a, b = np.vstack(replay), np.vstack(online)
    n = min(a.shape[1], b.shape[1])

    def spread(x: np.ndarray) -> float:
        m = np.array([np.nanmean(row) if np.isfinite(row).any() else np.nan for row in x])
        m = m[np.isfinite(m)]
        return float(np.std(m)) if m.size > 1 else math.nan

    return replicate_bootstrap(n, lambda i: spread(a[:, i]) - spread(b[:, i]), method)


def _learning_test(agent: Any, world: Any, seed: int, rooms: int, max_steps: int) -> dict[str, Any]:
    """The robot still learning on-line (greedy, its own rule and η) in its seed's test rooms: the
    same rooms as `onlineq.evaluate` (stream "test-rooms"), one trial each, weights carried on."""
    from onlineq import _core
    from onlineq.config import world_from

    w = world_from(world, max_steps)
    core = _core.World(w.to_core_json(), int(seed), "test-rooms")
    outcomes = np.zeros(rooms, dtype=np.uint8)
    payoff = np.zeros(rooms)
    for k in range(rooms):
        if k > 0:
            core.reset()
        a = agent.begin(core.observe(), temperature=0.0)
        while True:
            code, r = core.step(a)
            if code != 0:
                agent.end(r)
                outcomes[k], payoff[k] = code, r
                break
            a = agent.step(r, core.observe(), temperature=0.0)
    return {
        "goal": float(np.mean(outcomes == 1)),
        "crash": float(np.mean(outcomes == 2)),
        "timeout": float(np.mean(outcomes == 3)),
        "payoff": float(np.mean(payoff)),
    }


def _robot_tests(st: Any, run: Any, rooms: int, learning: bool) -> dict[str, Any]:
    """One Table 3 robot: frozen at 100 / 200 steps greedy, 200 steps T = 0.01, the circle world
    (Fig. 7), and (if `learning`) still learning on-line in the same 200-step rooms."""
    import onlineq

    agent = onlineq.Agent.load(st.agent_path(run.run_id))
    world = run.config.world

    def ev(steps: int, t: float, w: Any = world) -> Any:
        return onlineq.evaluate(
            agent, rooms=rooms, max_steps=steps, temperature=t, world=w, seed=run.seed
        )

    g200, t200, g100 = ev(200, 0.0), ev(200, 0.01), ev(100, 0.0)
    circle = ev(CIRCLE_STEPS, 0.0, circle_world(world))
    out = {
        "run_id": run.run_id,
        "frozen_200": {
            "goal": g200.goal / rooms,
            "crash": g200.crash / rooms,
            "timeout": g200.timeout / rooms,
            "payoff": g200.mean_payoff,
        },
        "t001_200": {
            "goal": t200.goal / rooms,
            "crash": t200.crash / rooms,
            "timeout": t200.timeout / rooms,
            "payoff": t200.mean_payoff,
        },
        "frozen_100": {
            "goal": g100.goal / rooms,
            "crash": g100.crash / rooms,
            "timeout": g100.timeout / rooms,
            "payoff": g100.mean_payoff,
        },
        "circle_goal": circle.goal / rooms,
    }
    if learning:
        out["learning_200"] = _learning_test(
            onlineq.Agent.load(st.agent_path(run.run_id)), world, run.seed, rooms, 200
        )
    return out


def _per_seed(items: list[dict[str, Any]], f: Callable[[dict[str, Any]], float]) -> list[float]:
    return [f(x) for x in items]


def _diff(a: list[float], b: list[float], method: str = INTERVAL_METHOD) -> Estimate:
    """Mean of a − mean of b, replicate k of each resampled together."""
    return seed_bootstrap(
        [a, b], lambda x, y, axis: np.mean(x, axis=axis) - np.mean(y, axis=axis), method
    )


REPLAY_KEYS = ("1", "2", "6", "6a", "6b", "6c", "7")
"""The findings that read the replay grid (Fig. 4's cells): those a replay option can move."""


def _grid_estimates(
    on: dict[str, dict[str, np.ndarray]],
    re: dict[str, dict[str, np.ndarray]],
    method: str = INTERVAL_METHOD,
    keys: tuple[str, ...] | None = None,
) -> dict[str, Estimate]:
    """Findings 1-11 (or those of `keys`) from the on-line and replay grids (`_grid` per rule),
    paired by cell, with intervals by `method`."""

    def pair(a: np.ndarray, b: np.ndarray) -> Estimate:
        return paired_by_cell(a, b, method)

    todo: dict[str, Callable[[], Estimate]] = {
        "1": lambda: pair(re["mcql"]["success"], re["standard"]["success"]),
        "2": lambda: pair(re["qlambda"]["success"], re["standard"]["success"]),
        "3": lambda: pair(on["mcql"]["success"], on["standard"]["success"]),
        "4": lambda: pair(on["qlambda"]["success"], on["standard"]["success"]),
        "5": lambda: pair(on["mcql"]["success"], on["qlambda"]["success"]),
        "6": lambda: pair(
            np.vstack([on[r]["success"] for r in RULES]),
            np.vstack([re[r]["success"] for r in RULES]),
        ),
        **{
            k: (lambda r=r: pair(on[r]["success"], re[r]["success"]))
            for k, r in zip(("6a", "6b", "6c"), RULES, strict=True)
        },
        "7": lambda: _spread_difference(
            [re[r]["payoff"] for r in RULES], [on[r]["payoff"] for r in RULES], method
        ),
        "8": lambda: pair(on["mcql"]["above"], on["qlambda"]["above"]),
        "9": lambda: pair(on["qlambda"]["above"], on["standard"]["above"]),
        "10": lambda: pair(on["mcql"]["updates"], on["qlambda"]["updates"]),
        "11": lambda: pair(on["qlambda"]["updates"], on["standard"]["updates"]),
    }
    return {k: f() for k, f in todo.items() if keys is None or k in keys}


Grids = dict[str, dict[str, np.ndarray]]
"""rule -> quantity -> (cells, seeds) array (`_grid`)."""


def _common_seeds(*grids: Grids) -> tuple[int, list[Grids]]:
    """The grids cut to the seeds they all have (the first n replicates of each): a comparison
    pairs replicate k with replicate k, e.g. 10-seed on-line cells with 5-seed variant cells."""
    n = min(a.shape[1] for g in grids for m in g.values() for a in m.values())
    return n, [{r: {k: a[:, :n] for k, a in m.items()} for r, m in g.items()} for g in grids]


def measure_replay_findings(
    st: Any, world: World = None, replay_pin: dict[str, Any] | None = None
) -> dict[str, Any] | None:
    """The findings of `REPLAY_KEYS` with the replay cells pinned further by `replay_pin` (e.g.
    ``{"replay_targets": "frozen"}``, issue 18) and the on-line cells as `measure_findings`
    reads them; None if the store has no run of those replay cells (not run). Same Δ, intervals
    and verdict rule as `measure_findings`."""
    extra = dict(replay_pin or {})
    etas, lams = axes(st)
    pin = {**_pin(world), **extra}
    if not any(st.find({**pin, **grid_cell("replay", r, etas[0], lams[0])}) for r in RULES):
        return None  # not run (a store with some of these cells but not all is an error)
    re = {r: _grid(st, "replay", r, pin, fig6=False) for r in RULES}
    on = {r: _grid(st, "online", r, world, fig6=False) for r in RULES}  # 8-9 not needed
    seeds, (on, re) = _common_seeds(on, re)
    est = _grid_estimates(on, re, keys=REPLAY_KEYS)
    old = _grid_estimates(on, re, PERCENTILE, keys=REPLAY_KEYS)
    found = [f for f in FINDINGS if f.key in REPLAY_KEYS]
    results = judge_findings(found, est, old, {f.key: seeds for f in found})
    return {"results": results, "seeds": seeds, "replay_pin": extra}


def measure_findings(st: Any, world: World = None, learning: bool = True) -> dict[str, Any]:
    """Every finding's Δ with its interval and verdict, plus the Table 3 robots' tests."""
    quick = st.config.quick
    rooms = 100 if quick else paper_data.TABLE_3_ROOMS
    g = {
        mode: {r: _grid(st, mode, r, world, fig6=mode == "online") for r in RULES}
        for mode in ("replay", "online")
    }
    seeds, (on, re) = _common_seeds(g["online"], g["replay"])
    robots = [
        _robot_tests(st, r, rooms, learning)
        for r in _replicates(st, _pinned(dict(TABLE3_CELL), world))
    ]
    f8 = [
        [st.summary(r.run_id) for r in _replicates(st, _pinned(c, world))]
        for c in (dict(FIG8_CELL), {**FIG8_CELL, "gamma": 1.0})
    ]
    n8 = min(len(f8[0]), len(f8[1]))
    steps = [[float(s["final_steps"] or math.nan) for s in f[:n8]] for f in f8]
    pay = [
        [math.nan if s["final_payoff"] is None else float(s["final_payoff"]) for s in f[:n8]]
        for f in f8
    ]

    def estimates(method: str) -> dict[str, Estimate]:
        return {
            **_grid_estimates(on, re, method),
            **_robot_estimates(robots, steps, pay, method),
        }

    est, old = estimates(INTERVAL_METHOD), estimates(PERCENTILE)
    # the best on-line MCQ-L cell, tested like the Table 3 robot
    etas, lams = axes(st)
    cells = [grid_cell("online", "mcql", e, lam) for lam in lams for e in etas]
    means = np.nanmean(on["mcql"]["payoff"], axis=1)
    best = cells[int(np.nanargmax(np.where(np.isfinite(means), means, -np.inf)))]
    best_robots = [
        _robot_tests(st, r, rooms, learning) for r in _replicates(st, _pinned(best, world))
    ]
    robot_keys = {"12", "13", "14", "15", "16", "17"}
    n = {f.key: est[f.key].n if f.key in robot_keys else seeds for f in FINDINGS}
    results = judge_findings(list(FINDINGS), est, old, n)
    rates = {
        mode: {r: float(np.mean(g[mode][r]["success"])) for r in RULES}
        for mode in ("replay", "online")
    }
    return {
        "results": results,
        "robots": robots,
        "best_cell": best,
        "best_robots": best_robots,
        "seeds": seeds,
        "rooms": rooms,
        "rates": rates,
    }


def _robot_estimates(
    robots: list[dict[str, Any]], steps: list[list[float]], pay: list[list[float]], method: str
) -> dict[str, Estimate]:
    """Findings 12-17 from the Table 3 robots' tests and the Fig. 8 robots' summaries."""
    est = {
        "12": mean_over_seeds(_per_seed(robots, lambda x: x["frozen_200"]["goal"] - 0.95), method),
        "13": _diff(
            _per_seed(robots, lambda x: x["t001_200"]["payoff"]),
            _per_seed(robots, lambda x: x["frozen_200"]["payoff"]),
            method,
        ),
        "14": _diff(
            _per_seed(robots, lambda x: x["frozen_100"]["timeout"]),
            _per_seed(robots, lambda x: x["frozen_200"]["timeout"]),
            method,
        ),
        "15": mean_over_seeds(
            _per_seed(
                robots,
                lambda x: (
                    (x["circle_goal"] / x["frozen_200"]["goal"] if x["frozen_200"]["goal"] else 0.0)
                    - 0.8
                ),
            ),
            method,
        ),
    }
    est["16"] = _diff(steps[1], steps[0], method)
    est["17"] = _diff(pay[1], pay[0], method)
    return est


# -- the experiment -----------------------------------------------------------------------------
