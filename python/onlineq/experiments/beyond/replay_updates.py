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

from typing import Any

from onlineq.experiments.analysis.grid_studies import GridDesign, Variant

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
