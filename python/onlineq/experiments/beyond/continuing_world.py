"""Beyond the paper (§7): on-line learning in a continuously operating system, with no trial end.

§7: on-line learning "could be used in continuously operating systems where no end of trial
conditions occur". The continuing world (`onlineq.continuing`, docs/world.md): at a goal the robot
is paid the goal payoff, a new goal is placed and it carries on; at a crash it is paid §5.2's
crash payoff and put back at a free pose; the eligibility traces never reset and backward replay
cannot run. Four on-line learners, MCQ-L, Q(λ), standard and Expected SARSA(λ), at the Table 3
robot's η = 2, λ = 0.25, each learn for `STEPS` steps of one stream; beside them the episodic
Table 3 robot (a Fig. 5 run, 50,000 trials) is measured on the same stream with its weights
frozen. ≥ 10 seeds: learner k uses the seed of episodic robot k, so its initial weights and its
stream of rooms are robot k's (paired by seed).

Choices, made after a first look (MCQ-L, η = 2, λ = 0.25, default rules, 3 seeds × 3 M steps per
γ; rates per 1,000 steps over the last 10 %; one episodic robot of 50,000 trials, frozen and
greedy, for 500,000 steps of the stream):

- **Steps**: 3,000,000 per learner: at least what the episodic 50,000 trials take (2.63–2.71 M
  steps for the three Table 3 robots of `dqn_baseline`, calibrated world; 2.4 M updates for the
  paper's MCQ-L robots, Table 2). The temperature falls 0.05 → 0.01 over the first 40 % of
  the steps, as T over the first 20,000 of 50,000 trials.
- **γ**: the paper's net has a sigmoid output, Q ∈ (0, 1). In the continuing world the return
  does not stop at the goal: a robot that reaches a goal every n ≈ 30 steps has a return of about
  1 / (1 − γ^n) at the goal, 3.5 for γ = 0.99 (the network saturates and cannot tell good states
  from better ones), 1.04 for γ = 0.9. So `CHOSEN_GAMMA` = 0.9, the largest round γ for which the
  return of the episodic robot's goal rate stays within 5 % of the output's range
  (0.9^30 = 0.04). The paper's γ = 0.99 is run beside it. First look: γ = 0.99: 6 goals and 78
  crashes; γ = 0.95: 29 and 74; γ = 0.9: 29 and 72; the frozen episodic robot: 30 and 2.
- **Rules** (`ContinuingConfig`), the defaults: 5 goals per room (a robot that works in one room
  for a while), then the next room; after a crash or a time-out (200 steps without an event) the
  next room's start (``"new_room"``: the episodic world's fresh room; ``"same_room"`` traps a
  frozen robot in its hard rooms, 12 instead of 30 goals); a time-out pays 0 (§5.2's "safe"
  payoff of 0.3 + the crash payoff would pay loitering in a world without trial ends).
- **The §5.2 payoffs** are kept, so a crash pays 0.5·e^(−2d/L) > 0 and is followed by a fresh
  start: if the learners come to crash, that is what the paper's payoffs teach a robot that never
  stops, a finding about the claim (measured here, not hidden).
- The frozen robot runs at T = 0.01, the learners' last temperature (Table 3: T = 0.01 helps).

Measured per learner and seed over the last 10 % of the stream: goals, crashes, time-outs and
payoff per 1,000 steps; for the frozen robot over its whole stream. Paired by seed:
Δ goals = learner − frozen robot, Δ crashes = learner − frozen robot, with 95 % bootstrap
intervals over seeds (`stats.paired_diff`); Δ payoff the same way, shown beside them and not
judged (it is what the learner maximises, crashes included).

**Verdict rule** (non-inferiority, `verdicts.judge_noninferior`), for MCQ-L at `CHOSEN_GAMMA`: the
claim holds if the learner is not worse than the episodic robot by more than the margins: the
interval of Δ goals lies above −3 goals per 1,000 steps (10 % of the episodic robot's ~30) *and*
that of Δ crashes below +3 per 1,000 steps; it does not hold if either interval lies beyond its
margin (Δ goals below −3, or Δ crashes above +3); inconclusive otherwise; not judged with fewer
than 5 seeds. The other rules and γ = 0.99 are judged the same way and shown.

The streams are side runs (`sweeps.side_runs`: a continuing stream is no `TrainConfig` trial
run): the experiment declares two batches (`side_batches`: the learners, and the frozen robots
under ``continuing_world-frozen``), the sweep computes them on its backend once the episodic
robots are trained, and `analyse` only reads them: `measure` (side runs -> rates per seed), the
figure, `judge` (paired differences, non-inferiority) and `_result` (verdict, Markdown, JSON).

# References
Rummery & Niranjan (1994), §7 (continuing operation), §5.2 (payoffs), §5.4 (Table 3's robot).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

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
from onlineq.experiments.analysis.grid_studies import NAMES, QUICK_BUDGET, values_text
from onlineq.experiments.analysis.stats import (
    mean_over_seeds,
    paired_diff,
    pointwise_band,
)
from onlineq.experiments.analysis.verdicts import Claim, judge_family, judge_noninferior
from onlineq.experiments.sweeps.registry import Runs, experiment
from onlineq.experiments.sweeps.side_runs import SideBatch, SideRun, load_batch
from onlineq.experiments.sweeps.store import Store, StoreError, sha256_file
from onlineq.plots import band, block_means, new_figure, save

__all__ = [
    "CHOSEN_GAMMA",
    "CONTINUING",
    "GAMMAS",
    "LEARNERS",
    "MARGIN",
    "STEPS",
    "Measured",
    "continuing_world",
    "judge",
    "measure",
    "rates",
    "side_batches",
    "side_runs",
    "verdict",
]

TITLE = "Beyond the paper (§7): learning in a continuing world, with no trial end"
NAME = "continuing_world"
STEPS = 3_000_000
"""Steps of each learner's stream (full)."""
QUICK_STEPS = 20_000
"""Steps of each learner's stream (quick)."""
QUICK_SIDE_SEEDS = 3
"""Seeds of the quick side runs."""
WINDOW = 1000
"""Steps per counting window."""
LATE = 0.1
"""The learners' rates are taken over the last 10 % of their stream."""
GAMMAS: tuple[float, ...] = (0.9, 0.99)
CHOSEN_GAMMA = 0.9
"""The γ of the verdict (module docstring: the return must fit the sigmoid output)."""
LEARNERS: tuple[str, ...] = ("mcql", "qlambda", "standard", "expected")
CONTINUING: dict[str, Any] = {
    "goals_per_room": 5,
    "relocation": "new_room",
    "timeout_payoff": False,
}
"""The continuing world's rules (`onlineq.continuing.ContinuingConfig`, its defaults, written
out so a change of the defaults cannot change this experiment silently)."""
FROZEN_TEMPERATURE = 0.01
MARGIN = {"goals": 3.0, "crashes": 3.0}
"""Non-inferiority margins, events per 1,000 steps."""
SEEDS = 10
PAPER = [
    "On-line learning also has the advantage that it could be used in continuously operating "
    "systems where no end of trial conditions occur (§7; also the abstract).",
    "On-line updates remove the necessity to store state-action pairs, or even to have an end of "
    "trial condition, as each temporal difference error is used immediately (§3.1).",
]
RUNS = Runs(full=(TABLE3_CELL,), quick=({**TABLE3_CELL, **QUICK_BUDGET},), seeds=SEEDS)
"""The episodic robot: the Table 3 cell (quick: a tiny budget), ≥ 10 seeds."""


def _arrays(res: Any, **extra: Any) -> dict[str, np.ndarray]:
    out = {
        k: np.asarray(getattr(res, k))
        for k in ("window_steps", "goals", "crashes", "timeouts", "rooms", "payoff", "updates")
    }
    out["diverged_at"] = np.asarray(-1 if res.diverged_at is None else res.diverged_at)
    return {**out, **{k: np.asarray(v) for k, v in extra.items()}}


def _learn(spec: dict[str, Any], store_dir: Path) -> dict[str, np.ndarray]:
    """A side run: one learner on its continuing stream."""
    from onlineq import continuing
    from onlineq.config import TrainConfig

    res = continuing.train(
        TrainConfig.model_validate(spec["config"]),
        spec["steps"],
        continuing=spec["continuing"],
        window=spec["window"],
        t_steps=spec["t_steps"],
    )
    return _arrays(res, wall_time=res.wall_time)


def _frozen(spec: dict[str, Any], store_dir: Path) -> dict[str, np.ndarray]:
    """A side run: the episodic robot, frozen, on the continuing stream of its seed."""
    import onlineq
    from onlineq import continuing
    from onlineq.config import WorldConfig

    path = Store.open(store_dir).agent_path(spec["agent_run"])
    if sha256_file(path) != spec["agent_sha256"]:
        raise StoreError(f"{path}: not the agent the spec names (checksum differs)")
    res = continuing.evaluate(
        onlineq.Agent.load(path),
        spec["steps"],
        world=WorldConfig.model_validate(spec["world"]),
        continuing=spec["continuing"],
        seed=spec["seed"],
        temperature=spec["temperature"],
        window=spec["window"],
    )
    return _arrays(res, wall_time=res.wall_time)


def side_runs(st: Store) -> tuple[list[SideRun], list[SideRun], list[Any]]:
    """The learners' and the frozen robots' side runs, and the episodic robots they pair with."""
    quick = st.config.quick
    robots = sorted(find_runs(st, RUNS.cells(quick)[0]), key=lambda r: r.replicate)
    robots = robots[: QUICK_SIDE_SEEDS if quick else len(robots)]
    steps = QUICK_STEPS if quick else STEPS
    learners, frozen = [], []
    for r in robots:
        cfg = r.config
        for gamma in GAMMAS:
            for rule in LEARNERS:
                c = cfg.model_copy(update={"rule": rule, "gamma": gamma, "mode": "online"})
                spec = {
                    "config": c.model_dump(mode="json"),
                    "steps": steps,
                    "window": WINDOW,
                    "t_steps": round(steps * cfg.t_trials / cfg.trials),
                    "continuing": CONTINUING,
                }
                learners.append(SideRun(f"g{gamma:g}-{rule}-s{r.replicate}", spec))
        summary = st.summary(r.run_id)
        frozen.append(
            SideRun(
                f"frozen-s{r.replicate}",
                {
                    "agent_run": r.run_id,
                    "agent_sha256": summary["files"]["agent.npz"],
                    "world": cfg.world.model_dump(mode="json"),
                    "seed": r.seed,
                    "steps": steps,
                    "window": WINDOW,
                    "temperature": FROZEN_TEMPERATURE,
                    "continuing": CONTINUING,
                },
            )
        )
    return learners, frozen, robots


def _batches(learners: list[SideRun], frozen: list[SideRun]) -> list[SideBatch]:
    return [
        SideBatch(NAME, _learn, tuple(learners)),
        SideBatch(f"{NAME}-frozen", _frozen, tuple(frozen)),
    ]


def side_batches(st: Store) -> list[SideBatch]:
    """The side runs (`Experiment.side`): the learners (``side/continuing_world``) and the
    frozen episodic robots (``side/continuing_world-frozen``)."""
    learners, frozen, _ = side_runs(st)
    return _batches(learners, frozen)


def rates(res: dict[str, np.ndarray], late: float | None) -> dict[str, float]:
    """Goals, crashes, time-outs and payoff per 1,000 steps over the last `late` fraction of a
    stream's windows (None: all of them); NaN for a diverged run."""
    if int(res["diverged_at"]) >= 0:
        return {k: math.nan for k in ("goals", "crashes", "timeouts", "payoff")}
    n = len(res["window_steps"])
    first = 0 if late is None else n - max(1, round(n * late))
    steps = float(res["window_steps"][first:].sum())
    return {
        k: float(res[k][first:].sum()) * 1000.0 / steps
        for k in ("goals", "crashes", "timeouts", "payoff")
    }


def verdict(goals: str, crashes: str) -> tuple[str, bool | None]:
    """The overall word from the two non-inferiority judgements (module docstring)."""
    if "not judged" in (goals, crashes):
        return "not judged", None
    if goals == "holds" and crashes == "holds":
        return "holds", True
    if "does not hold" in (goals, crashes):
        return "does not hold", False
    return "inconclusive", None


def _figure(
    out: Path,
    results: dict[str, dict[str, np.ndarray]],
    robots: list[Any],
    steps: int,
) -> str:
    block = max(1, steps // WINDOW // 100)  # about 100 points per curve
    fig = new_figure(12, 7)
    axes = fig.subplots(2, len(GAMMAS), sharex=True, squeeze=False)
    colors = {
        "mcql": "tab:blue",
        "qlambda": "tab:orange",
        "standard": "tab:red",
        "expected": "tab:green",
    }
    for j, gamma in enumerate(GAMMAS):
        for i, event in enumerate(("goals", "crashes")):
            ax = axes[i, j]
            series = {
                f"{NAMES[r]}": [f"g{gamma:g}-{r}-s{x.replicate}" for x in robots] for r in LEARNERS
            }
            series["episodic robot, frozen"] = [f"frozen-s{x.replicate}" for x in robots]
            for label, keys in series.items():
                runs = [results[k] for k in keys if int(results[k]["diverged_at"]) < 0]
                if not runs:
                    continue
                y = np.stack(
                    [
                        block_means(r[event] * 1000.0 / np.maximum(r["window_steps"], 1), block)
                        for r in runs
                    ]
                )
                x = (np.arange(y.shape[1]) + 0.5) * block * WINDOW / 1e6
                rule = next((r for r in LEARNERS if NAMES[r] == label), None)
                band(
                    ax,
                    x,
                    *pointwise_band(y),
                    label=label,
                    color=colors.get(rule or "", "black"),
                    ls="-" if rule else "--",
                )
            ax.set_ylabel(f"{event} per 1,000 steps")
            ax.set_title(
                f"γ = {gamma:g}{' (chosen)' if gamma == CHOSEN_GAMMA else ' (the paper’s)'}",
                fontsize=9,
            )
            if i == 1:
                ax.set_xlabel("steps (millions)")
    axes[0, 0].legend(fontsize=7)
    fig.suptitle(f"{TITLE}: mean over {len(robots)} seeds, 95 % bands", fontsize=10)
    png = f"{NAME}.png"
    save(fig, out / png)
    return png


@experiment(NAME, TITLE, group="beyond", runs=RUNS, paper=PAPER, side=side_batches)
def continuing_world(store: StoreLike, out: str | os.PathLike[str]) -> ExperimentResult:
    """Four on-line learners in the continuing world beside the frozen episodic robot."""
    st, out = open_store(store), Path(out)
    m = measure(st)
    png = _figure(out, m.results, m.robots, m.steps)
    return write_result(out, NAME, _result(m, judge(m), png))


# -- measure: the store and its side runs -> rates per seed -------------------------------------


@dataclass(frozen=True)
class Measured:
    """The rates of every stream, per seed (paired by seed with `robots`)."""

    steps: int
    robots: list[Any]
    """The episodic robots' runs, by replicate."""
    results: dict[str, dict[str, np.ndarray]]
    """Every side run's arrays, by key (for the figure)."""
    frozen: list[dict[str, float]]
    """The frozen robots' rates over their whole stream."""
    learners: dict[tuple[float, str], list[dict[str, float]]]
    """(γ, rule) -> the learners' rates over their last `LATE`."""


def measure(st: Store) -> Measured:
    """The side runs' rates (`MissingSideRunsError` if the sweep has not computed them)."""
    learners, frozen, robots = side_runs(st)
    results: dict[str, dict[str, np.ndarray]] = {}
    for batch in _batches(learners, frozen):
        results |= load_batch(st, batch)
    return Measured(
        steps=learners[0].spec["steps"],
        robots=robots,
        results=results,
        frozen=[rates(results[f"frozen-s{r.replicate}"], None) for r in robots],
        learners={
            (gamma, rule): [
                rates(results[f"g{gamma:g}-{rule}-s{r.replicate}"], LATE) for r in robots
            ]
            for gamma in GAMMAS
            for rule in LEARNERS
        },
    )


# -- judge and write: rates -> estimates, verdict, Markdown, JSON -------------------------------

RATES = ("goals", "crashes", "timeouts", "payoff")
"""The rates of a stream, per 1,000 steps."""


def _learner(per: list[dict[str, float]], ref: list[dict[str, float]]) -> dict[str, Any]:
    """One learner's estimates, its differences to the frozen robots (paired by seed) and the
    two non-inferiority judgements."""
    diff = {
        k: paired_diff([p[k] for p in per], [f[k] for f in ref])
        for k in ("goals", "crashes", "payoff")
    }
    return {
        "est": {k: mean_over_seeds([p[k] for p in per]) for k in RATES},
        "diff": diff,
        "judged": {
            "goals": judge_noninferior(diff["goals"], ">", MARGIN["goals"]),
            "crashes": judge_noninferior(diff["crashes"], "<", MARGIN["crashes"]),
        },
        "diverged": sum(math.isnan(p["goals"]) for p in per),
        "per_seed": per,
    }


def judge(m: Measured) -> dict[tuple[float, str], dict[str, Any]]:
    """(γ, rule) -> `_learner`'s estimates and judgements, and (``"holm"``) the judgements
    Holm-adjusted over the study's family (every learner's two non-inferiority claims)."""
    out = {key: _learner(per, m.frozen) for key, per in m.learners.items()}
    where = [(x, k) for x in out.values() for k in ("goals", "crashes")]
    side = {"goals": ">", "crashes": "<"}
    family = judge_family(
        [Claim(x["diff"][k], side[k], MARGIN[k], noninferior=True) for x, k in where]
    )
    for (x, k), j in zip(where, family, strict=True):
        x.setdefault("holm", {})[k] = j["holm_verdict"]
    return out


HEADER = [
    "robot",
    "goals / 1,000 steps",
    "crashes / 1,000 steps",
    "time-outs / 1,000 steps",
    "payoff / 1,000 steps",
    "Δ goals vs episodic",
    "Δ crashes vs episodic",
    "Δ payoff vs episodic",
    "diverged",
]


def _rows(judged: dict[tuple[float, str], dict[str, Any]], fz: dict[str, Any]) -> list[list[str]]:
    """The table: a row per learner, then the frozen robot's."""
    rows = []
    for (gamma, rule), x in judged.items():
        est, diff, j = x["est"], x["diff"], x["judged"]
        rows.append(
            [
                f"{NAMES[rule]}, γ = {gamma:g}",
                est["goals"].text(1),
                est["crashes"].text(1),
                est["timeouts"].text(2),
                est["payoff"].text(1),
                f"{diff['goals'].text(1)} {_judged_text(j['goals'], x['holm']['goals'])}",
                f"{diff['crashes'].text(1)} {_judged_text(j['crashes'], x['holm']['crashes'])}",
                diff["payoff"].text(1),
                f"{x['diverged']}/{len(x['per_seed'])}",
            ]
        )
    first = "episodic robot, frozen (T = 0.01), whole stream"
    rows.append([first, *(fz[k].text(2 if k == "timeouts" else 1) for k in RATES), *["—"] * 4])
    return rows


def _judged_text(j: str, h: str) -> str:
    """``"(holds)"``, or with its Holm-adjusted verdict when that differs (in bold)."""
    return f"({j})" if h == j else f"({j}; **Holm: {h}**)"


def _learner_json(gamma: float, rule: str, x: dict[str, Any]) -> dict[str, Any]:
    return {
        "rule": rule,
        "gamma": gamma,
        **{k: e.as_dict() for k, e in x["est"].items()},
        **{f"diff_{k}": x["diff"][k].as_dict() for k in ("goals", "crashes", "payoff")},
        "judged": x["judged"],
        "holm": x["holm"],
        "diverged": x["diverged"],
        "per_seed": x["per_seed"],
    }


def _sentence(m: Measured, x: dict[str, Any], word: str) -> str:
    """The verdict sentence, from MCQ-L's judgement at `CHOSEN_GAMMA` (`x`)."""
    j, d = x["judged"], x["diff"]
    return (
        f"On-line MCQ-L in a world without trial ends, as good as the episodic robot: {word}. "
        f"At γ = {CHOSEN_GAMMA:g}, over the last {LATE:.0%} of {m.steps:,} steps, "
        f"{len(m.robots)} seed(s): Δ goals per 1,000 steps (learner − frozen episodic robot) "
        f"{d['goals'].text(1)} ({j['goals']}, margin −{MARGIN['goals']:g}); Δ crashes "
        f"{d['crashes'].text(1)} ({j['crashes']}, margin +{MARGIN['crashes']:g}). "
        f"Δ payoff per 1,000 steps {d['payoff'].text(1)} (shown, not judged: §5.2's payoffs, "
        f"which pay a crash up to 0.5, are what the learner maximises)."
    )


def _setting(m: Measured) -> str:
    steps, seeds = m.steps, len(m.robots)
    return (
        f"The continuing world ({CONTINUING['goals_per_room']} goals per room, then the next room; "
        f"after a crash or a 200-step time-out the next room's start; a time-out pays 0; §5.2's "
        f"payoffs at the events), on-line learners at η = 2, λ = 0.25, γ ∈ {values_text(GAMMAS)} "
        f"(verdict at {CHOSEN_GAMMA:g}), {steps:,} steps each, T 0.05 → 0.01 over the first 40 %; "
        f"the episodic Table 3 robot ({m.robots[0].config.trials} trials) frozen at T = "
        f"{FROZEN_TEMPERATURE:g} on the same streams; {seeds} seed(s), paired by seed; rates "
        f"over the learners' last {LATE:.0%}. Choices and the verdict rule: the module docstring."
    )


def _result(
    m: Measured, judged: dict[tuple[float, str], dict[str, Any]], png: str
) -> ExperimentResult:
    """The section and its JSON."""
    fz = {k: mean_over_seeds([f[k] for f in m.frozen]) for k in RATES}
    main = judged[(CHOSEN_GAMMA, "mcql")]
    word, holds = verdict(main["judged"]["goals"], main["judged"]["crashes"])
    holm_word, _ = verdict(main["holm"]["goals"], main["holm"]["crashes"])
    data = {
        "steps": m.steps,
        "window": WINDOW,
        "late": LATE,
        "gammas": list(GAMMAS),
        "chosen_gamma": CHOSEN_GAMMA,
        "continuing": CONTINUING,
        "frozen_temperature": FROZEN_TEMPERATURE,
        "margins": MARGIN,
        "seeds": len(m.robots),
        "episodic_runs": [r.run_id for r in m.robots],
        "frozen": {**{k: e.as_dict() for k, e in fz.items()}, "per_seed": m.frozen},
        "learners": [_learner_json(g, r, x) for (g, r), x in judged.items()],
        "verdict": word,
        "family": NAME,
        "holm_verdict": holm_word,
    }
    ours = f"![{png}]({png})\n\n{md_table(HEADER, _rows(judged, fz))}"
    sentence = _sentence(m, main, word) + (
        f" Holm-adjusted over the study's {2 * len(judged)} non-inferiority claims: {holm_word}."
    )
    return ExperimentResult(
        NAME, TITLE, _setting(m), ours, claims(PAPER), sentence, holds, [png], data
    )
