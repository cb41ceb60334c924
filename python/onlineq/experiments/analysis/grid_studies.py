"""Variants of the paper's η × λ grids, compared cell by cell: the machinery of `replay_momentum`
(§6.2) and `modern_rules` (§6.1).

A *variant* is a way to train every (rule, η, λ) cell of Figs. 4-5: a mode and learner options
(``{"momentum": 0.5}``, ``{"step_size": "obgd", "kappa": 2.0}``). A variant without options is the
paper's own grid (Fig. 4's replay or Fig. 5's on-line cells, the same dicts, so the same runs of
the same store). Per variant and rule the grid gives (cells, seeds) arrays of

- ``success``: 1 if the final payoff exceeds 0.95 (a diverged robot: 0);
- ``final``: the final payoff (NaN for a diverged robot, left out of its cell's mean);
- ``diverged``: 1 for a diverged robot;
- ``early``: 1 if the payoff reached 0.95 within the first 1.5 M updates (Fig. 6's measure:
  the mean payoff of the 1,000 trials ending where the cumulative updates reach 1.5 M; both
  numbers scale by trials / 50,000 in shorter runs);
- ``u95``: the cumulative updates at which the payoff, smoothed over `smoothing_window` trials,
  first exceeds 0.95 (NaN if never: descriptive only, as a median over the robots that get there).

A comparison is a measured difference of two variants (or rules), *paired by cell*: the mean over
cells of the per-cell difference of the seed means, with its 95 % interval over seeds
(`stats.mean_diff_by_cell`: `stats.paired_by_cell` vectorised); the spread (s.d. over the cells
of the cells' mean final payoffs) is compared the same way (`stats.spread_diff_by_cell`). Each is
judged by `verdicts.judge`.

# References
Rummery & Niranjan (1994), §5.3 (the grids, the 0.95 criterion), Fig. 6 (updates), §6.1-6.2.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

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
    md_table,
    open_store,
    write_result,
)
from onlineq.experiments.analysis.grids import PAPER_ETAS, PAPER_LAMS, RULE_NAMES
from onlineq.experiments.analysis.stats import (
    Estimate,
    cell_mean,
    cell_means,
    mean_diff_by_cell,
    spread_by_cell,
    spread_diff_by_cell,
)
from onlineq.experiments.analysis.verdicts import Claim, judge, judge_family
from onlineq.experiments.sweeps.job import SUCCESS_THRESHOLD
from onlineq.experiments.sweeps.registry import Runs
from onlineq.experiments.sweeps.spec import FULL_TRIALS
from onlineq.experiments.sweeps.store import Store
from onlineq.plots import (
    contour,
    contour_colorbar,
    forest,
    legend_below,
    new_figure,
    save,
    smoothing_window,
)

__all__ = [
    "MARGINS",
    "METRICS",
    "NAMES",
    "QUICK_BUDGET",
    "Comparison",
    "GridDesign",
    "Study",
    "StudyJudgement",
    "Variant",
    "axes_text",
    "compare",
    "comparison_rows",
    "delta",
    "grid_arrays",
    "judge_study",
    "ours_md",
    "rules_text",
    "run_study",
    "some_setting_verdict",
    "values_text",
    "variant_figure",
    "variant_rows",
]

QUICK_BUDGET: dict[str, Any] = {"trials": 40, "t_trials": 16, "world.max_steps": 40}
"""What a quick cell adds: 40 trials of at most 40 steps (a smoke test, not a measurement)."""
METRICS = ("success", "final", "diverged", "early", "u95")
NAMES = {**RULE_NAMES, "expected": "Expected SARSA(λ)"}
"""The rules' names: the paper's, and Expected SARSA(λ)."""


@dataclass(frozen=True)
class Variant:
    """One way to train the grid: `mode` and learner `options` (cell keys), for some `rules`."""

    key: str
    label: str
    mode: str
    options: dict[str, Any] = field(default_factory=dict)
    rules: tuple[str, ...] = ("standard", "qlambda", "mcql")

    def cell(self, rule: str, eta: float, lam: float, budget: dict[str, Any]) -> dict[str, Any]:
        """The cell of one grid point (the paper's own cell when there are no options)."""
        return {
            "mode": self.mode,
            "rule": rule,
            "eta": float(eta),
            "lam": float(lam),
            **self.options,
            **budget,
        }


@dataclass(frozen=True)
class GridDesign:
    """The variants of a study and its grids: the paper's η × λ (full) and a tiny quick one."""

    variants: tuple[Variant, ...]
    quick_rules: tuple[str, ...]
    etas: tuple[float, ...] = PAPER_ETAS
    lams: tuple[float, ...] = PAPER_LAMS
    quick_etas: tuple[float, ...] = (0.5, 2.0)
    quick_lams: tuple[float, ...] = (0.5,)

    def axes(self, quick: bool) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """(η values, λ values) of the full or the quick grid."""
        return (self.quick_etas, self.quick_lams) if quick else (self.etas, self.lams)

    def rules(self, variant: Variant, quick: bool) -> tuple[str, ...]:
        """The rules of `variant` in the full or the quick study."""
        return tuple(r for r in variant.rules if not quick or r in self.quick_rules)

    def cells(self, variant: Variant, rule: str, quick: bool) -> list[dict[str, Any]]:
        """The cells of one variant and rule, λ outer, η inner (the order of Figs. 4-5)."""
        etas, lams = self.axes(quick)
        budget = QUICK_BUDGET if quick else {}
        return [variant.cell(rule, eta, lam, budget) for lam in lams for eta in etas]

    def all_cells(self, quick: bool) -> tuple[dict[str, Any], ...]:
        """Every cell of the study, without duplicates."""
        out: list[dict[str, Any]] = []
        for v in self.variants:
            for rule in self.rules(v, quick):
                out += [c for c in self.cells(v, rule, quick) if c not in out]
        return tuple(out)

    def runs(self, seeds: int) -> Runs:
        """The `Runs` of the study."""
        return Runs(full=self.all_cells(False), quick=self.all_cells(True), seeds=seeds)


def _robot(st: Store, run_id: str, trials: int) -> dict[str, float]:
    s = st.summary(run_id)
    log = st.log(run_id)
    scale = trials / FULL_TRIALS
    diverged = s["status"] == "diverged"
    v, _, _ = payoff_at_updates(
        log["payoff"], log["updates"], FIG6_UPDATES * scale, max(1, round(FIG6_WINDOW * scale))
    )
    u95 = (
        None
        if diverged
        else converged_updates(log["payoff"], log["updates"], smoothing_window(trials))
    )
    return {
        "success": float(bool(s["successful"])),
        "final": math.nan if s["final_payoff"] is None else float(s["final_payoff"]),
        "diverged": float(diverged),
        "early": float(not diverged and math.isfinite(v) and v > SUCCESS_THRESHOLD),
        "u95": math.nan if u95 is None else float(u95),
    }


Arrays = dict[tuple[str, str], dict[str, np.ndarray]]
"""Per (variant key, rule): the (cells, seeds) arrays of `METRICS`, and ``run_ids``."""


def grid_arrays(st: Store, design: GridDesign, quick: bool) -> Arrays:
    """Per (variant key, rule): the (cells, seeds) arrays of `METRICS`, and ``run_ids``.

    Seeds are the replicate indices 0 .. n−1, n the fewest replicates of any cell of the study,
    so every comparison pairs the same number of seeds per cell."""
    found = {
        (v.key, rule): [find_runs(st, c) for c in design.cells(v, rule, quick)]
        for v in design.variants
        for rule in design.rules(v, quick)
    }
    n = min(len(runs) for cells in found.values() for runs in cells)
    out: Arrays = {}
    for key, cells in found.items():
        arr = {m: np.full((len(cells), n), np.nan) for m in METRICS}
        ids = []
        for c, runs in enumerate(cells):
            runs = sorted(runs, key=lambda r: r.replicate)[:n]
            ids.append([r.run_id for r in runs])
            for k, r in enumerate(runs):
                for m, val in _robot(st, r.run_id, r.config.trials).items():
                    arr[m][c, k] = val
        out[key] = {**arr, "run_ids": np.asarray(ids)}
    return out


@dataclass(frozen=True)
class Comparison:
    """A claim about a measured difference: ``a − b`` of `metric` over `rules` (pooled), with
    the paper's (or our) direction `claim` (">" or "<") and margin."""

    label: str
    a: str
    b: str
    rules: tuple[str, ...]
    metric: str = "success"
    claim: str = ">"
    margin: float = 0.05
    b_rules: tuple[str, ...] | None = None
    """The rules of `b` when they differ from `a`'s (a comparison between rules)."""
    key: str = ""
    """A name the experiment's verdict refers to it by (``"gap0"``); empty if none."""


def _stack(arrays: Arrays, v: str, rules: Sequence[str], m: str) -> np.ndarray:
    return np.concatenate([arrays[(v, r)][m] for r in rules], axis=0)


def compare(arrays: Arrays, c: Comparison) -> tuple[Estimate, str]:
    """The measured difference of a `Comparison` (paired by cell) and its judgement."""
    e = _estimate(arrays, c)
    return e, judge(e, c.claim, c.margin)


def _estimate(arrays: Arrays, c: Comparison) -> Estimate:
    """The measured difference of a `Comparison`, paired by cell."""
    b_rules = c.b_rules or c.rules
    if c.metric == "spread":
        a = _stack(arrays, c.a, c.rules, "final")
        b = _stack(arrays, c.b, b_rules, "final")
        e = spread_diff_by_cell(a, b)
    else:
        e = mean_diff_by_cell(
            _stack(arrays, c.a, c.rules, c.metric), _stack(arrays, c.b, b_rules, c.metric)
        )
    return e


MARGINS: dict[str, float] = {"success": 0.05, "early": 0.05, "spread": 0.01, "diverged": 0.01}
"""The margin of each measure's claims (rates: 5 % of the robots; spread and diverged: 0.01)."""


def delta(
    label: str, a: str, b: str, rules: tuple[str, ...], metric: str = "success", key: str = ""
) -> Comparison:
    """The claim ``a − b > 0`` of `metric` over `rules`, with the measure's margin (`MARGINS`):
    for ``"spread"`` and ``"diverged"``, where less is better, `a` is the variant claimed worse
    (``delta(..., "fixed", "obgd", ..., "spread")``: the bounded step narrows the spread)."""
    return Comparison(label, a, b, rules, metric, ">", MARGINS[metric], key=key)


def some_setting_verdict(
    judged: dict[str, str], settings: Sequence[tuple[bool, bool]]
) -> tuple[str, bool | None]:
    """The verdict of a study whose claim is "for some setting" (κ of ObGD, μ of momentum): per
    setting (passes, fails) from its judgements. *not judged* if any judgement is; *holds* if
    some setting passes; *does not hold* if every setting fails; *inconclusive* otherwise."""
    if "not judged" in judged.values():
        return "not judged", None
    if any(passes for passes, _ in settings):
        return "holds", True
    if all(fails for _, fails in settings):
        return "does not hold", False
    return "inconclusive", None


def rules_text(rules: Sequence[str]) -> str:
    """The rules' names, ``"Standard Q, MCQ-L"``."""
    return ", ".join(NAMES[r] for r in rules)


def variant_rows(
    design: GridDesign, arrays: Arrays, quick: bool
) -> tuple[list[list[str]], list[dict[str, Any]]]:
    """The table of every variant and rule (markdown rows) and its numbers (JSON)."""
    rows, data = [], []
    for v in design.variants:
        for rule in design.rules(v, quick):
            a = arrays[(v.key, rule)]
            succ, spread = cell_mean(a["success"]), spread_by_cell(a["final"])
            early, final = cell_mean(a["early"]), cell_mean(a["final"])
            u95 = a["u95"][np.isfinite(a["u95"])]
            med = float(np.median(u95)) if u95.size else math.nan
            rows.append(
                [
                    v.label,
                    NAMES[rule],
                    succ.text(2),
                    final.text(3),
                    spread.text(3),
                    early.text(2),
                    f"{med / 1e6:.2f} ({u95.size}/{a['u95'].size})" if u95.size else "—",
                    f"{int(np.nansum(a['diverged']))}/{a['diverged'].size}",
                ]
            )
            data.append(
                {
                    "variant": v.key,
                    "mode": v.mode,
                    "options": v.options,
                    "rule": rule,
                    "success": succ.as_dict(),
                    "final_payoff": final.as_dict(),
                    "spread": spread.as_dict(),
                    "above_095_at_1_5M": early.as_dict(),
                    "median_updates_to_095": med,
                    "reached_095": int(u95.size),
                    "diverged": int(np.nansum(a["diverged"])),
                    "robots": int(a["diverged"].size),
                    "cell_means": {m: cell_means(a[m]).tolist() for m in ("success", "final")},
                    "run_ids": a["run_ids"].tolist(),
                }
            )
    return rows, data


VARIANT_HEADER = [
    "variant",
    "rule",
    "success rate",
    "mean final payoff",
    "spread (s.d. over cells)",
    "> 0.95 at 1.5 M updates",
    "median updates to 0.95 (M; robots)",
    "diverged",
]
"""The columns of `variant_rows`' table."""
COMPARISON_HEADER = [
    "comparison",
    "measure",
    "claim",
    "Δ [95 % interval, Student t]",
    "verdict",
    "Holm-adjusted (the study's comparisons)",
]
"""The columns of `comparison_rows`' table."""


def comparison_rows(
    comparisons: Sequence[Comparison], arrays: Arrays
) -> tuple[list[list[str]], list[dict[str, Any]], list[tuple[Comparison, Estimate, str]]]:
    """The comparisons as table rows, JSON, and (comparison, estimate, judgement) triples; the
    comparisons are one family (`verdicts.judge_family`: each row's Holm-adjusted verdict beside
    its own, in bold where it differs)."""
    rows, data, done = [], [], []
    estimates = [_estimate(arrays, c) for c in comparisons]
    family = judge_family(
        [Claim(e, c.claim, c.margin) for c, e in zip(comparisons, estimates, strict=True)]
    )
    for c, e, j in zip(comparisons, estimates, family, strict=True):
        verdict, adjusted = str(j["verdict"]), str(j["holm_verdict"])
        digits = 3 if c.metric == "spread" else 2
        rows.append(
            [
                c.label,
                "spread of final payoffs" if c.metric == "spread" else _MEASURE[c.metric],
                f"Δ {c.claim} 0 (margin {c.margin:g})",
                e.text(digits),
                verdict,
                adjusted if adjusted == verdict else f"**{adjusted}**",
            ]
        )
        data.append(
            {
                "label": c.label,
                "key": c.key,
                "a": c.a,
                "b": c.b,
                "rules": list(c.rules),
                "b_rules": list(c.b_rules or c.rules),
                "metric": c.metric,
                "claim": c.claim,
                "margin": c.margin,
                "estimate": e.as_dict(),
                "verdict": verdict,
                "holm_verdict": adjusted,
                "p": j["p"],
                "p_holm": j["p_holm"],
            }
        )
        done.append((c, e, verdict))
    return rows, data, done


_MEASURE = {
    "success": "success rate",
    "early": "rate > 0.95 at 1.5 M updates",
    "diverged": "diverged rate",
    "final": "mean final payoff",
}


def variant_figure(
    out: Path,
    name: str,
    design: GridDesign,
    arrays: Arrays,
    done: Sequence[tuple[Comparison, Estimate, str]],
    quick: bool,
    title: str,
) -> str:
    """Contours of the mean final payoff (rows: rules, columns: variants, the paper's layout of
    Figs. 4-5 with the 0.95 line labelled, diverged cells as red ×, one legend) beside a forest
    plot of the success-rate comparisons. Returns the PNG's name."""
    etas, lams = design.axes(quick)
    rules = [r for r in dict.fromkeys(r for v in design.variants for r in design.rules(v, quick))]
    ncol = len(design.variants)
    fig = new_figure(2.6 * ncol + 4.5, 2.3 * len(rules) + 0.6)
    gs = fig.add_gridspec(len(rules), ncol + 1, width_ratios=[1] * ncol + [1.6])
    plots, handles = [], []
    for i, rule in enumerate(rules):
        for j, v in enumerate(design.variants):
            ax = fig.add_subplot(gs[i, j])
            if rule not in design.rules(v, quick):
                ax.set_axis_off()
                continue
            a = arrays[(v.key, rule)]
            z = cell_means(a["final"])
            failed = np.all(a["diverged"] == 1.0, axis=1)
            shape = (len(lams), len(etas))
            plot = contour(
                ax,
                list(etas),
                list(lams),
                z.reshape(shape),
                title=f"{NAMES[rule]}: {v.label}",
                failed=failed.reshape(shape),
            )
            plots.append(plot)
            handles += plot.handles
    drawn = [p for p in plots if p.filled is not None]
    if drawn:  # the bar of a plot with the threshold line, so the bar shows it too
        bar = next((p for p in drawn if p.threshold is not None), drawn[0])
        contour_colorbar(
            fig, bar, fig.axes, label="mean final payoff", location="bottom", shrink=0.5
        )
    if handles:
        legend_below(fig, handles, ncol=3)
    _success_forest(fig.add_subplot(gs[:, ncol]), done)
    fig.suptitle(title, fontsize=11)
    png = f"{name}.png"
    save(fig, out / png)
    return png


def _success_forest(ax: Any, done: Sequence[tuple[Comparison, Estimate, str]]) -> None:
    """The forest plot of the success-rate comparisons of `done`, those that hold highlighted."""
    shown = [(c, e, j) for c, e, j in done if c.metric == "success"]
    forest(
        ax,
        [f"{c.label} ({j})" for c, _, j in shown],
        [e for _, e, _ in shown],
        target=0.0,
        tolerance=shown[0][0].margin if shown else None,
        highlight=[j == "holds" for _, _, j in shown],
    )
    ax.set_title("success rate: Δ with 95 % interval\n(paired by cell)", fontsize=9)


def values_text(values: Sequence[float]) -> str:
    """``"{0.5, 0.9}"``."""
    return "{" + ", ".join(f"{v:g}" for v in values) + "}"


def axes_text(design: GridDesign, quick: bool) -> str:
    """``"η ∈ {...} × λ ∈ {...}"`` of the full or quick grid."""
    etas, lams = design.axes(quick)
    return f"η ∈ {values_text(etas)} × λ ∈ {values_text(lams)}"


def ours_md(png: str, variant_table: list[list[str]], comparison_table: list[list[str]]) -> str:
    """The "Ours" part of a variants study: the figure, the variants' table, the comparisons'."""
    return (
        f"![{png}]({png})\n\n{md_table(VARIANT_HEADER, variant_table)}\n\n"
        f"{md_table(COMPARISON_HEADER, comparison_table)}"
    )


@dataclass(frozen=True)
class Study:
    """A variants study: its design, comparisons and verdict, and the words of its section."""

    name: str
    title: str
    design: GridDesign
    comparisons: Callable[[tuple[str, ...]], list[Comparison]]
    """The comparisons over the study's rules; the keyed ones feed `verdict` and the forest."""
    verdict: Callable[[dict[str, str], tuple[str, ...]], tuple[str, bool | None]]
    claim: str
    """Opens the verdict sentence."""
    setting: Callable[[tuple[str, ...]], str]
    """Opens the setting paragraph."""
    paper: list[str]
    extra: dict[str, Any] = field(default_factory=dict)
    """Added to the JSON."""
    more: Callable[[Arrays, bool], tuple[str, dict[str, Any]]] | None = None
    """A study's own descriptive part, from its arrays (quick or not): markdown appended to
    "Ours" ("" for none) and JSON added under ``"more"``; it feeds no verdict."""
    judgements: Callable[[Arrays, bool], dict[str, str]] | None = None
    """Judgements from the arrays that are not a paired difference (a count within a tolerance
    of the paper's), by key, merged with the keyed comparisons' before `verdict` (None: none)."""


def run_study(study: Study, store: StoreLike, out: str | os.PathLike[str]) -> ExperimentResult:
    """A whole variants study, the `analyse` of each (``run_study(STUDY, store, out)``): its
    arrays (measure), its comparisons judged and the overall verdict from the judgements of the
    keyed comparisons (`judge_study`), the figure (the keyed comparisons in its forest), and the
    tables and words written (``<name>.png/.json/.md``)."""
    st, out = open_store(store), Path(out)
    quick = st.config.quick
    arrays = grid_arrays(st, study.design, quick)
    j = judge_study(study, arrays, quick)
    png = variant_figure(out, study.name, study.design, arrays, j.keyed, quick, study.title)
    return write_result(out, study.name, _study_result(study, st, arrays, j, png))


@dataclass(frozen=True)
class StudyJudgement:
    """A study's comparisons judged (`comparison_rows`) and its overall verdict."""

    quick: bool
    rules: tuple[str, ...]
    """The rules of the study's first variant (those the comparisons are over)."""
    rows: list[list[str]]
    data: list[dict[str, Any]]
    keyed: list[tuple[Comparison, Estimate, str]]
    """The comparisons that feed the verdict (and the figure's forest)."""
    word: str
    holds: bool | None
    extra: dict[str, str] = field(default_factory=dict)
    """The study's own judgements (`Study.judgements`), by key."""
    holm_word: str = ""
    """The overall verdict from the Holm-adjusted judgements of the keyed comparisons (the
    study's own judgements, not p-value based, enter unadjusted)."""

    @property
    def judged(self) -> dict[str, str]:
        """Key -> judgement of the keyed comparisons and of the study's own judgements."""
        return {**{c.key: j for c, _, j in self.keyed}, **self.extra}

    @property
    def holm_judged(self) -> dict[str, str]:
        """Key -> Holm-adjusted judgement of the keyed comparisons."""
        return {d["key"]: d["holm_verdict"] for d in self.data if d["key"]}


def judge_study(study: Study, arrays: Arrays, quick: bool) -> StudyJudgement:
    """Every comparison of `study` judged, and its verdict from the keyed ones."""
    rules = study.design.rules(study.design.variants[0], quick)
    rows, data, done = comparison_rows(study.comparisons(rules), arrays)
    keyed = [d for d in done if d[0].key]
    extra = study.judgements(arrays, quick) if study.judgements is not None else {}
    word, holds = study.verdict({**{c.key: j for c, _, j in keyed}, **extra}, rules)
    adjusted = {d["key"]: d["holm_verdict"] for d in data if d["key"]}
    holm_word, _ = study.verdict({**adjusted, **extra}, rules)
    return StudyJudgement(quick, rules, rows, data, keyed, word, holds, extra, holm_word)


def _study_result(
    study: Study, st: Store, arrays: Arrays, j: StudyJudgement, png: str
) -> ExperimentResult:
    """The section and its JSON: the verdict sentence, the setting, the two tables, the
    study's own descriptive part."""
    design, quick = study.design, j.quick
    n = next(iter(arrays.values()))["success"].shape[1]
    first = arrays[(design.variants[0].key, j.rules[0])]["run_ids"][0][0]
    text = "; ".join(f"{c.label} {e.text(2)} ({v})" for c, e, v in j.keyed)
    sentence = (
        f"{study.claim}: {j.word} (Holm-adjusted over the study's {len(j.data)} comparisons: "
        f"{j.holm_word}). Paired by cell, {n} seed(s): {text}."
    )
    where = (
        f"{study.setting(j.rules)}, {axes_text(design, quick)}, {n} seed(s) per cell, "
        f"{st.spec(first).config.trials} trials per robot, the paper's other settings. Success: "
        "final payoff > 0.95; differences paired by cell with 95 % Student-t intervals over "
        "seeds (jackknife standard error); the verdict rule is in the module docstring, with "
        'the revised rules of docs/results.md ("The revised verdict rules": practical size, '
        "Holm over the study's comparisons)."
    )
    etas, lams = design.axes(quick)
    vrows, vdata = variant_rows(design, arrays, quick)
    data: dict[str, Any] = {
        **study.extra,
        "rules": list(j.rules),
        "etas": list(etas),
        "lams": list(lams),
        "seeds": n,
        "variants": vdata,
        "comparisons": j.data,
        "judged": j.judged,
        "holm_judged": j.holm_judged,
        "verdict": j.word,
        "holm_verdict": j.holm_word,
        "family": study.name,
    }
    ours = ours_md(png, vrows, j.rows)
    if study.more is not None:
        more_md, data["more"] = study.more(arrays, quick)
        ours += f"\n\n{more_md}" if more_md else ""
    return ExperimentResult(
        study.name, study.title, where, ours, claims(study.paper), sentence, j.holds, [png], data
    )
