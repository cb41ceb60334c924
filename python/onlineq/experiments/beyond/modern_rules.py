"""Beyond the paper (§6.1): the rules that came after it on the paper's robot. Is the bounded step
of ObGD the cure for the sensitivity to η and λ?

§6.1 laments that with unsuitable η and λ "the robot will forget information as fast as it
learns it"; Table 2 counts the on-line robots of the η × λ grid that succeed. Two later rules on
the same on-line grid (Fig. 5: η ∈ {0.1, 0.5, 1, 2, 3, 4} × λ ∈ {0, 0.25, 0.5, 0.75, 0.85, 1}),
≥ 10 seeds per cell (docs/algorithms.md has both):

- Expected SARSA(λ) (`rule = "expected"`, van Seijen et al. 2009) with the fixed step η;
- the overshooting-bounded step of ObGD (`step_size = "obgd"`, Elsayed, Vasan & Mahmood 2024),
  α = min(η, 1 / (κ · max(|δ|, 1) · ‖e‖₁)), κ ∈ {1, 2, 4}, for every rule it applies to
  (standard, MCQ-L, expected; not Q(λ), whose update has two error terms).

Standard and MCQ-L with the fixed step are Fig. 5's own runs. Measured, paired by (η, λ) cell with
95 % Student-t intervals over seeds (`grid_variants`), per rule and κ:

- Δ success = success rate (ObGD κ) − success rate (fixed η); claim > 0, margin 0.05;
- Δ spread = spread (fixed) − spread (ObGD κ) of the final payoffs over the grid; > 0, 0.01;
- Δ diverged = diverged rate (fixed) − diverged rate (ObGD κ); > 0, 0.01;
- Δ early = rate above 0.95 within 1.5 M updates (Fig. 6's measure), ObGD κ − fixed; > 0, 0.05;
- and Expected SARSA's success rate (fixed) − MCQ-L's, − standard's; > 0, 0.05.

**Verdict rule** (each Δ judged by `verdicts.judge`, the rule of docs/results.md), on Δ success:
*holds* (the bounded step is a cure) if for some κ it holds for all three rules; *does not hold*
if for every κ it does not hold for at least one rule; *inconclusive* otherwise; *not judged*
with fewer than 5 seeds.

# References
Rummery & Niranjan (1994), §6.1, Fig. 5, Table 2; Elsayed, Vasan & Mahmood (2024),
arXiv:2410.14606; van Seijen, van Hasselt, Whiteson & Wiering (2009).
"""

from __future__ import annotations

import os

from onlineq.experiments.analysis.experiment_result import ExperimentResult, StoreLike
from onlineq.experiments.analysis.grid_studies import (
    NAMES,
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
from onlineq.experiments.analysis.verdicts import fails
from onlineq.experiments.sweeps.registry import experiment

__all__ = ["DESIGN", "KAPPAS", "OBGD_RULES", "SEEDS", "modern_rules", "verdict"]

TITLE = "Beyond the paper (§6.1): Expected SARSA(λ) and ObGD's bounded step on the robot"
NAME = "modern_rules"
KAPPAS: tuple[float, ...] = (1.0, 2.0, 4.0)
"""κ of the ObGD step (2 is the authors' default)."""
OBGD_RULES: tuple[str, ...] = ("standard", "mcql", "expected")
"""The rules ObGD applies to."""
SEEDS = 10
"""Least replicates per cell."""
PAPER = [
    "If the parameters chosen during training are unsuitable, the robot will forget information "
    "as fast as it learns it, and so be unable to converge on a successful solution (§6.1).",
    "It is desirable to use training methods that are less sensitive to the choice of training "
    "parameters (§6.1); on-line, 18 / 22 / 24 of 36 robots succeed with standard / Q(λ) / MCQ-L "
    "(Table 2).",
]
DESIGN = GridDesign(
    variants=(
        Variant("fixed", "fixed η", "online", {}, OBGD_RULES),
        *(
            Variant(
                f"obgd-k{k:g}",
                f"ObGD κ = {k:g}",
                "online",
                {"step_size": "obgd", "kappa": k},
                OBGD_RULES,
            )
            for k in KAPPAS
        ),
    ),
    quick_rules=("expected",),
)
"""Standard and MCQ-L with the fixed step are Fig. 5's cells (no option keys: the same runs)."""


def _comparisons(rules: tuple[str, ...]) -> list[Comparison]:
    out = []
    for r in rules:
        name = NAMES[r]
        for k in KAPPAS:
            v = f"obgd-k{k:g}"
            out += [
                delta(f"{name}: ObGD κ = {k:g} − fixed", v, "fixed", (r,), key=f"{r}-k{k:g}"),
                delta(f"{name}: spread fixed − ObGD κ = {k:g}", "fixed", v, (r,), "spread"),
                delta(f"{name}: diverged fixed − ObGD κ = {k:g}", "fixed", v, (r,), "diverged"),
                delta(
                    f"{name}: > 0.95 at 1.5 M, ObGD κ = {k:g} − fixed", v, "fixed", (r,), "early"
                ),
            ]
    for other in ("mcql", "standard"):
        if "expected" in rules and other in rules:
            out.append(
                Comparison(
                    f"Expected SARSA(λ) − {NAMES[other]} (fixed η)",
                    "fixed",
                    "fixed",
                    ("expected",),
                    b_rules=(other,),
                    key=f"expected-{other}",
                )
            )
    return out


def verdict(judged: dict[str, str], rules: tuple[str, ...]) -> tuple[str, bool | None]:
    """The overall verdict (module docstring) from the Δ-success judgements keyed
    ``"<rule>-k<κ>"``; returns (word, holds). A κ passes if it holds for every rule and fails
    if it does not hold for some rule."""
    per_k = [[judged[f"{r}-k{k:g}"] for r in rules] for k in KAPPAS]
    return some_setting_verdict(
        judged,
        [(all(j == "holds" for j in js), any(fails(j) for j in js)) for js in per_k],
    )


def _setting(rules: tuple[str, ...]) -> str:
    return (
        f"On-line updates, rules {rules_text(rules)}, with the fixed step η (standard and MCQ-L: "
        f"Fig. 5's runs) and with ObGD's bounded step, κ ∈ {values_text(KAPPAS)}"
    )


STUDY = Study(
    NAME,
    TITLE,
    DESIGN,
    _comparisons,
    verdict,
    "The bounded step as a cure for the sensitivity to η and λ (success rates)",
    _setting,
    PAPER,
    {"kappas": list(KAPPAS)},
)


@experiment(NAME, TITLE, group="beyond", runs=DESIGN.runs(SEEDS), paper=PAPER)
def modern_rules(store: StoreLike, out: str | os.PathLike[str]) -> ExperimentResult:
    """Expected SARSA(λ) and ObGD (κ ∈ {1, 2, 4}) on the on-line η × λ grid of Fig. 5."""
    return run_study(STUDY, store, out)
