"""The study of issue 30: is Table 1 backward replay done as one supervised pass over the trial?

No world and no replay protocol measured so far reproduces Table 1 (docs/calibration.md §5). §6.2
describes backward replay as "being updated using supervised learning based on the final reward"
and proposes momentum "as it does in normal supervised learning tasks": the language of a
training set. Two readings of eqs. 6-7 are new cells here (docs/algorithms.md):

- **summed** (`replay_updates = "summed"`): every Q'_t by eq. 7, Q_t and ∇Q_t from the trial's
  end weights, and one step Δw = η Σ_t (Q'_t − Q_t) ∇Q_t applied once at the end of the trial;
- **passes = 3** (`replay_passes = 3`): today's sequential backward replay done three times per
  trial (Lin replayed each lesson more than once);

beside **replay** (today's sequential replay, one pass: Fig. 4's own cells) and **on-line** (Fig.
5's own cells). Fig. 4's grid: the three rules × η ∈ {0.1, 0.5, 1, 2, 3, 4} × λ ∈ {0, 0.25, 0.5,
0.75, 0.85, 1} (36 cells per rule), on the calibrated world (the default, "paper" = v0.2) and on
version 0.1's world (`world = "v0.1"` cells, shared with `replay_targets`), ≥ 5 seeds per cell.

Written and committed before any run of the study (the verdict rules below are fixed; numbers
come later).

**Measures**, per world w, protocol p and rule r, each from the (cells, seeds) arrays of
`grid_studies.grid_arrays` (success = final payoff > 0.95, a diverged robot fails):

- N(p, w, r) = successful robots of 36 = 36 × the success rate (mean over the 36 cells of the
  cells' seed means), with its 95 % bootstrap interval over seeds (`stats.cell_mean`);
- the **distance to Table 1**, D(p, w) = Σ_r |N(p, w, r) − T1_r| with Table 1's counts T1 =
  1 (standard), 12 (Q(λ)), 14 (MCQ-L) — the paper's Table 1 as printed (standard 1, Q(λ) 12,
  MCQ-L 14; the issue's brief once listed the last two swapped), in robots, 0 to 36 × 3; its
  95 % interval from the same bootstrap over seeds (one resample of replicate indices for the
  three rules, `stats.by_cell`). Computed for every protocol, on-line too (descriptive there);
- the orderings of Table 1: Δ = success rate (MCQ-L) − success rate (standard), and Q(λ) −
  standard, under protocol p, paired by (η, λ) cell, 95 % bootstrap interval over seeds;
- finding 6 (§6.2, "on-line updating consistently performs much more successfully ... for all 3
  update rules"): gap(p, w) = success rate (on-line) − success rate (replay protocol p), pooled
  over the three rules, paired by cell, with its interval; per rule beside it (not judged).

**Rules** (every Δ judged by `stats.judge`, the rule of docs/results.md: a claim Δ > 0 with
margin m *holds* if the interval lies above 0, *does not hold* if below 0 or inside [−m, m],
*inconclusive* otherwise, *not judged* with fewer than 5 seeds; m = 0.05 for success rates):

1. A replay protocol p **reproduces Table 1** on world w iff (a) every rule is within ±4 robots
   of the paper's count, |N(p, w, r) − T1_r| ≤ 4 for r = standard, Q(λ), MCQ-L (on the means
   over seeds), and (b) MCQ-L − standard > 0 and Q(λ) − standard > 0 both *hold*. It *does not
   reproduce* Table 1 if (a) fails or either ordering *does not hold*; *inconclusive* otherwise;
   *not judged* with fewer than 5 seeds in that world.
2. Finding 6 under protocol p on world w: gap(p, w) > 0, margin 0.05, judged as above (*holds*:
   on-line is more robust than replay done that way).
3. **The study's verdict** (its headline): "replay as supervised learning reproduces Table 1 on
   the calibrated world" *holds* if summed or passes = 3 reproduces Table 1 there (rule 1);
   *does not hold* if both do not reproduce it; *not judged* if the calibrated world has fewer
   than 5 seeds; *inconclusive* otherwise. Rule 1 for today's replay, rules 1-2 on v0.1's world
   and the distances are reported beside it, with the same words; none of them changes the
   headline.

Quick mode (`--quick`) runs MCQ-L alone on a 2-cell grid for 40 trials: a smoke test of the
machinery whose verdicts say nothing (rules 1 and 3 need the three rules: "not judged").

The per-run records the study needs to grow and to redraw its figures without a store (one
row per run: world, protocol, rule, η, λ, replicate, success, final payoff, diverged, the 1.5 M
updates measure, updates to 0.95) are committed in `docs/data/replay_updates/runs.csv.gz`
(`export_records`, `load_records`); the analysis takes the store's runs and, where the store has
none for a (cell, replicate), the committed record.

# References
Rummery & Niranjan (1994), §3.1 (eqs. 6-7, backward replay), §6.2, Fig. 4, Tables 1-2; Lin
(1992) (lessons replayed more than once).
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np

from onlineq.experiments.analysis.experiment_result import ExperimentResult, StoreLike, md_table
from onlineq.experiments.analysis.grid_studies import (
    NAMES,
    Arrays,
    Comparison,
    GridDesign,
    Study,
    Variant,
    compare,
    rules_text,
    run_study,
)
from onlineq.experiments.analysis.stats import (
    MIN_JUDGED_SEEDS,
    Estimate,
    by_cell,
    cell_mean,
    mean_diff_by_cell,
)
from onlineq.experiments.analysis.verdicts import HOLDS, as_preregistered, fails
from onlineq.experiments.sweeps.registry import experiment

__all__ = [
    "DESIGN",
    "PROTOCOLS",
    "SEEDS",
    "TABLE_1",
    "WORLDS",
    "beside_table_1",
    "distance",
    "judgements",
    "replay_updates",
    "reproduces",
    "successful",
    "verdict",
]

TITLE = (
    "Replay as supervised learning: the trial's updates summed, or replayed three times (issue 30)"
)
NAME = "replay_updates"
SEEDS = 5
"""Least replicates per cell (the issue asks for ≥ 5)."""
WORLDS: tuple[str, ...] = ("paper", "v0.1")
"""The calibrated world (the default: its replay and on-line cells are Figs. 4-5's own) and
version 0.1's (its replay and on-line cells are `replay_targets`' own)."""
TABLE_1: dict[str, int] = {"standard": 1, "qlambda": 12, "mcql": 14}
"""Table 1: successful robots of 36 with backward replay, per rule."""
WITHIN = 4
"""Rule 1(a): every rule within this many robots of Table 1's count."""
PROTOCOLS: dict[str, tuple[str, str, dict[str, Any]]] = {
    "replay": ("replay", "replay (sequential, 1 pass)", {}),
    "summed": ("replay", "replay, summed", {"replay_updates": "summed"}),
    "passes3": ("replay", "replay, 3 passes", {"replay_passes": 3}),
    "online": ("online", "on-line", {}),
}
"""Protocol key -> (mode, label, learner options of its cells)."""
REPLAY_PROTOCOLS = ("replay", "summed", "passes3")


def tag(world: str) -> str:
    """The prefix of a world's variant keys ("" for the calibrated world)."""
    return "" if world == "paper" else f"{world}-"


def variants(world: str) -> tuple[Variant, ...]:
    """The four protocols on `world` (no world key on the calibrated world: Figs. 4-5's cells)."""
    pin = {} if world == "paper" else {"world": world}
    name = "" if world == "paper" else f"{world}: "
    return tuple(
        Variant(f"{tag(world)}{key}", f"{name}{label}", mode, {**pin, **options})
        for key, (mode, label, options) in PROTOCOLS.items()
    )


DESIGN = GridDesign(variants=tuple(v for w in WORLDS for v in variants(w)), quick_rules=("mcql",))

RULES = ("standard", "qlambda", "mcql")
CELLS = len(DESIGN.etas) * len(DESIGN.lams)
"""Cells per rule of Fig. 4's grid (36): N = CELLS × the success rate."""
PAPER = [
    "Table 1 (backward replay): 1 / 12 / 14 successful robots of 36 (standard / Q(λ) / MCQ-L).",
    "Backward replay is updated using supervised learning based on the final reward; momentum "
    "could help it as it does in normal supervised learning tasks (§6.2).",
    "On-line updating performs much more successfully over a wider range of training parameters "
    "for all 3 update rules (§6.2).",
]


def _label(world: str, protocol: str) -> str:
    name = "" if world == "paper" else f"{world}: "
    return f"{name}{PROTOCOLS[protocol][1]}"


def _comparisons(rules: tuple[str, ...]) -> list[Comparison]:
    """Per world and replay protocol: the orderings of Table 1 (rule 1 b; with the three rules
    only) and finding 6's gap pooled over the rules (rule 2), each keyed ``<variant>:<what>``."""
    out: list[Comparison] = []
    for w in WORLDS:
        online = f"{tag(w)}online"
        for p in REPLAY_PROTOCOLS:
            v, label = f"{tag(w)}{p}", _label(w, p)
            if set(RULES) <= set(rules):
                out += [
                    Comparison(
                        f"{label}: {NAMES[r]} − {NAMES['standard']}",
                        v,
                        v,
                        (r,),
                        b_rules=("standard",),
                        key=f"{v}:{r}",
                    )
                    for r in ("mcql", "qlambda")
                ]
            out.append(Comparison(f"on-line − {label}", online, v, rules, key=f"{v}:gap"))
    return out


def successful(arrays: Arrays, variant: str, rule: str) -> Estimate:
    """N: successful robots of 36, as a rate (× `CELLS` for robots), with its interval."""
    return cell_mean(arrays[(variant, rule)]["success"])


def distance(arrays: Arrays, variant: str) -> Estimate:
    """D = Σ_r |N_r − T1_r| in robots, with its interval (one resample for the three rules)."""
    t1 = np.array([TABLE_1[r] for r in RULES], dtype=float)

    def stat(m: list[Any]) -> Any:  # m[i]: (cells, resamples) cell means of rule i
        n = np.stack([CELLS * np.mean(x, axis=0) for x in m])  # (rules, resamples)
        return np.abs(n - t1[:, None]).sum(axis=0)

    return by_cell([arrays[(variant, r)]["success"] for r in RULES], stat)


def _has_rules(arrays: Arrays, variant: str) -> bool:
    return all((variant, r) in arrays for r in RULES)


def judgements(arrays: Arrays, quick: bool) -> dict[str, str]:
    """Rule 1 (a) per world and replay protocol, ``<variant>:within``: "holds" if every rule's
    mean N is within `WITHIN` robots of Table 1's, "does not hold" if not, "not judged" with
    fewer than 5 seeds or without the three rules."""
    out: dict[str, str] = {}
    for w in WORLDS:
        for p in REPLAY_PROTOCOLS:
            v = f"{tag(w)}{p}"
            if not _has_rules(arrays, v):
                out[f"{v}:within"] = "not judged"
                continue
            ns = [successful(arrays, v, r) for r in RULES]
            if min(e.n for e in ns) < MIN_JUDGED_SEEDS:
                out[f"{v}:within"] = "not judged"
                continue
            ok = all(
                abs(CELLS * e.value - TABLE_1[r]) <= WITHIN for e, r in zip(ns, RULES, strict=True)
            )
            out[f"{v}:within"] = "holds" if ok else "does not hold"
    return out


def reproduces(judged: dict[str, str], variant: str) -> str:
    """Rule 1 for one replay variant (``"summed"``, ``"v0.1-passes3"``) from its judgements."""
    within = judged.get(f"{variant}:within", "not judged")
    orders = [judged.get(f"{variant}:{r}", "not judged") for r in ("mcql", "qlambda")]
    if within == "not judged":
        return "not judged"
    if within == "does not hold" or any(fails(o) for o in orders):
        return "does not reproduce"
    # the orderings as pre-registered (4dc4bab, before issue 31's practical size): an interval
    # above 0 holds, whatever its size
    if all(as_preregistered(o) == HOLDS for o in orders):
        return "reproduces"
    return "inconclusive"


def verdict(judged: dict[str, str]) -> tuple[str, bool | None]:
    """Rule 3, the headline: summed or 3 passes reproduces Table 1 on the calibrated world."""
    words = [reproduces(judged, p) for p in ("summed", "passes3")]
    if all(w == "not judged" for w in words):
        return "not judged", None
    if "reproduces" in words:
        return "holds", True
    if all(w == "does not reproduce" for w in words):
        return "does not hold", False
    return "inconclusive", None


def _judged(arrays: Arrays, quick: bool) -> dict[str, str]:
    rules = DESIGN.rules(DESIGN.variants[0], quick)
    done = {c.key: compare(arrays, c)[1] for c in _comparisons(rules)}
    return {**done, **judgements(arrays, quick)}


def beside_table_1(arrays: Arrays, quick: bool) -> tuple[str, dict[str, Any]]:
    """The descriptive part: per world and protocol N per rule, D, rule 1 and rule 2 (the words
    of the keyed judgements), and finding 6's gap per rule (not judged)."""
    judged = _judged(arrays, quick)
    rows = [["paper (Table 1)", *(str(TABLE_1[r]) for r in RULES), "0", "—", "—"]]
    data: list[dict[str, Any]] = []
    per_rule: list[list[str]] = []
    for w in WORLDS:
        for p in PROTOCOLS:
            v = f"{tag(w)}{p}"
            if not _has_rules(arrays, v):
                continue
            ns = {r: successful(arrays, v, r) for r in RULES}
            d = distance(arrays, v)
            replay = p in REPLAY_PROTOCOLS
            rule1 = reproduces(judged, v) if replay else "—"
            rule2 = judged[f"{v}:gap"] if replay else "—"
            rows.append(
                [_label(w, p), *(ns[r].text(1, CELLS) for r in RULES), d.text(1), rule1, rule2]
            )
            data.append(
                {
                    "world": w,
                    "protocol": p,
                    "successful_of_36": {
                        r: {**ns[r].as_dict(), "robots": CELLS * ns[r].value} for r in RULES
                    },
                    "distance": d.as_dict(),
                    "reproduces_table_1": rule1,
                    "online_more_robust": rule2,
                }
            )
            if replay:
                for r in RULES:
                    a, b = arrays[(f"{tag(w)}online", r)], arrays[(v, r)]
                    e = mean_diff_by_cell(a["success"], b["success"])
                    per_rule.append([f"on-line − {_label(w, p)}", NAMES[r], e.text(2)])
    if len(rows) == 1:
        return "", {}
    header = ["protocol", *(f"{NAMES[r]} (of 36)" for r in RULES), "distance D", "rule 1", "rule 2"]
    text = (
        "**Table 1 beside each protocol**: successful robots of 36 per rule (mean over seeds, "
        "95 % bootstrap interval), the distance D = Σ |N − Table 1| in robots, rule 1 (reproduces "
        f"Table 1: every rule within ±{WITHIN} robots and MCQ-L, Q(λ) above standard) and rule 2 "
        f"(on-line more robust than that protocol):\n\n{md_table(header, rows)}\n\n"
        "Finding 6 per rule (success rate, on-line − replay protocol, paired by cell; not "
        f"judged):\n\n{md_table(['comparison', 'rule', 'Δ success rate'], per_rule)}"
    )
    return text, {"table_1": data, "judged_rules": judged}


def _setting(rules: tuple[str, ...]) -> str:
    return (
        "Backward replay as one supervised step on the trial's summed error "
        '(`replay_updates = "summed"`) and replayed three times (`replay_passes = 3`), new cells, '
        "beside today's replay (Fig. 4's runs) and on-line updates (Fig. 5's runs), on the "
        f"calibrated world and on v0.1's, rules {rules_text(rules)}"
    )


STUDY = Study(
    NAME,
    TITLE,
    DESIGN,
    _comparisons,
    lambda judged, rules: verdict(judged),
    "Replay as supervised learning (summed, or 3 passes) reproduces Table 1 on the calibrated "
    "world (rule 3)",
    _setting,
    PAPER,
    {"worlds": list(WORLDS), "table_1_paper": TABLE_1, "within": WITHIN},
    beside_table_1,
    judgements,
)


@experiment(NAME, TITLE, group="calibration", runs=DESIGN.runs(SEEDS), paper=PAPER)
def replay_updates(store: StoreLike, out: str | os.PathLike[str]) -> ExperimentResult:
    """Summed and 3-pass replay beside today's replay and on-line, on two worlds."""
    return run_study(STUDY, store, out)
