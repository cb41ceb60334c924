"""Beyond the paper (§6.2): does backward replay with momentum close the gap to on-line updates?

§6.2 guesses that on-line learning wins because "the eligibilities act in a similar way to a
momentum term", and that "providing a momentum term for the updates performed during backward
replay could help achieve the same effect". The test: Fig. 4's grid (backward replay, the three
rules, η ∈ {0.1, 0.5, 1, 2, 3, 4} × λ ∈ {0, 0.25, 0.5, 0.75, 0.85, 1}) with momentum μ ∈ {0.5, 0.9}
(`momentum`, docs/algorithms.md) as new cells, beside μ = 0 (Fig. 4's own runs) and on-line
updates (Fig. 5's own runs), ≥ 10 seeds per cell (`grid_variants` computes the measures).

Measured, each paired by (rule, η, λ) cell, pooled over the three rules and per rule, with 95 %
intervals over seeds (Student t, `stats.INTERVAL_METHOD`):

- help(μ) = success rate (replay, μ) − success rate (replay, μ = 0); claim > 0, margin 0.05;
- gap(μ) = success rate (on-line) − success rate (replay, μ); gap(0) is §6.2's own finding;
  claim > 0, margin 0.05: "holds" means on-line is still ahead;
- the spread of the final payoffs over the grid, spread(replay, μ = 0) − spread(replay, μ)
  (claim > 0: momentum makes replay less sensitive to η and λ; margin 0.01), and the rate of
  robots above 0.95 within 1.5 M updates (Fig. 6's measure), replay μ − replay μ = 0 (> 0, 0.05).

Also shown, not judged (added after the 10-seed results were seen, so descriptive only): classical
momentum's steady-state step is η / (1 − μ), so each μ > 0 cell is set beside the μ = 0 cell of
the same λ whose η equals that *effective step* (where the grid has one: μ = 0.5 at η ∈
{0.5, 1, 2} against η ∈ {1, 2, 4}; μ = 0.9 at η = 0.1 against η = 1), Δ success and Δ mean final
payoff paired by cell (`effective_step`): is momentum more than a larger step?

**Verdict rule** (each Δ judged by `verdicts.judge`: the rule of docs/results.md), on the pooled
success rates: *not judged* with fewer than 5 seeds; *inconclusive* ("no gap to close") unless
gap(0) holds; else *holds* if for some μ help(μ) holds and gap(μ) does not hold (momentum helps
and on-line is no longer ahead by more than the margin); *does not hold* if for every μ help(μ)
does not hold or gap(μ) holds (momentum does not help, or on-line stays ahead); *inconclusive*
otherwise.

# References
Rummery & Niranjan (1994), §6.2, Figs. 4-5, Tables 1-2; the momentum option: docs/algorithms.md.
"""

from __future__ import annotations

import os

import numpy as np

from onlineq.experiments.analysis.experiment_result import ExperimentResult, StoreLike, md_table
from onlineq.experiments.analysis.grid_studies import (
    NAMES,
    Arrays,
    Comparison,
    GridDesign,
    Study,
    Variant,
    delta,
    rules_text,
    run_study,
    some_setting_verdict,
    values_text,
)
from onlineq.experiments.analysis.stats import mean_diff_by_cell
from onlineq.experiments.analysis.verdicts import fails
from onlineq.experiments.sweeps.registry import experiment

__all__ = ["DESIGN", "MOMENTA", "SEEDS", "effective_step", "replay_momentum", "verdict"]

TITLE = "Beyond the paper (§6.2): backward replay with momentum"
NAME = "replay_momentum"
MOMENTA: tuple[float, ...] = (0.5, 0.9)
"""The momenta μ of the new cells (μ = 0 is Fig. 4's grid)."""
SEEDS = 10
"""Least replicates per cell."""
PAPER = [
    "On-line updating performs much more successfully over a wider range of training parameters "
    "for all 3 update rules (§6.2; Tables 1-2: 27 vs 64 successful robots of 108).",
    "The eligibilities act in a similar way to a momentum term; a momentum term for the updates "
    "of backward replay could help achieve the same effect, but adds a heuristic parameter "
    "(§6.2, a guess the paper does not test).",
]
DESIGN = GridDesign(
    variants=(
        Variant("replay", "replay, μ = 0", "replay"),
        *(
            Variant(f"replay-mu{m:g}", f"replay, μ = {m:g}", "replay", {"momentum": m})
            for m in MOMENTA
        ),
        Variant("online", "on-line", "online"),
    ),
    quick_rules=("mcql",),
)
"""μ = 0 and on-line are the cells of Figs. 4 and 5 (no `momentum` key: the same runs)."""


def _comparisons(rules: tuple[str, ...], tag: str = "") -> list[Comparison]:
    """The comparisons over `rules` (pooled); `tag` prefixes labels, and only the pooled ones
    (no tag) carry the keys of the verdict."""
    key = (lambda k: k) if not tag else (lambda k: "")
    out = [delta(f"{tag}on-line − replay μ = 0", "online", "replay", rules, key=key("gap0"))]
    for m in MOMENTA:
        mu = f"replay-mu{m:g}"
        out += [
            delta(
                f"{tag}replay μ = {m:g} − replay μ = 0", mu, "replay", rules, key=key(f"help{m:g}")
            ),
            delta(f"{tag}on-line − replay μ = {m:g}", "online", mu, rules, key=key(f"gap{m:g}")),
        ]
    if tag:
        return out
    for m in MOMENTA:
        mu = f"replay-mu{m:g}"
        out += [
            delta(f"spread: replay μ = 0 − replay μ = {m:g}", "replay", mu, rules, "spread"),
            delta(
                f"> 0.95 at 1.5 M updates: replay μ = {m:g} − μ = 0", mu, "replay", rules, "early"
            ),
        ]
    return out


def verdict(judged: dict[str, str]) -> tuple[str, bool | None]:
    """The overall verdict (module docstring) from the pooled judgements, keyed ``"gap0"``,
    ``"help<μ>"``, ``"gap<μ>"``; returns (word, holds). A μ passes if help(μ) holds and gap(μ)
    does not hold, and fails if help(μ) does not hold or gap(μ) holds."""
    if "not judged" not in judged.values() and judged["gap0"] != "holds":
        return "inconclusive (no gap to close)", None
    helps = [judged[f"help{m:g}"] for m in MOMENTA]
    gaps = [judged[f"gap{m:g}"] for m in MOMENTA]
    return some_setting_verdict(
        judged,
        [
            (h == "holds" and fails(g), fails(h) or g == "holds")
            for h, g in zip(helps, gaps, strict=True)
        ],
    )


def _all_comparisons(rules: tuple[str, ...]) -> list[Comparison]:
    """The pooled comparisons (keyed: the verdict's) and, with several rules, each rule's."""
    out = _comparisons(rules)
    for r in rules if len(rules) > 1 else ():
        out += _comparisons((r,), tag=f"{r}: ")
    return out


def _effective_pairs(m: float, quick: bool) -> list[tuple[int, int, float]]:
    """(cell of μ = `m` at η, cell of μ = 0 at η / (1 − m), η), same λ, where the grid has both
    (cell indices in `GridDesign.cells`' order: λ outer, η inner)."""
    etas, lams = DESIGN.axes(quick)
    pairs = []
    for i, _ in enumerate(lams):
        for j, eta in enumerate(etas):
            k = next((k for k, e in enumerate(etas) if np.isclose(e, eta / (1 - m))), None)
            if k is not None:
                pairs.append((i * len(etas) + j, i * len(etas) + k, eta))
    return pairs


def effective_step(arrays: Arrays, quick: bool) -> tuple[str, dict[str, object]]:
    """Each μ > 0 cell against the μ = 0 cell at its effective step η / (1 − μ) (module
    docstring): Δ success and Δ mean final payoff, paired by cell, pooled over the rules and
    per rule. Descriptive (no verdict); ("", {}) when the grid has no such pair (`--quick`)."""
    rules = DESIGN.rules(DESIGN.variants[0], quick)
    rows, data = [], []
    for m in MOMENTA:
        pairs = _effective_pairs(m, quick)
        if not pairs:
            continue
        mu, at = [p[0] for p in pairs], [p[1] for p in pairs]
        etas = sorted({p[2] for p in pairs})
        for group in [rules] if len(rules) == 1 else [rules, *[(r,) for r in rules]]:
            cells = {
                metric: (
                    np.concatenate([arrays[(f"replay-mu{m:g}", r)][metric][mu] for r in group]),
                    np.concatenate([arrays[("replay", r)][metric][at] for r in group]),
                )
                for metric in ("success", "final")
            }
            succ = mean_diff_by_cell(*cells["success"])
            final = mean_diff_by_cell(*cells["final"])
            who = "pooled" if len(group) > 1 else NAMES[group[0]]
            label = f"μ = {m:g} at η ∈ {values_text(etas)} − μ = 0 at η / (1 − μ)"
            cells_n = len(pairs) * len(group)
            rows.append([label, who, str(cells_n), succ.text(2), final.text(3)])
            data.append(
                {
                    "momentum": m,
                    "etas": etas,
                    "rules": list(group),
                    "cells": cells_n,
                    "success": succ.as_dict(),
                    "final_payoff": final.as_dict(),
                }
            )
    if not rows:
        return "", {}
    header = ["comparison (same λ)", "rules", "cells", "Δ success rate", "Δ mean final payoff"]
    text = (
        "**At the same effective step** (descriptive, not judged: added after the results were "
        "seen). Momentum's steady-state step is η / (1 − μ); each μ > 0 cell beside the μ = 0 "
        "cell of the same λ at that step, paired by cell, 95 % Student-t intervals over seeds:"
        f"\n\n{md_table(header, rows)}"
    )
    return text, {"effective_step": data}


def _setting(rules: tuple[str, ...]) -> str:
    return (
        f"Backward replay with momentum μ ∈ {values_text(MOMENTA)} (new cells) beside μ = 0 "
        f"(Fig. 4's runs) and on-line updates (Fig. 5's runs), rules {rules_text(rules)}"
    )


STUDY = Study(
    NAME,
    TITLE,
    DESIGN,
    _all_comparisons,
    lambda judged, rules: verdict(judged),
    "Momentum closing the gap to on-line (success rates pooled over the rules)",
    _setting,
    PAPER,
    {"momenta": list(MOMENTA)},
    effective_step,
)


@experiment(NAME, TITLE, group="beyond", runs=DESIGN.runs(SEEDS), paper=PAPER)
def replay_momentum(store: StoreLike, out: str | os.PathLike[str]) -> ExperimentResult:
    """Replay with momentum μ ∈ {0.5, 0.9} beside replay (Fig. 4) and on-line (Fig. 5)."""
    return run_study(STUDY, store, out)
