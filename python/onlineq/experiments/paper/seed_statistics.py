"""Beyond the paper: measured comparisons with intervals, from the runs of Figs. 4 and 5.

On-line vs replay per rule and pooled, MCQ-L and Q(λ) vs standard per mode: differences of
success rates with Newcombe 95 % intervals (`stats`).

# References
Rummery & Niranjan (1994), §6.2-§6.3 (the claims tested).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from onlineq import paper_data
from onlineq.experiments.analysis.experiment_result import (
    ExperimentResult,
    StoreLike,
    claims,
    md_table,
    open_store,
    write_result,
)
from onlineq.experiments.analysis.grids import RULE_NAMES, RULES, grid_results, successes
from onlineq.experiments.analysis.stats import Comparison, Rate, compare
from onlineq.experiments.sweeps.registry import experiment
from onlineq.experiments.sweeps.store import Store

__all__ = ["statistics"]

TITLE = "Beyond the paper: measured comparisons"
PAPER = paper_data.CLAIMS["statistics"]


_MODES = ("online", "replay")


def measure(st: Store) -> dict[str, Any]:
    """The success rates per mode and rule, and the comparisons: on-line vs replay per rule and
    pooled (``comparisons[3]``), then MCQ-L and Q(λ) vs standard per mode."""
    grids = {m: grid_results(st, m) for m in _MODES}
    comps: list[Comparison] = [
        compare(
            f"on-line {RULE_NAMES[rule]}",
            successes(grids["online"], rule),
            f"replay {RULE_NAMES[rule]}",
            successes(grids["replay"], rule),
        )
        for rule in RULES
    ]
    pooled = {
        m: Rate(
            sum(successes(grids[m], r).successes for r in RULES),
            sum(successes(grids[m], r).n for r in RULES),
        )
        for m in grids
    }
    comps.append(
        compare("on-line (all rules)", pooled["online"], "replay (all rules)", pooled["replay"])
    )
    comps += [
        compare(
            f"{mode} {RULE_NAMES[rule]}",
            successes(grids[mode], rule),
            f"{mode} Standard",
            successes(grids[mode], "standard"),
        )
        for mode in _MODES
        for rule in ("mcql", "qlambda")
    ]
    rates = [[f"{m} {RULE_NAMES[r]}", successes(grids[m], r).text()] for m in _MODES for r in RULES]
    return {
        "seeds": st.config.seeds,
        "n_per": pooled["online"].n // len(RULES),
        "rates": rates,
        "comparisons": comps,
    }


def judge(comps: list[Comparison]) -> tuple[str, bool]:
    """The pooled on-line vs replay difference and how many rule-vs-standard comparisons show a
    clear advantage; holds if on-line is higher and at least two of four beat standard."""
    pooled_word = {
        "higher": "on-line measurably more robust",
        "lower": "replay measurably more robust",
    }.get(comps[3].verdict, "no clear difference")
    beats = [c for c in comps[4:] if c.verdict == "higher"]
    verdict = (
        f"On-line vs replay over all rules: {comps[3].diff:+.2f} "
        f"[{comps[3].ci[0]:+.2f}, {comps[3].ci[1]:+.2f}] ({pooled_word}); "
        f"{len(beats)} of 4 rule-vs-standard comparisons show a clear advantage over standard."
    )
    return verdict, comps[3].verdict == "higher" and len(beats) >= 2


def _record(c: Comparison) -> dict[str, Any]:
    return {
        "a": c.label_a,
        "b": c.label_b,
        "a_successes": c.a.successes,
        "a_n": c.a.n,
        "b_successes": c.b.successes,
        "b_n": c.b.n,
        "diff": c.diff,
        "ci95": list(c.ci),
        "verdict": c.verdict,
    }


@experiment("statistics", TITLE, uses=["figure_4", "figure_5"], paper=PAPER)
def statistics(store: StoreLike, out: str | os.PathLike[str]) -> ExperimentResult:
    """Measured comparisons: on-line vs replay per rule, MCQ-L and Q(λ) vs standard per mode."""
    st, out = open_store(store), Path(out)
    m = measure(st)
    comps = m["comparisons"]
    verdict, holds = judge(comps)
    ours = (
        "Success rates (Wilson 95 % intervals):\n\n"
        + md_table(["group", "successful"], m["rates"])
        + "\n\nComparisons (difference of rates, Newcombe 95 % interval):\n\n"
        + "\n".join(f"- {c.text()}" for c in comps)
    )
    setting = (
        f"{m['seeds']} seed(s) per cell, {m['n_per']} robots per rule and mode. A rate is "
        "the fraction of robots with final payoff > 0.95; with one seed the robots differ "
        "by (η, λ), so a rate measures robustness to the parameters."
    )
    data = {
        "seeds": m["seeds"],
        "robots_per_rule_and_mode": m["n_per"],
        "comparisons": [_record(c) for c in comps],
    }
    return write_result(
        out,
        "statistics",
        ExperimentResult(
            "statistics", TITLE, setting, ours, claims(PAPER), verdict, holds, [], data
        ),
    )
