"""A deep baseline, for scale: DQN from Stable-Baselines3 on the paper's robot task.

DQN (Mnih et al. 2015: experience replay and a target network) as Stable-Baselines3 implements
it, at its documented defaults (``DQN("MlpPolicy", env)``: two hidden layers of 64 ReLU units,
learning rate 1e-4, a replay buffer of 1 M transitions, learning from step 100, a gradient step
every 4 steps on batches of 32, the target network copied every 10,000 steps, ε falling 1 → 0.05
over the first 10 % of the steps, γ = 0.99), on ``onlineq/RobotNav-v0`` with the coded
observations (the 26 inputs of §5.2) in the world of our robots, for `DQN_STEPS` environment
steps: the on-line MCQ-L robot passes 0.95 within about 0.3–0.4 M steps (its 50,000 trials take
about 2.7 M; both measured on the calibrated world, docs/results.md), so DQN gets about five
times the steps MCQ-L needs. ≥ 3 seeds (`SEEDS`); the torch of every run uses one thread.

Beside it, the on-line MCQ-L robot of Table 3 (η = 2, λ = 0.25; its runs in the store), for the
same number of seeds: payoff per trial against environment steps and against wall time (for
MCQ-L the wall time of a trial is interpolated from the run's total, which the store keeps, in
proportion to the steps), and the number of trainable parameters of each.

Measured per seed: the final payoff (mean payoff of the episodes ending in the last 10 % of the
run's environment steps), the environment steps until the payoff, smoothed over 500 episodes,
first exceeds 0.95, the steps per second; and, descriptive (added once the first full runs were
seen, feeding no verdict), how the episodes of that final window ended: the shares of goals,
crashes and time-outs. **Verdict rule** (a claim of this study, not of the
paper: "a 1994 on-line learner with 510 weights holds its own against a 2015 deep baseline"):
Δ final payoff = MCQ-L − DQN (seeds paired by index only), non-inferiority with margin 0.02
(`verdicts.judge_noninferior`, with the ≥ 3 seeds this baseline runs): *holds* if the interval lies
above −0.02, *does not hold* if below, *inconclusive* otherwise.

Group ``"baselines"`` (`onlineq reproduce --baselines`; not part of ``--beyond``: SB3 runs
1,260 steps per second here with two runs at once, 1,870 alone: the 3 seeds took 44 minutes
of wall time on 2 cores). It needs the optional extra
``pip install 'onlineq[baselines]'`` (stable-baselines3, which brings torch); without it the
experiment declares no side runs and the section says so.

The DQN runs are side runs (`sweeps.side_runs`): declared by `side_batches`, computed by the
sweep on its backend once the MCQ-L robots are trained, only read by `analyse`: `measure` (the
MCQ-L logs and the DQN side runs), the figure, `judge` (Δ final payoff) and `_result`.

# References
Rummery & Niranjan (1994), §5 (the task), §5.4 (Table 3's robot); Mnih et al. (2015), Nature
518:529-533; Raffin et al. (2021), Stable-Baselines3, JMLR 22(268).
"""

from __future__ import annotations

import math
import os
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from onlineq.experiments.analysis.cells import TABLE3_CELL
from onlineq.experiments.analysis.experiment_result import (
    ExperimentResult,
    StoreLike,
    claims,
    find_runs,
    md_table,
    open_store,
    write_result,
)
from onlineq.experiments.analysis.grid_studies import QUICK_BUDGET
from onlineq.experiments.analysis.stats import (
    Estimate,
    mean_over_seeds,
    paired_diff,
    pointwise_band,
)
from onlineq.experiments.analysis.verdicts import judge_noninferior
from onlineq.experiments.sweeps.job import SUCCESS_THRESHOLD
from onlineq.experiments.sweeps.registry import Runs, experiment
from onlineq.experiments.sweeps.side_runs import SideBatch, SideRun, load_batch
from onlineq.experiments.sweeps.spec import derive_seed
from onlineq.experiments.sweeps.store import Store
from onlineq.outcome import Outcome
from onlineq.plots import band, moving_average, new_figure, save

__all__ = [
    "DQN_STEPS",
    "SEEDS",
    "Judged",
    "Measured",
    "dqn_baseline",
    "episode_curve",
    "judge",
    "measure",
    "sb3_missing",
    "side_batches",
    "train_dqn",
]

TITLE = "A deep baseline, for scale: DQN (Stable-Baselines3) on the robot task"
NAME = "dqn_baseline"
DQN_STEPS = 2_000_000
QUICK_DQN_STEPS = 300
SEEDS = 3
SMOOTH = 500
"""Episodes of the moving average that decides "passes 0.95"."""
FINAL = 0.1
"""The final payoff is over the episodes ending in the last 10 % of the steps."""
MARGIN = 0.02
MIN_SEEDS = 3
PAPER = [
    "The MCQ-L trained robot with 3 hidden units per action network reaches the goal in 98 % of "
    "new rooms (§5.4, Table 3); no deep baseline existed in 1994: this one is for scale.",
]
RUNS = Runs(full=(TABLE3_CELL,), quick=({**TABLE3_CELL, **QUICK_BUDGET},), seeds=SEEDS)
"""The on-line MCQ-L robot of Table 3 (quick: a tiny budget)."""


def sb3_missing() -> str | None:
    """Why the baseline cannot run here (None if it can)."""
    try:
        import stable_baselines3  # noqa: F401
        import torch  # noqa: F401
    except ImportError as e:
        return (
            f"stable-baselines3 is not installed ({e}); install the optional extra: "
            "pip install 'onlineq[baselines]'"
        )
    return None


def _versions() -> dict[str, str]:
    import stable_baselines3
    import torch

    return {"stable_baselines3": stable_baselines3.__version__, "torch": torch.__version__}


def train_dqn(spec: dict[str, Any], store_dir: Path | None = None) -> dict[str, np.ndarray]:
    """A side run: DQN at SB3's defaults for ``spec["steps"]`` steps; per episode its payoff,
    outcome (1 goal, 2 crash, 3 time-out), length, the environment steps and the wall time at
    its end; and the q-network's parameter count."""
    import torch
    from stable_baselines3 import DQN
    from stable_baselines3.common.logger import Logger

    import onlineq  # noqa: F401  (registers onlineq/RobotNav-v0)
    from onlineq.config import WorldConfig

    torch.set_num_threads(spec["torch_threads"])
    env = _EpisodeLog(
        gym.make(spec["env"], observation="coded", world=WorldConfig.model_validate(spec["world"]))
    )
    model = DQN("MlpPolicy", env, seed=spec["seed"], verbose=0, device="cpu")
    # A logger with no output: SB3's default one makes an empty tempdir/SB3-<time> per run
    model.set_logger(Logger(folder=None, output_formats=[]))
    env.start()
    model.learn(total_timesteps=spec["steps"])
    log = {k: np.asarray(v) for k, v in env.episodes.items()}
    log["params"] = np.asarray(sum(p.numel() for p in model.q_net.parameters()))
    log["total_steps"] = np.asarray(env.total)
    log["wall_time"] = np.asarray(time.perf_counter() - env.t0)
    return log


class _EpisodeLog(gym.Wrapper):  # type: ignore[type-arg]
    """Records every episode's end: its payoff, outcome, length, the environment steps and the
    wall time (since `start`) at its end."""

    def __init__(self, env: Any) -> None:
        super().__init__(env)
        self.episodes: dict[str, list[Any]] = {
            k: [] for k in ("payoff", "outcome", "steps", "env_steps", "time")
        }
        self.total = 0
        self.length = 0
        self.t0 = time.perf_counter()

    def start(self) -> None:
        """Starts the clock."""
        self.t0 = time.perf_counter()

    def step(self, action: Any) -> Any:
        obs, r, terminated, truncated, info = self.env.step(action)
        self.total += 1
        self.length += 1
        if terminated or truncated:
            e = self.episodes
            e["payoff"].append(float(r))
            e["outcome"].append(int(info["outcome"]))  # an onlineq.Outcome (1, 2, 3)
            e["steps"].append(self.length)
            e["env_steps"].append(self.total)
            e["time"].append(time.perf_counter() - self.t0)
            self.length = 0
        return obs, r, terminated, truncated, info

    def reset(self, **kw: Any) -> Any:
        self.length = 0
        return self.env.reset(**kw)


def _window(n: int) -> int:
    """Episodes of the moving average: `SMOOTH`, at most half of a short run's episodes."""
    return max(1, min(SMOOTH, n // 2))


def episode_curve(payoff: np.ndarray, x: np.ndarray, grid: np.ndarray) -> np.ndarray:
    """The payoff per episode smoothed over `_window` episodes (a moving average), as a function
    of `x` at each episode's end (steps or seconds), interpolated onto `grid` (NaN outside)."""
    if len(payoff) == 0:
        return np.full(len(grid), np.nan)
    w = _window(len(payoff))
    p = moving_average(payoff, w)
    xs = np.asarray(x, dtype=np.float64)[w - 1 :]
    return np.interp(grid, xs, p, left=np.nan, right=np.nan)


def _final(env_steps: np.ndarray, total: int) -> np.ndarray:
    """Which episodes end in the last `FINAL` of the `total` steps (the final window)."""
    return np.asarray(env_steps) > total * (1 - FINAL)


def _measures(payoff: np.ndarray, env_steps: np.ndarray, total: int) -> dict[str, float]:
    """Final payoff (episodes ending in the last `FINAL` of the steps) and the steps at which the
    payoff smoothed over `SMOOTH` episodes first exceeds 0.95 (NaN if never)."""
    tail = _final(env_steps, total)
    final = float(payoff[tail].mean()) if tail.any() else math.nan
    w = _window(len(payoff))
    sm = moving_average(payoff, w) if len(payoff) else payoff
    idx = np.flatnonzero(sm > SUCCESS_THRESHOLD)
    return {"final": final, "to_095": float(env_steps[idx[0] + w - 1]) if idx.size else math.nan}


ENDS = (Outcome.GOAL, Outcome.CRASH, Outcome.TIMEOUT)
"""The outcomes whose shares of the final window the report gives."""


def _ends(outcome: np.ndarray, env_steps: np.ndarray, total: int) -> dict[str, float]:
    """The share of each of `ENDS` among the episodes ending in the last `FINAL` of the steps
    (NaN if none ends there), keyed by the outcome's label."""
    tail = np.asarray(outcome)[_final(env_steps, total)]
    return {o.label: float(np.mean(tail == o)) if tail.size else math.nan for o in ENDS}


def _ends_table(
    learners: list[tuple[str, str, list[dict[str, Any]]]],
) -> tuple[str, dict[str, dict[str, Any]]]:
    """The final window's outcome shares per learner (mean over seeds, 95 % interval): the
    Markdown table and its data (``{name: {label: estimate}}``)."""
    rows, data = [], {}
    for name, label, runs_ in learners:
        per_seed = [_ends(r["outcome"], r["env_steps"], r["total"]) for r in runs_]
        est = {o.label: mean_over_seeds([e[o.label] for e in per_seed]) for o in ENDS}
        rows.append([label, *(est[o.label].text(3) for o in ENDS)])
        data[name] = {k: v.as_dict() for k, v in est.items()}
    header = ["learner", *(o.label for o in ENDS)]
    caption = (
        f"How the episodes of the final {FINAL:.0%} of the steps ended: the share of each outcome "
        "(mean over seeds, 95 % interval; descriptive, not judged):"
    )
    return f"{caption}\n\n{md_table(header, rows)}", data


def _robots(st: Store, quick: bool) -> list[Any]:
    """The MCQ-L robots (at most `SEEDS`), by replicate."""
    return sorted(find_runs(st, RUNS.cells(quick)[0]), key=lambda r: r.replicate)[:SEEDS]


def _mcql(st: Store, quick: bool) -> list[dict[str, Any]]:
    runs = _robots(st, quick)
    out = []
    for r in runs:
        log = st.log(r.run_id)
        s = st.summary(r.run_id)
        cum = np.cumsum(log["steps"].astype(np.int64))
        out.append(
            {
                "run_id": r.run_id,
                "payoff": log["payoff"],
                "outcome": log["outcome"],
                "env_steps": cum,
                "time": s["wall_time"] * cum / max(1, int(cum[-1])),
                "total": int(cum[-1]),
                "wall_time": float(s["wall_time"]),
                "params": int(sum(v.size for v in _agent_weights(st, r.run_id).values())),
            }
        )
    return out


def _agent_weights(st: Store, run_id: str) -> dict[str, np.ndarray]:
    import onlineq

    return dict(onlineq.Agent.load(st.agent_path(run_id)).weights)


def _not_run(out: Path, why: str) -> ExperimentResult:
    result = ExperimentResult(
        NAME,
        TITLE,
        f"DQN (Stable-Baselines3, defaults) for {DQN_STEPS:,} steps on onlineq/RobotNav-v0.",
        f"Not run here: {why}.",
        claims(PAPER),
        f"Not run: {why}.",
        None,
        [],
        {"not_run": why},
    )
    return write_result(out, NAME, result)


def _grid(xs: list[np.ndarray], log: bool) -> np.ndarray | None:
    """200 points up to the shortest run's end: even, or (`log`) geometric from the earliest
    x at which a smoothed curve starts (the `_window`-th episode's end); None if nothing to draw."""
    top = min((float(x[-1]) for x in xs), default=0.0)
    if top <= 0:
        return None
    if not log:
        return np.linspace(0, top, 200)
    low = min(float(x[_window(len(x)) - 1]) for x in xs)
    return np.geomspace(max(low, top * 1e-6), top, 200) if low < top else None


def _figure(out: Path, mcql: list[dict[str, Any]], dqn: list[dict[str, Any]]) -> str:
    fig = new_figure(12, 4.5)
    ax_s, ax_t = fig.subplots(1, 2)
    for ax, key, label, scale in (
        (ax_s, "env_steps", "environment steps (millions)", 1e6),
        (ax_t, "time", "wall time (s, log scale)", 1.0),
    ):
        for name, runs, color in (
            ("MCQ-L (on-line, Table 3 cell)", mcql, "tab:blue"),
            ("DQN (SB3 defaults)", dqn, "tab:red"),
        ):
            grid = _grid([r[key] for r in runs if len(r[key])], log=key == "time")
            if grid is None:
                continue
            y = np.stack([episode_curve(r["payoff"], r[key], grid) for r in runs])
            ok = np.all(np.isfinite(y), axis=0)
            if ok.any():
                band(ax, grid[ok] / scale, *pointwise_band(y[:, ok]), label=name, color=color)
        ax.axhline(SUCCESS_THRESHOLD, color="grey", lw=0.8, ls="--")
        ax.set_xlabel(label)
        ax.set_ylabel(f"payoff (smoothed over {SMOOTH} episodes)")
        ax.set_ylim(0, 1.02)
    ax_t.set_xscale("log")
    if ax_s.get_legend_handles_labels()[0]:
        ax_s.legend(fontsize=8, loc="lower right")
    fig.suptitle(f"{TITLE}: mean over seeds, 95 % bands", fontsize=10)
    png = f"{NAME}.png"
    save(fig, out / png)
    return png


def _dqn_runs(st: Store) -> list[SideRun]:
    """One DQN per MCQ-L robot (at most `SEEDS`), in the world of the first."""
    quick = st.config.quick
    robots = _robots(st, quick)
    steps = QUICK_DQN_STEPS if quick else DQN_STEPS
    world = st.spec(robots[0].run_id).config.world.model_dump(mode="json")
    base = st.config.run_base().seed
    runs = []
    for k in range(len(robots)):
        cell = {"baseline": "dqn", "env": "onlineq/RobotNav-v0", "steps": steps}
        spec = {
            **cell,
            "observation": "coded",
            "world": world,
            "seed": derive_seed(base, cell, k) % 2**32,  # SB3 seeds NumPy's legacy generator
            "torch_threads": 1,
            **_versions(),
        }
        runs.append(SideRun(f"dqn-s{k}", spec))
    return runs


def side_batches(st: Store) -> list[SideBatch]:
    """The side runs (`Experiment.side`): the DQNs, ``side/dqn_baseline``; none without
    stable-baselines3 (the section then says it was not run)."""
    if sb3_missing() is not None:
        return []
    return [SideBatch(NAME, train_dqn, tuple(_dqn_runs(st)))]


@experiment(NAME, TITLE, group="baselines", runs=RUNS, paper=PAPER, side=side_batches)
def dqn_baseline(store: StoreLike, out: str | os.PathLike[str]) -> ExperimentResult:
    """DQN (SB3 defaults) beside the on-line MCQ-L robot: payoff against steps and wall time."""
    st, out = open_store(store), Path(out)
    why = sb3_missing()
    if why is not None:
        return _not_run(out, why)
    m = measure(st)
    png = _figure(out, m.learners["mcql"], m.learners["dqn"])
    return write_result(out, NAME, _result(m, judge(m), png))


# -- measure: the store's MCQ-L runs and the DQN side runs -> episode logs --------------------

LABELS = {"mcql": "MCQ-L, on-line (Table 3 cell)", "dqn": "DQN, SB3 defaults"}
"""The learners' names in the tables."""


@dataclass(frozen=True)
class Measured:
    """Each learner's runs: per seed its episodes' payoff, outcome, environment steps and wall
    time at their ends, its totals and its parameter count."""

    steps: int
    """DQN's environment steps."""
    trials: int
    """MCQ-L's trials."""
    learners: dict[str, list[dict[str, Any]]]
    """``"mcql"``, ``"dqn"`` -> the runs, by seed."""
    dqn_specs: list[dict[str, Any]]


def _dqn(res: dict[str, np.ndarray]) -> dict[str, Any]:
    return {
        "payoff": res["payoff"],
        "outcome": res["outcome"],
        "env_steps": res["env_steps"],
        "time": res["time"],
        "total": int(res["total_steps"]),
        "wall_time": float(res["wall_time"]),
        "params": int(res["params"]),
    }


def measure(st: Store) -> Measured:
    """The MCQ-L runs and the DQN side runs (`MissingSideRunsError` if the sweep has not
    computed them)."""
    mcql = _mcql(st, st.config.quick)
    runs = _dqn_runs(st)
    results = load_batch(st, SideBatch(NAME, train_dqn, tuple(runs)))
    return Measured(
        steps=runs[0].spec["steps"],
        trials=st.spec(mcql[0]["run_id"]).config.trials,
        learners={"mcql": mcql, "dqn": [_dqn(results[r.key]) for r in runs]},
        dqn_specs=[r.spec for r in runs],
    )


# -- judge and write: episode logs -> measures, verdict, Markdown, JSON -----------------------


@dataclass(frozen=True)
class Judged:
    """Per learner and seed `_measures`; Δ final payoff MCQ-L − DQN and its judgement."""

    measures: dict[str, list[dict[str, float]]]
    diff: Estimate
    judged: str


def judge(m: Measured) -> Judged:
    """The non-inferiority judgement of Δ final payoff (module docstring)."""
    meas = {
        name: [_measures(r["payoff"], r["env_steps"], r["total"]) for r in runs]
        for name, runs in m.learners.items()
    }
    diff = paired_diff([x["final"] for x in meas["mcql"]], [x["final"] for x in meas["dqn"]])
    return Judged(meas, diff, judge_noninferior(diff, ">", MARGIN, min_seeds=MIN_SEEDS))


HEADER = [
    "learner",
    "parameters",
    "environment steps",
    "wall time (s)",
    "steps / s",
    "final payoff",
    "steps until smoothed payoff > 0.95, per seed",
]


def _learner(
    runs: list[dict[str, Any]], meas: list[dict[str, float]], label: str
) -> tuple[list[str], dict[str, Any]]:
    """One learner's table row and its JSON."""
    final = mean_over_seeds([x["final"] for x in meas])
    reached = [x["to_095"] for x in meas]
    rate = [r["total"] / r["wall_time"] for r in runs if r["wall_time"] > 0]
    row = [
        label,
        f"{runs[0]['params']:,}",
        f"{np.mean([r['total'] for r in runs]):,.0f}",
        f"{np.mean([r['wall_time'] for r in runs]):,.1f}",
        f"{np.mean(rate):,.0f}" if rate else "—",
        final.text(3),
        ", ".join("never" if math.isnan(x) else f"{x / 1e6:.2f} M" for x in reached),
    ]
    data = {
        "params": runs[0]["params"],
        "steps": [r["total"] for r in runs],
        "wall_time": [r["wall_time"] for r in runs],
        "final_payoff": final.as_dict(),
        "steps_to_095": reached,
    }
    return row, data


def _words(m: Measured, j: Judged) -> tuple[str, str]:
    """The verdict sentence and the setting paragraph."""
    mcql, dqn = m.learners["mcql"], m.learners["dqn"]
    sentence = (
        f"MCQ-L holds its own against DQN: {j.judged}. Final payoff MCQ-L − DQN "
        f"{j.diff.text(3)} over {j.diff.n} seed(s) (non-inferiority margin {MARGIN:g}); DQN's "
        f"q-network has {dqn[0]['params']:,} parameters (its target network as many again), "
        f"MCQ-L's nets {mcql[0]['params']:,}."
    )
    setting = (
        f"DQN (Stable-Baselines3 {_versions()['stable_baselines3']}, torch "
        f"{_versions()['torch']}, documented defaults, one thread) for {m.steps:,} steps on "
        "onlineq/RobotNav-v0, coded observations, our robots' world; beside the on-line MCQ-L "
        f"robot of Table 3 ({mcql[0]['total']:,} steps in {m.trials:,} trials); {len(dqn)} "
        "seed(s) each. Final payoff: the episodes ending in the last "
        f"{FINAL:.0%} of the steps. MCQ-L's wall time per trial is its run's total, spread in "
        "proportion to the steps. Verdict rule: the module docstring."
    )
    return sentence, setting


def _result(m: Measured, j: Judged, png: str) -> ExperimentResult:
    """The section and its JSON."""
    learners = [(name, LABELS[name], runs) for name, runs in m.learners.items()]
    rows, table = [], {}
    for name, label, runs in learners:
        row, table[name] = _learner(runs, j.measures[name], label)
        rows.append(row)
    ends_md, ends = _ends_table(learners)
    for name in table:
        table[name]["final_ends"] = ends[name]
    data = {
        "steps": m.steps,
        "seeds": len(m.learners["dqn"]),
        "smooth": SMOOTH,
        "margin": MARGIN,
        "diff_final": j.diff.as_dict(),
        "judged": j.judged,
        "family": NAME,
        "holm_verdict": j.judged,  # a family of one judgement: Holm leaves it as it is
        "learners": table,
        "dqn_specs": m.dqn_specs,
        "mcql_runs": [r["run_id"] for r in m.learners["mcql"]],
    }
    sentence, setting = _words(m, j)
    holds = {"holds": True, "does not hold": False}.get(j.judged)
    ours = f"![{png}]({png})\n\n{md_table(HEADER, rows)}\n\n{ends_md}"
    return ExperimentResult(NAME, TITLE, setting, ours, claims(PAPER), sentence, holds, [png], data)
