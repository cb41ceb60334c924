"""The study of issue 18: does the replay finding hang on how backward replay was done?

Eqs. 6-7 leave open which weights give the values inside the target Q'_t when the trial is
replayed backwards: the weights as the replay has already updated them (`replay_targets =
"current"`, the default, what version 0.1 did) or the weights the trial ended with (`"frozen"`:
every value inside eq. 7 fixed before the first replayed update; docs/algorithms.md). The test:
Fig. 4's grid (backward replay, the three rules, η × λ) with `"frozen"` as new cells, beside
`"current"` (Fig. 4's own runs) and on-line updates (Fig. 5's own runs), on the calibrated world
(the default, "paper" = v0.2) and on version 0.1's world (`world = "v0.1"` cells), ≥ 5 seeds.

Measured per world, paired by (rule, η, λ) cell, pooled over the rules, with 95 % bootstrap
intervals over seeds (`grid_variants`):

- protocol = success rate (replay, frozen) − success rate (replay, current); either sign is
  news (claim "> 0" with margin 0.05: "does not hold" reads "no difference" or "current wins");
- gap(current), gap(frozen) = success rate (on-line) − success rate (replay, protocol): §6.2's
  "on-line updating performs much more successfully ... for all 3 update rules", claim > 0,
  margin 0.05.

**Verdict rule** (docs/results.md's, by `verdicts.judge`): *not judged* with fewer than 5 seeds;
*holds* ("on-line is more robust than replay under either protocol") if gap(current) and
gap(frozen) both hold on the calibrated world; *does not hold* if either does not hold there;
*inconclusive* otherwise. The v0.1 rows and the per-rule rows are reported beside it; each
variant's success rate per rule (× 36: Table 1's count) stands beside the paper's Table 1
(1 / 12 / 14 of 36).

# References
Rummery & Niranjan (1994), §3.1 (eqs. 6-7, backward replay), §6.2, Fig. 4, Tables 1-2.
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
    rules_text,
    run_study,
)
from onlineq.experiments.analysis.verdicts import fails
from onlineq.experiments.sweeps.registry import experiment

__all__ = ["DESIGN", "SEEDS", "WORLDS", "replay_targets", "verdict"]

TITLE = "The replay protocol: targets from the replay's current weights or the trial's (issue 18)"
NAME = "replay_targets"
SEEDS = 5
"""Least replicates per cell (the issue asks for ≥ 5)."""
WORLDS: tuple[str, ...] = ("paper", "v0.1")
"""The calibrated world (the default: its cells are Figs. 4-5's own) and version 0.1's."""
PAPER = [
    "Table 1 (backward replay): 1 / 12 / 14 successful robots of 36 (standard / Q(λ) / MCQ-L), "
    "against 18 / 22 / 24 on-line (Table 2).",
    "On-line updating performs much more successfully over a wider range of training parameters "
    "for all 3 update rules (§6.2).",
]


def _tag(world: str) -> str:
    return "" if world == "paper" else f"{world}-"


def _variants(world: str) -> tuple[Variant, ...]:
    pin = {} if world == "paper" else {"world": world}
    name = "" if world == "paper" else f"{world}: "
    t = _tag(world)
    return (
        Variant(f"{t}current", f"{name}replay, current", "replay", pin),
        Variant(
            f"{t}frozen", f"{name}replay, frozen", "replay", {**pin, "replay_targets": "frozen"}
        ),
        Variant(f"{t}online", f"{name}on-line", "online", pin),
    )


DESIGN = GridDesign(variants=tuple(v for w in WORLDS for v in _variants(w)), quick_rules=("mcql",))
"""On the calibrated world, "current" and on-line are the cells of Figs. 4 and 5 (no option
keys: the same runs)."""


def _comparisons(rules: tuple[str, ...]) -> list[Comparison]:
    out: list[Comparison] = []
    for w in WORLDS:
        t, name = _tag(w), ("" if w == "paper" else f"{w}: ")
        key = (lambda k: k) if w == "paper" else (lambda k: "")
        out += [
            Comparison(
                f"{name}frozen − current", f"{t}frozen", f"{t}current", rules, key=key("protocol")
            ),
            Comparison(
                f"{name}on-line − replay, current",
                f"{t}online",
                f"{t}current",
                rules,
                key=key("gap_current"),
            ),
            Comparison(
                f"{name}on-line − replay, frozen",
                f"{t}online",
                f"{t}frozen",
                rules,
                key=key("gap_frozen"),
            ),
        ]
    for r in rules if len(rules) > 1 else ():
        out += [
            Comparison(f"{NAMES[r]}: frozen − current", "frozen", "current", (r,)),
            Comparison(f"{NAMES[r]}: on-line − replay, frozen", "online", "frozen", (r,)),
        ]
    return out


def verdict(judged: dict[str, str]) -> tuple[str, bool | None]:
    """The overall verdict (module docstring) from the keyed judgements of the calibrated
    world; returns (word, holds)."""
    gaps = [judged["gap_current"], judged["gap_frozen"]]
    if "not judged" in gaps:
        return "not judged", None
    if all(g == "holds" for g in gaps):
        return "holds", True
    if any(fails(g) for g in gaps):
        return "does not hold", False
    return "inconclusive", None


def _setting(rules: tuple[str, ...]) -> str:
    return (
        "Backward replay with the targets of eq. 7 from the trial's final weights "
        "(`replay_targets = \"frozen\"`, new cells) beside the replay's current weights (Fig. 4's "
        f"runs) and on-line updates (Fig. 5's runs), on the calibrated world and on v0.1's, rules "
        f"{rules_text(rules)}"
    )


STUDY = Study(
    NAME,
    TITLE,
    DESIGN,
    _comparisons,
    lambda judged, rules: verdict(judged),
    "On-line ahead of replay under either replay protocol (calibrated world, pooled over rules)",
    _setting,
    PAPER,
    {"worlds": list(WORLDS)},
)


@experiment(NAME, TITLE, group="calibration", runs=DESIGN.runs(SEEDS), paper=PAPER)
def replay_targets(store: StoreLike, out: str | os.PathLike[str]) -> ExperimentResult:
    """Replay with frozen targets beside current targets and on-line, on two worlds."""
    return run_study(STUDY, store, out)
