"""The verdicts: one rule, one degenerate-case policy, for every judged difference (issue 31).

Every verdict of the reproduction (the paper's findings, the robustness table, the studies beyond
the paper) comes from `judge` (a claim "Δ > 0" or "Δ < 0" with a margin) or `judge_noninferior`
(a claim "Δ is not below −margin"), on an `Estimate` of `stats`. The rule is docs/results.md's,
"How each finding is judged".

**Degenerate cases** (one policy, here and nowhere else): *not judged* with fewer than
`MIN_JUDGED_SEEDS` seeds (or the caller's `min_seeds`), with no finite value, or with a bound that
is not finite (no interval: a statistic without a value on some leave-one-out subset or
resample). Seeds that all give the same value have a zero-width interval (`stats.Estimate`) and
are judged like any other interval: five or more seeds that agree exactly are evidence, not an
absence of it.

The words are the constants below; `holds` and `fails` read them (a study's overall word is
built from those, never from string prefixes of its own).

**The revised rule** (issue 31, docs/results.md "The revised verdict rules", written before the
code that applies it): for a claim "Δ > 0" with margin m and measured Δ̂, *holds* needs the
interval above 0 **and** Δ̂ ≥ m, else *holds, below the margin of practical size*; *does not hold
(reversed)* needs the interval below 0 and Δ̂ ≤ −m, else *does not hold (reversed, below the
margin of practical size)*; *does not hold (no difference)* if the interval contains 0 and lies
inside [−m, m]; *inconclusive* otherwise. The margins keep their values, each with its reason in
docs/results.md. Non-inferiority keeps its rule.

**Families** (the same page): the verdicts of a named family (the paper findings; the robustness
table per world; each study beyond the paper) are also given Holm-adjusted
(`statsmodels.stats.multitest.multipletests`, ``method="holm"``) on the p-values that match the
interval (`stats.Estimate.p_value`): the rule with "the interval lies above (below) 0" replaced by
"the adjusted p is below 0.05 and Δ̂ > 0 (< 0)"; the no-difference branch is not adjusted.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from onlineq.experiments.analysis.stats import MIN_JUDGED_SEEDS, Estimate

__all__ = [
    "ALPHA",
    "DOES_NOT_HOLD",
    "HOLDS",
    "HOLDS_BELOW_MARGIN",
    "INCONCLUSIVE",
    "MIN_JUDGED_SEEDS",
    "NOT_JUDGED",
    "NO_DIFFERENCE",
    "REVERSED",
    "REVERSED_BELOW_MARGIN",
    "Claim",
    "as_preregistered",
    "fails",
    "holds",
    "holm",
    "judge",
    "judge_family",
    "judge_noninferior",
    "judge_preregistered",
]

ALPHA = 0.05
"""The family-wise error of Holm's adjustment (and each interval's: 95 %)."""
HOLDS = "holds"
HOLDS_BELOW_MARGIN = "holds, below the margin of practical size"
"""The interval lies on the claim's side of 0, the measured Δ short of the margin."""
REVERSED = "does not hold (reversed)"
"""The interval lies on the other side of 0 than the claim (by at least the margin)."""
REVERSED_BELOW_MARGIN = "does not hold (reversed, below the margin of practical size)"
NO_DIFFERENCE = "does not hold (no difference)"
"""The interval lies inside [−margin, margin]: no difference of practical size."""
DOES_NOT_HOLD = "does not hold"
"""A non-inferiority claim that fails (the interval lies beyond the margin)."""
INCONCLUSIVE = "inconclusive"
NOT_JUDGED = "not judged"


def holds(verdict: str) -> bool:
    """Whether `verdict` is *holds* (not *holds, below the margin of practical size*)."""
    return verdict == HOLDS


def fails(verdict: str) -> bool:
    """Whether `verdict` is one of the *does not hold* words."""
    return verdict in (REVERSED, REVERSED_BELOW_MARGIN, NO_DIFFERENCE, DOES_NOT_HOLD)


def _oriented(e: Estimate, claim: str, margin: float, min_seeds: int) -> tuple[float, float] | None:
    """The interval turned so that the claim reads "Δ > …"; None: not to be judged (the
    degenerate cases of the module docstring)."""
    if claim not in (">", "<"):
        raise ValueError(f"claim = {claim!r}: must be '>' or '<'")
    if not margin >= 0:
        raise ValueError(f"margin = {margin}: must be >= 0")
    finite = all(math.isfinite(x) for x in (e.value, e.lo, e.hi))
    if e.n < min_seeds or not finite:
        return None
    return (e.lo, e.hi) if claim == ">" else (-e.hi, -e.lo)


def judge(
    e: Estimate,
    claim: str,
    margin: float,
    min_seeds: int = MIN_JUDGED_SEEDS,
    p_adjusted: float | None = None,
) -> str:
    """The verdict on a claim about a measured difference Δ (`e`), by the revised rule of
    docs/results.md (module docstring): for ``claim = ">"`` (Δ > 0) with Δ̂ = ``e.value``,
    *holds* if the interval lies above 0 and Δ̂ ≥ `margin` (else *holds, below the margin of
    practical size*); *does not hold (reversed)* if it lies below 0 and Δ̂ ≤ −`margin` (else
    *…reversed, below the margin…*); *does not hold (no difference)* if it lies inside
    [−margin, margin]; *inconclusive* otherwise; ``claim = "<"`` flips the signs. *not judged* in
    the degenerate cases. With `p_adjusted` (Holm's, `judge_family`), "the interval lies above
    (below) 0" reads "`p_adjusted` < `ALPHA` and Δ̂ > 0 (< 0)".
    """
    ci = _oriented(e, claim, margin, min_seeds)
    if ci is None:
        return NOT_JUDGED
    lo, hi = ci
    v = e.value if claim == ">" else -e.value
    if p_adjusted is None:
        above, below = lo > 0, hi < 0
    else:
        significant = math.isfinite(p_adjusted) and p_adjusted < ALPHA
        above, below = significant and v > 0, significant and v < 0
    if above:
        return HOLDS if v >= margin else HOLDS_BELOW_MARGIN
    if below:
        return REVERSED if v <= -margin else REVERSED_BELOW_MARGIN
    if lo >= -margin and hi <= margin:
        return NO_DIFFERENCE
    return INCONCLUSIVE


def as_preregistered(verdict: str) -> str:
    """A verdict of `judge` as the rule fixed on 2026-12-15 words it: an interval beyond 0 holds
    (or is reversed) whatever the size of Δ̂, so the two *below the margin* words lose that
    qualification; every other verdict is the same under both rules."""
    return {HOLDS_BELOW_MARGIN: HOLDS, REVERSED_BELOW_MARGIN: REVERSED}.get(verdict, verdict)


def judge_preregistered(
    e: Estimate, claim: str, margin: float, min_seeds: int = MIN_JUDGED_SEEDS
) -> str:
    """The rule fixed on 2026-12-15, before the 10-seed runs (shown beside the revised one):
    *holds* if the interval lies above 0, whatever its size; otherwise as `judge`."""
    return as_preregistered(judge(e, claim, margin, min_seeds))


def judge_noninferior(
    e: Estimate,
    claim: str,
    margin: float,
    min_seeds: int = MIN_JUDGED_SEEDS,
    p_adjusted: float | None = None,
) -> str:
    """The verdict on a *non-inferiority* claim about Δ (`e`): for ``claim = ">"`` ("Δ is not
    below −margin": A is at most `margin` worse than B) *holds* if the interval lies above
    −margin, *does not hold* if it lies below −margin, *inconclusive* otherwise; for
    ``claim = "<"`` ("Δ is not above +margin") the signs flip. *not judged* as in `judge`. With
    `p_adjusted` (Holm's), *holds* reads "`p_adjusted` < `ALPHA`" (the failing side is not
    adjusted)."""
    ci = _oriented(e, claim, margin, min_seeds)
    if ci is None:
        return NOT_JUDGED
    lo, hi = ci
    above = lo > -margin if p_adjusted is None else p_adjusted < ALPHA
    if above:
        return HOLDS
    if hi < -margin:
        return DOES_NOT_HOLD
    return INCONCLUSIVE


@dataclass(frozen=True)
class Claim:
    """One judged row of a family: an estimate, the claimed direction and margin, and whether
    it is a difference (`judge`) or a non-inferiority claim (`judge_noninferior`)."""

    estimate: Estimate
    claim: str
    margin: float
    noninferior: bool = False
    min_seeds: int = MIN_JUDGED_SEEDS

    def judged(self) -> bool:
        """Whether the row is judged at all (not a degenerate case)."""
        return _oriented(self.estimate, self.claim, self.margin, self.min_seeds) is not None

    def p_value(self) -> float:
        """The p-value that matches the interval (`stats.Estimate.p_value`): two-sided of
        "Δ = 0" for a difference, twice the one-sided of "Δ beyond the margin" for a
        non-inferiority claim; NaN when the row is not judged."""
        if not self.judged():
            return math.nan
        if not self.noninferior:
            return self.estimate.p_value()
        side = 1 if self.claim == ">" else -1
        return self.estimate.p_value(-side * self.margin, side=side)

    def verdict(self, p_adjusted: float | None = None) -> str:
        """The verdict, unadjusted or with Holm's adjusted p."""
        rule = judge_noninferior if self.noninferior else judge
        return rule(self.estimate, self.claim, self.margin, self.min_seeds, p_adjusted)


def holm(p_values: Sequence[float]) -> list[float]:
    """Holm's step-down adjustment (`statsmodels.stats.multitest.multipletests`,
    ``method="holm"``) over the finite p-values; NaN stays NaN and is not counted in the family."""
    from statsmodels.stats.multitest import multipletests

    finite = [i for i, p in enumerate(p_values) if math.isfinite(p)]
    out = [math.nan] * len(p_values)
    if finite:
        _, adjusted, _, _ = multipletests([p_values[i] for i in finite], ALPHA, method="holm")
        for i, q in zip(finite, adjusted, strict=True):
            out[i] = float(q)
    return out


def judge_family(claims: Sequence[Claim]) -> list[dict[str, object]]:
    """Every claim of a family judged unadjusted and Holm-adjusted: per claim ``{"verdict",
    "holm_verdict", "p", "p_holm"}`` (the rows not judged take no part in the family)."""
    ps = [c.p_value() for c in claims]
    adjusted = holm(ps)
    return [
        {
            "verdict": c.verdict(),
            "holm_verdict": c.verdict(q) if c.judged() else NOT_JUDGED,
            "p": p,
            "p_holm": q,
        }
        for c, p, q in zip(claims, ps, adjusted, strict=True)
    ]
