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

from onlineq.experiments.analysis.stats import MIN_JUDGED_SEEDS, Estimate

__all__ = [
    "DOES_NOT_HOLD",
    "HOLDS",
    "INCONCLUSIVE",
    "MIN_JUDGED_SEEDS",
    "NOT_JUDGED",
    "NO_DIFFERENCE",
    "REVERSED",
    "fails",
    "holds",
    "judge",
    "judge_noninferior",
]

HOLDS = "holds"
REVERSED = "does not hold (reversed)"
"""The interval lies on the other side of 0 than the claim."""
NO_DIFFERENCE = "does not hold (no difference)"
"""The interval lies inside [−margin, margin]: no difference of practical size."""
DOES_NOT_HOLD = "does not hold"
"""A non-inferiority claim that fails (the interval lies beyond the margin)."""
INCONCLUSIVE = "inconclusive"
NOT_JUDGED = "not judged"


def holds(verdict: str) -> bool:
    """Whether `verdict` is *holds*."""
    return verdict == HOLDS


def fails(verdict: str) -> bool:
    """Whether `verdict` is one of the *does not hold* words."""
    return verdict in (REVERSED, NO_DIFFERENCE, DOES_NOT_HOLD)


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


def judge(e: Estimate, claim: str, margin: float, min_seeds: int = MIN_JUDGED_SEEDS) -> str:
    """The verdict on a claim about a measured difference Δ (`e`), by the rule of docs/results.md:

    for ``claim = ">"`` (Δ > 0) *holds* if the interval lies above 0; *does not hold (reversed)*
    if it lies below 0; *does not hold (no difference)* if it lies inside [−margin, margin];
    *inconclusive* otherwise. ``claim = "<"`` flips the signs. *not judged* in the degenerate
    cases (module docstring).
    """
    ci = _oriented(e, claim, margin, min_seeds)
    if ci is None:
        return NOT_JUDGED
    lo, hi = ci
    if lo > 0:
        return HOLDS
    if hi < 0:
        return REVERSED
    if lo >= -margin and hi <= margin:
        return NO_DIFFERENCE
    return INCONCLUSIVE


def judge_noninferior(
    e: Estimate, claim: str, margin: float, min_seeds: int = MIN_JUDGED_SEEDS
) -> str:
    """The verdict on a *non-inferiority* claim about Δ (`e`): for ``claim = ">"`` ("Δ is not
    below −margin": A is at most `margin` worse than B) *holds* if the interval lies above
    −margin, *does not hold* if it lies below −margin, *inconclusive* otherwise; for
    ``claim = "<"`` ("Δ is not above +margin") the signs flip. *not judged* as in `judge`."""
    ci = _oriented(e, claim, margin, min_seeds)
    if ci is None:
        return NOT_JUDGED
    lo, hi = ci
    if lo > -margin:
        return HOLDS
    if hi < -margin:
        return DOES_NOT_HOLD
    return INCONCLUSIVE
