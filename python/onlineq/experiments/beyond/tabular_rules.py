"""Beyond the paper (§7): the update rules on discrete state-space problems. Do MCQ-L and Q(λ)
converge faster than standard Q-learning?

§7: "work is being carried out to compare the performance of the different update rules on a
discrete state-space problem, where preliminary results support the fact that MCQ-L and Q(λ)
updates lead to faster convergence than standard Q-learning (and far faster convergence than
simple one-step Q-learning)". Here the learners are made tabular (one-hot inputs, a linear,
bias-free network with a linear output: Q(s, a) is one weight, docs/algorithms.md) and run on
three Gymnasium grids through `onlineq.tasks.run_episodes`:

- ``CliffWalking-v1`` (Sutton & Barto's Example 6.6: a 4 × 12 grid, −1 per step, −100 and back
  to the start for the cliff);
- ``FrozenLake-v1`` with ``is_slippery=True`` (4 × 4, a move goes the intended way or to either
  side, 1/3 each; 1 at the goal, holes end the episode; 100-step limit). Slippery, because it is
  the one grid of the three with random transitions, where the rules' different targets matter
  (MCQ-L and Expected SARSA learn the values of the exploring policy, standard Q-learning of the
  greedy one); on the deterministic 4 × 4 lake any rule is done as soon as it has found the goal;
- ``Taxi-v4`` (``Taxi-v3`` where Gymnasium is older: the deterministic dynamics are the same;
  v4 only fixed the optional rainy and fickle-passenger variants, not used here): 500 states,
  −1 per step, −10 for an illegal pick-up or drop-off, +20 for the delivery; 200-step limit;

the four rules (standard: Watkins' Q(λ) with the λ cut; MCQ-L: SARSA(λ); Q(λ): Peng's;
expected: Expected SARSA(λ)), η ∈ `ETAS` × λ ∈ `LAMS`, γ = 0.99, with ε-greedy and with
Boltzmann exploration, ≥ 10 seeds per cell. Exploration falls linearly over the first 40 % of a
run's step budget (as §5.2's T over 20,000 of 50,000 trials), fixed within each block of
`check_every` episodes: ε 0.1 → 0.01; T from one step's cost to a tenth of it (1 → 0.1 for the
grids paying −1 per step, 0.05 → 0.01 for the lake, whose values lie in [0, 0.54]). The weights
start at U(−0.001, 0.001), which breaks the ties of an all-zero table (the greedy action is the
lowest index of a maximum) and is negligible against every reward. A time limit (``truncated``)
bootstraps from the last state; a terminal state ends the trial with Q = 0.

**Convergence** (defined before any run): every `check_every` episodes the greedy policy of the
table, π(s) = argmax_a Q(s, a), is evaluated *exactly* from the environment's own model (its
transition table ``P``): its expected discounted return from the start distribution, V^π, by one
sparse linear solve, against the optimum V* by value iteration. A run has converged at the first
check where V^π ≥ V* − 0.05·|V*| (within 5 % of the optimal return: on the cliff only the
shortest path, the next one is 0.9 worse), and stops there. Its *cost* is the steps (= updates)
taken by then as a fraction of the budget, 1 for a run that never converges (a restricted mean).
The budget holds within an episode too (`run_episodes(max_steps=)`: the episode in progress is
cut there, as a time limit would): the cliff has no time limit, and a diverged table's greedy
walk went on for 7-11 M steps in one block of 10 episodes before this cut (seen in the first
full run, standard at η = 1, λ = 0.9; a run of minutes where the budget is 30,000 steps).

Measured per (grid, exploration, rule), over the η × λ cells and seeds: the rate of converged
runs and the mean cost; differences paired by cell with 95 % Student-t intervals over seeds:
MCQ-L − standard, Q(λ) − standard, expected − standard, and against one-step Q-learning
(standard at λ = 0, same η). Claim < 0 (faster), margin 0.05 (5 % of the budget).

**Verdict rule** (`verdicts.judge`, docs/results.md), on the cost pooled over the six (grid,
exploration) settings (the cells of all six stacked, each paired by cell): *holds* if both
MCQ-L − standard and Q(λ) − standard hold; *does not hold* if either does not hold; inconclusive
otherwise; not judged with fewer than 5 seeds.

Why side runs and not the store: these are not `TrainConfig` runs of the robot world (another
environment, a Python loop per step); each is a small, deterministic function of its spec. The
experiment declares them (`side_batches`, its `Experiment.side`); the sweep computes them on its
backend (local processes or Ray: resumable, the same bits for any number of workers) and keeps
them under ``<store>/side/tabular_rules``; `analyse` only reads them (`side_runs.load_batch`).

The analysis is three steps: `measure` (the side runs -> cost and convergence arrays), the
figure, `judge` (the differences and their judgements) and `_result` (verdict, Markdown, JSON).

# References
Rummery & Niranjan (1994), §7; Sutton & Barto (2018), Example 6.6, §12.10 (Watkins' Q(λ));
Peng & Williams (1994); van Seijen et al. (2009).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from onlineq.experiments.analysis.experiment_result import (
    ExperimentResult,
    StoreLike,
    claims,
    md_table,
    open_store,
    write_result,
)
from onlineq.experiments.analysis.grid_studies import NAMES, values_text
from onlineq.experiments.analysis.stats import (
    Estimate,
    cell_mean,
    mean_diff_by_cell,
    pointwise_band,
)
from onlineq.experiments.analysis.verdicts import Claim, fails, judge_family
from onlineq.experiments.analysis.verdicts import judge as judge_diff
from onlineq.experiments.sweeps.registry import Runs, experiment
from onlineq.experiments.sweeps.side_runs import SideBatch, SideRun, load_batch
from onlineq.experiments.sweeps.spec import derive_seed
from onlineq.experiments.sweeps.store import Store
from onlineq.plots import band, new_figure, save

__all__ = [
    "ENVS",
    "ETAS",
    "LAMS",
    "RULES",
    "Judged",
    "Measured",
    "TabularEnv",
    "converged_cost",
    "env_model",
    "greedy_value",
    "judge",
    "measure",
    "optimal_value",
    "side_batches",
    "side_runs",
    "tabular_rules",
    "verdict",
]

TITLE = "Beyond the paper (§7): the update rules on discrete state-space problems"
NAME = "tabular_rules"
RULES: tuple[str, ...] = ("standard", "mcql", "qlambda", "expected")
ETAS: tuple[float, ...] = (0.1, 0.25, 0.5, 1.0)
LAMS: tuple[float, ...] = (0.0, 0.5, 0.75, 0.9)
QUICK_ETAS: tuple[float, ...] = (0.5,)
QUICK_LAMS: tuple[float, ...] = (0.0, 0.5)
GAMMA = 0.99
EXPLORATIONS: tuple[str, ...] = ("epsilon", "boltzmann")
EPSILON = (0.1, 0.01)
ANNEAL = 0.4
"""Exploration falls over this fraction of the step budget."""
INIT_RANGE = 0.001
TOLERANCE = 0.05
"""Converged: V^π ≥ V* − TOLERANCE·|V*|."""
MARGIN = 0.05
SEEDS = 10
QUICK_SEEDS = 2
QUICK_BUDGET = 600


@dataclass(frozen=True)
class TabularEnv:
    """One grid: its Gymnasium id and arguments, step budget, check interval and temperatures."""

    label: str
    ids: tuple[str, ...]
    """Ids to try in order (the first registered is used)."""
    kwargs: tuple[tuple[str, Any], ...]
    budget: int
    check_every: int
    temperature: tuple[float, float]

    def env_id(self) -> str:
        """The first of `ids` this Gymnasium registers."""
        import gymnasium as gym

        for i in self.ids:
            if i in gym.registry:
                return i
        raise ValueError(f"none of {self.ids} is registered in this Gymnasium")


ENVS: tuple[TabularEnv, ...] = (
    TabularEnv("CliffWalking", ("CliffWalking-v1",), (), 30_000, 10, (1.0, 0.1)),
    TabularEnv(
        "FrozenLake (slippery)",
        ("FrozenLake-v1",),
        (("is_slippery", True),),
        100_000,
        50,
        (0.05, 0.01),
    ),
    TabularEnv("Taxi", ("Taxi-v4", "Taxi-v3"), (), 100_000, 20, (1.0, 0.1)),
)
PAPER = [
    "Preliminary results [on a discrete state-space problem] support the fact that MCQ-L and "
    "Q(λ) updates lead to faster convergence than standard Q-learning (and far faster "
    "convergence than simple one-step Q-learning) (§7).",
]


def env_model(env: Any) -> tuple[Any, np.ndarray, np.ndarray, np.ndarray]:
    """The model of a Gymnasium toy-text environment from its table ``P[s][a] = [(p, s', r,
    terminal)]``: (P as a sparse (S·A, S) matrix without the terminal transitions, R (S, A) the
    expected reward, d0 (S,) the start distribution, shape (S, A))."""
    from scipy import sparse

    u = env.unwrapped
    S, A = int(u.observation_space.n), int(u.action_space.n)
    rows, cols, vals = [], [], []
    R = np.zeros((S, A))
    for s in range(S):
        for a in range(A):
            for p, ns, r, done in u.P[s][a]:
                R[s, a] += p * r
                if not done:
                    rows.append(s * A + a)
                    cols.append(int(ns))
                    vals.append(p)
    P = sparse.csr_matrix((vals, (rows, cols)), shape=(S * A, S))
    return P, R, np.asarray(u.initial_state_distrib, dtype=np.float64), np.array([S, A])


def optimal_value(P: Any, R: np.ndarray, gamma: float = GAMMA, tol: float = 1e-10) -> np.ndarray:
    """V* by value iteration (to `tol` in the max norm)."""
    S, A = R.shape
    V = np.zeros(S)
    for _ in range(1_000_000):
        Vn = (R + gamma * (P @ V).reshape(S, A)).max(axis=1)
        if np.max(np.abs(Vn - V)) < tol:
            return Vn
        V = Vn
    raise RuntimeError("value iteration did not converge")


def greedy_value(P: Any, R: np.ndarray, q: np.ndarray, gamma: float = GAMMA) -> np.ndarray:
    """V^π of the greedy policy of a table `q` (A, S) (ties: the lowest action, as the agent's
    greedy action), exactly: one sparse solve of (I − γ P_π) V = R_π."""
    from scipy import sparse
    from scipy.sparse.linalg import spsolve

    S, A = R.shape
    pi = np.argmax(q, axis=0)
    P_pi = P[np.arange(S) * A + pi]
    M = (sparse.identity(S, format="csr") - gamma * P_pi).tocsc()
    return np.asarray(spsolve(M, R[np.arange(S), pi]), dtype=np.float64)


def _explore(spec: dict[str, Any], steps: int) -> dict[str, float]:
    """The exploration parameter after `steps` steps (linear over `ANNEAL` of the budget)."""
    start, end = spec["epsilon"] if spec["exploration"] == "epsilon" else spec["temperature"]
    frac = min(1.0, steps / (ANNEAL * spec["budget"]))
    name = "epsilon" if spec["exploration"] == "epsilon" else "temperature"
    return {name: start + (end - start) * frac}


def _run(spec: dict[str, Any], store_dir: Path) -> dict[str, np.ndarray]:
    """A side run: one tabular learner until it converges or its step budget is spent."""
    import gymnasium as gym

    import onlineq
    from onlineq.tasks import encoder_for, run_episodes

    env = gym.make(spec["env"], **spec["env_kwargs"])
    P, R, d0, _ = env_model(env)
    target = spec["v_star"] - TOLERANCE * abs(spec["v_star"])
    enc = encoder_for(env.observation_space)
    agent = onlineq.Agent(
        rule=spec["rule"],
        eta=spec["eta"],
        lam=spec["lam"],
        gamma=spec["gamma"],
        n_inputs=enc.size,
        n_actions=int(env.action_space.n),
        architecture="linear",
        output="linear",
        bias=False,
        init_range=spec["init_range"],
        seed=spec["seed"],
    )
    steps, episodes, at, checks, values = 0, 0, -1, [], []
    while steps < spec["budget"]:
        log = run_episodes(
            env,
            agent,
            spec["check_every"],
            encoder=enc,
            seed=spec["seed"] if episodes == 0 else None,
            bootstrap_timeout=True,
            max_steps=spec["budget"] - steps,  # the budget holds within an episode too
            episode_steps=spec["budget"] - steps,  # no cut of its own (tasks' 1,000 default)
            **_explore(spec, steps),
        )
        steps += int(log.lengths.sum())
        episodes += len(log.lengths)
        v = float(d0 @ greedy_value(P, R, agent.weights["w_out"], spec["gamma"]))
        checks.append(steps)
        values.append(v)
        if v >= target:
            at = steps
            break
    env.close()
    return {
        "checks": np.asarray(checks, dtype=np.int64),
        "values": np.asarray(values),
        "converged_at": np.asarray(at),
        "episodes": np.asarray(episodes),
    }


def converged_cost(converged_at: int, budget: int) -> float:
    """The cost of a run: steps to convergence / budget, 1 if it never converged."""
    return 1.0 if converged_at < 0 else min(1.0, converged_at / budget)


def _cells(quick: bool) -> list[tuple[float, float]]:
    etas, lams = (QUICK_ETAS, QUICK_LAMS) if quick else (ETAS, LAMS)
    return [(eta, lam) for lam in lams for eta in etas]


def side_runs(st: Store) -> tuple[list[SideRun], dict[tuple[str, str, str], list[list[str]]]]:
    """Every side run, and per (grid, exploration, rule) the keys by cell and seed."""
    import gymnasium as gym

    quick = st.config.quick
    seeds = QUICK_SEEDS if quick else max(SEEDS, st.config.seeds)
    base = st.config.run_base().seed
    runs, keys = [], {}
    for e in ENVS:
        env_id = e.env_id()
        env = gym.make(env_id, **dict(e.kwargs))
        P, R, d0, _ = env_model(env)
        v_star = float(d0 @ optimal_value(P, R))
        env.close()
        for expl in EXPLORATIONS:
            for rule in RULES:
                grid = []
                for eta, lam in _cells(quick):
                    cell = {
                        "env": env_id,
                        "exploration": expl,
                        "rule": rule,
                        "eta": eta,
                        "lam": lam,
                    }
                    row = []
                    for k in range(seeds):
                        key = f"{env_id}-{expl}-{rule}-eta{eta:g}-lam{lam:g}-s{k}"
                        spec = {
                            **cell,
                            "env_kwargs": dict(e.kwargs),
                            "gamma": GAMMA,
                            "budget": QUICK_BUDGET if quick else e.budget,
                            # the budget cuts an episode (run_episodes' max_steps); the runs
                            # made before it could overrun it by millions of steps
                            "budget_cuts_episodes": True,
                            "check_every": e.check_every,
                            "epsilon": list(EPSILON),
                            "temperature": list(e.temperature),
                            "init_range": INIT_RANGE,
                            "v_star": v_star,
                            "seed": derive_seed(base, cell, k),
                        }
                        runs.append(SideRun(key, spec))
                        row.append(key)
                    grid.append(row)
                keys[(e.label, expl, rule)] = grid
    return runs, keys


def verdict(mcql: str, qlambda: str) -> tuple[str, bool | None]:
    """The overall word from the two pooled judgements (module docstring)."""
    if "not judged" in (mcql, qlambda):
        return "not judged", None
    if mcql == "holds" and qlambda == "holds":
        return "holds", True
    if fails(mcql) or fails(qlambda):
        return "does not hold", False
    return "inconclusive", None


def _figure(out: Path, results: dict[str, Any], keys: dict, budgets: dict[str, int], n: int) -> str:
    fig = new_figure(13, 6.5)
    axes = fig.subplots(len(EXPLORATIONS), len(ENVS), squeeze=False, sharey=True)
    colors = {
        "standard": "tab:red",
        "mcql": "tab:blue",
        "qlambda": "tab:orange",
        "expected": "tab:green",
    }
    for i, expl in enumerate(EXPLORATIONS):
        for j, e in enumerate(ENVS):
            ax = axes[i, j]
            x = np.linspace(0, budgets[e.label], 101)
            for rule in RULES:
                grid = keys[(e.label, expl, rule)]
                at = np.array([[int(results[k]["converged_at"]) for k in row] for row in grid])
                done = np.where(
                    at[None] >= 0, at[None] <= x[:, None, None], False
                )  # (x, cells, seeds)
                per_seed = done.mean(axis=1).T  # (seeds, x)
                band(ax, x / 1e3, *pointwise_band(per_seed), label=NAMES[rule], color=colors[rule])
            ax.set_title(
                f"{e.label}, {'ε-greedy' if expl == 'epsilon' else 'Boltzmann'}", fontsize=9
            )
            ax.set_ylim(-0.02, 1.02)
            if i == len(EXPLORATIONS) - 1:
                ax.set_xlabel("steps (thousands)")
            if j == 0:
                ax.set_ylabel("fraction of runs converged")
    axes[0, 0].legend(fontsize=7, loc="upper left")
    fig.suptitle(
        f"{TITLE}: greedy policy within {TOLERANCE:.0%} of the optimal return; runs of all "
        f"η × λ cells, mean over {n} seeds, 95 % bands",
        fontsize=9,
    )
    png = f"{NAME}.png"
    save(fig, out / png)
    return png


def side_batches(st: Store) -> list[SideBatch]:
    """The side runs (`Experiment.side`): every tabular learner, ``side/tabular_rules``."""
    return [SideBatch(NAME, _run, tuple(side_runs(st)[0]))]


@experiment(
    NAME, TITLE, group="beyond", runs=Runs(full=(), quick=()), paper=PAPER, side=side_batches
)
def tabular_rules(store: StoreLike, out: str | os.PathLike[str]) -> ExperimentResult:
    """The four rules as tables on CliffWalking, FrozenLake (slippery) and Taxi."""
    st, out = open_store(store), Path(out)
    m = measure(st)
    png = _figure(out, m.results, m.keys, m.budgets, m.seeds)
    return write_result(out, NAME, _result(m, judge(m), png))


# -- measure: the side runs -> (cells, seeds) arrays of cost and convergence ------------------

Case = tuple[str, str, str]
"""(grid label, exploration, rule): one row of the table."""


@dataclass(frozen=True)
class Measured:
    """Per (grid, exploration, rule) the (cells, seeds) arrays ``cost`` and ``converged``."""

    quick: bool
    keys: dict[Case, list[list[str]]]
    """The side runs' keys by cell and seed."""
    results: dict[str, dict[str, np.ndarray]]
    """Every side run's arrays, by key (for the figure)."""
    budgets: dict[str, int]
    """Step budget per grid label."""
    arrays: dict[Case, dict[str, np.ndarray]]
    seeds: int


def _arrays(results: dict[str, Any], grid: list[list[str]], budget: int) -> dict[str, np.ndarray]:
    at = np.array([[int(results[k]["converged_at"]) for k in row] for row in grid])
    cost = np.vectorize(converged_cost)(at, budget).astype(np.float64)
    return {"cost": cost, "converged": (at >= 0).astype(np.float64)}


def measure(st: Store) -> Measured:
    """The side runs' arrays (`MissingSideRunsError` if the sweep has not computed them)."""
    runs, keys = side_runs(st)
    results = load_batch(st, SideBatch(NAME, _run, tuple(runs)))
    specs = {r.key: r.spec for r in runs}
    budgets = {
        e.label: specs[keys[(e.label, EXPLORATIONS[0], RULES[0])][0][0]]["budget"] for e in ENVS
    }
    return Measured(
        quick=st.config.quick,
        keys=keys,
        results=results,
        budgets=budgets,
        arrays={k: _arrays(results, grid, budgets[k[0]]) for k, grid in keys.items()},
        seeds=len(next(iter(keys.values()))[0]),
    )


# -- judge and write: arrays -> differences, verdict, Markdown, JSON --------------------------


def _judge_rule(
    a: dict[str, np.ndarray], std: dict[str, np.ndarray], rule: str, one: np.ndarray
) -> dict[str, Any]:
    """One rule's rates and its cost against standard and against one-step Q-learning (the
    standard rule's λ = 0 cells, `one`), paired by cell."""
    vs_std = mean_diff_by_cell(a["cost"], std["cost"]) if rule != "standard" else None
    vs_one = mean_diff_by_cell(a["cost"], std["cost"][one])
    return {
        "converged": cell_mean(a["converged"]),
        "cost": cell_mean(a["cost"]),
        "vs_std": vs_std,
        "j_std": judge_diff(vs_std, "<", MARGIN) if vs_std is not None else "—",
        "vs_one": vs_one,
        "j_one": judge_diff(vs_one, "<", MARGIN),
        "cell_cost": a["cost"].mean(axis=1).tolist(),
    }


@dataclass(frozen=True)
class Judged:
    """Every case's judgements, and the pooled differences to standard with theirs."""

    cases: dict[Case, dict[str, Any]]
    pooled: dict[str, Estimate]
    judged: dict[str, str]
    holm: dict[str, str] = field(default_factory=dict)
    """The pooled judgements Holm-adjusted over the study's family (every judged Δ cost)."""
    family_size: int = 0
    """The differences of the family (each case's against standard and one-step Q, pooled)."""


def judge(m: Measured) -> Judged:
    """Per case `_judge_rule`; pooled over the grids and explorations, paired by cell,
    MCQ-L, Q(λ) and expected − standard (module docstring)."""
    one_step = _one_step_index(m.quick)
    cases, pooled = {}, {r: ([], []) for r in RULES[1:]}
    for e in ENVS:
        for expl in EXPLORATIONS:
            std = m.arrays[(e.label, expl, "standard")]
            for rule in RULES:
                a = m.arrays[(e.label, expl, rule)]
                cases[(e.label, expl, rule)] = _judge_rule(a, std, rule, one_step)
                if rule != "standard":
                    pooled[rule][0].append(a["cost"])
                    pooled[rule][1].append(std["cost"])
    overall: dict[str, Estimate] = {
        r: mean_diff_by_cell(np.concatenate(a), np.concatenate(b)) for r, (a, b) in pooled.items()
    }
    # one family: every case's Δ cost against standard and one-step Q, and the pooled ones
    where = [(x, k) for x in cases.values() for k in ("std", "one") if x[f"vs_{k}"] is not None]
    claims_ = [Claim(x[f"vs_{k}"], "<", MARGIN) for x, k in where]
    claims_ += [Claim(e, "<", MARGIN) for e in overall.values()]
    family = judge_family(claims_)
    for (x, k), j in zip(where, family[: len(where)], strict=True):
        x[f"h_{k}"] = j["holm_verdict"]
    pooled_holm = family[len(where) :]
    return Judged(
        cases,
        overall,
        {r: judge_diff(e, "<", MARGIN) for r, e in overall.items()},
        {r: str(j["holm_verdict"]) for r, j in zip(overall, pooled_holm, strict=True)},
        len(claims_),
    )


HEADER = [
    "grid",
    "exploration",
    "rule",
    "converged (rate)",
    "cost (fraction of budget)",
    "Δ cost vs standard",
    "Δ cost vs one-step Q (standard, λ = 0)",
]


def _explore_name(expl: str) -> str:
    return "ε-greedy" if expl == "epsilon" else "Boltzmann"


def _judged_text(j: str, h: str) -> str:
    """``"(holds)"``, or with its Holm-adjusted verdict when that differs (in bold)."""
    return f"({j})" if h == j else f"({j}; **Holm: {h}**)"


def _row(key: Case, x: dict[str, Any]) -> list[str]:
    label, expl, rule = key
    return [
        label,
        _explore_name(expl),
        NAMES[rule],
        x["converged"].text(2),
        x["cost"].text(2),
        "—"
        if x["vs_std"] is None
        else f"{x['vs_std'].text(2)} {_judged_text(x['j_std'], x['h_std'])}",
        f"{x['vs_one'].text(2)} {_judged_text(x['j_one'], x['h_one'])}",
    ]


def _row_json(key: Case, x: dict[str, Any]) -> dict[str, Any]:
    label, expl, rule = key
    return {
        "env": label,
        "exploration": expl,
        "rule": rule,
        "converged": x["converged"].as_dict(),
        "cost": x["cost"].as_dict(),
        "vs_standard": None if x["vs_std"] is None else x["vs_std"].as_dict(),
        "vs_standard_judged": x["j_std"],
        "vs_standard_holm": x.get("h_std", "—"),
        "vs_one_step": x["vs_one"].as_dict(),
        "vs_one_step_judged": x["j_one"],
        "vs_one_step_holm": x["h_one"],
        "cell_cost": x["cell_cost"],
    }


def _sentence(j: Judged, word: str, n: int) -> str:
    return (
        f"MCQ-L and Q(λ) converge faster than standard Q-learning on discrete problems: {word}. "
        "Cost (steps to a greedy policy within 5 % of the optimum, as a fraction of the budget; "
        f"1 if never), pooled over the three grids and both explorations, paired by cell, {n} "
        "seed(s): "
        + "; ".join(
            f"{NAMES[r]} − Standard {e.text(2)} {_judged_text(j.judged[r], j.holm[r])}"
            for r, e in j.pooled.items()
        )
        + f". Holm-adjusted over the study's {j.family_size} differences: "
        + verdict(j.holm["mcql"], j.holm["qlambda"])[0]
        + "."
    )


def _setting(m: Measured) -> str:
    etas, lams = (QUICK_ETAS, QUICK_LAMS) if m.quick else (ETAS, LAMS)
    return (
        "Tabular learners (one-hot inputs, linear bias-free net, linear output) on "
        + ", ".join(f"{e.label} ({e.env_id()}, {m.budgets[e.label]:,} steps)" for e in ENVS)
        + f"; rules {', '.join(NAMES[r] for r in RULES)}; η ∈ {values_text(etas)} × λ ∈ "
        f"{values_text(lams)}, γ = {GAMMA:g}; ε-greedy (0.1 → 0.01) and Boltzmann exploration, "
        f"annealed over the first {ANNEAL:.0%} of the budget; {m.seeds} seed(s) per cell. "
        f"Convergence: the greedy policy's exact return within {TOLERANCE:.0%} of the optimum, "
        "checked every few episodes. Choices and the verdict rule: the module docstring."
    )


def _data(m: Measured, j: Judged, word: str) -> dict[str, Any]:
    etas, lams = (QUICK_ETAS, QUICK_LAMS) if m.quick else (ETAS, LAMS)
    envs = [
        {
            "label": e.label,
            "id": e.env_id(),
            "kwargs": dict(e.kwargs),
            "budget": m.budgets[e.label],
            "check_every": e.check_every,
            "temperature": list(e.temperature),
        }
        for e in ENVS
    ]
    return {
        "envs": envs,
        "rules": list(RULES),
        "etas": list(etas),
        "lams": list(lams),
        "gamma": GAMMA,
        "epsilon": list(EPSILON),
        "seeds": m.seeds,
        "tolerance": TOLERANCE,
        "margin": MARGIN,
        "rows": [_row_json(k, x) for k, x in j.cases.items()],
        "pooled": {
            r: {"estimate": e.as_dict(), "judged": j.judged[r], "holm": j.holm[r]}
            for r, e in j.pooled.items()
        },
        "family": NAME,
        "holm_verdict": verdict(j.holm["mcql"], j.holm["qlambda"])[0],
        "verdict": word,
    }


def _result(m: Measured, j: Judged, png: str) -> ExperimentResult:
    """The section and its JSON."""
    word, holds = verdict(j.judged["mcql"], j.judged["qlambda"])
    rows = [_row(k, x) for k, x in j.cases.items()]
    ours = f"![{png}]({png})\n\n{md_table(HEADER, rows)}"
    sentence = _sentence(j, word, m.seeds)
    return ExperimentResult(
        NAME, TITLE, _setting(m), ours, claims(PAPER), sentence, holds, [png], _data(m, j, word)
    )


def _one_step_index(quick: bool) -> np.ndarray:
    """For every (η, λ) cell, the index of the cell (η, λ = 0): one-step Q-learning's."""
    cells = _cells(quick)
    return np.array([cells.index((eta, 0.0)) for eta, _ in cells])
