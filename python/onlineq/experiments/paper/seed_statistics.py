"""Beyond the paper: measured comparisons with intervals, from the runs of Figs. 4 and 5.

On-line vs replay per rule and pooled, MCQ-L and Q(λ) vs standard per mode: differences of
success rates with Newcombe 95 % intervals (`stats`).

# References
Rummery & Niranjan (1994), §6.2-§6.3 (the claims tested).
"""

from __future__ import annotations

import os
from pathlib import Path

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

__all__ = ["statistics"]

TITLE = "Beyond the paper: measured comparisons"
PAPER = paper_data.CLAIMS["statistics"]


@experiment("statistics", TITLE, uses=["figure_4", "figure_5"], paper=PAPER)
def statistics(store: StoreLike, out: str | os.PathLike[str]) -> ExperimentResult:
    """Measured comparisons: on-line vs replay per rule, MCQ-L and Q(λ) vs standard per mode."""
    st, out = open_store(store), Path(out)
    grids = {m: grid_results(st, m) for m in ("online", "replay")}
    comps: list[Comparison] = []
    for rule in RULES:
        comps.append(
            compare(
                f"on-line {RULE_NAMES[rule]}",
                successes(grids["online"], rule),
                f"replay {RULE_NAMES[rule]}",
                successes(grids["replay"], rule),
            )
        )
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
    for mode in ("online", "replay"):
        for rule in ("mcql", "qlambda"):
            comps.append(
                compare(
                    f"{mode} {RULE_NAMES[rule]}",
                    successes(grids[mode], rule),
                    f"{mode} Standard",
                    successes(grids[mode], "standard"),
                )
            )
    rates = [
        [f"{m} {RULE_NAMES[r]}", successes(grids[m], r).text()]
        for m in ("online", "replay")
        for r in RULES
    ]
    ours = (
        "Success rates (Wilson 95 % intervals):\n\n"
        + md_table(["group", "successful"], rates)
        + "\n\nComparisons (difference of rates, Newcombe 95 % interval):\n\n"
        + "\n".join(f"- {c.text()}" for c in comps)
    )
    pooled_word = {
        "higher": "on-line measurably more robust",
        "lower": "replay measurably more robust",
    }.get(comps[3].verdict, "no clear difference")
    online_better = comps[3].verdict == "higher"
    beats = [c for c in comps[4:] if c.verdict == "higher"]
    verdict = (
        f"On-line vs replay over all rules: {comps[3].diff:+.2f} "
        f"[{comps[3].ci[0]:+.2f}, {comps[3].ci[1]:+.2f}] ({pooled_word}); "
        f"{len(beats)} of 4 rule-vs-standard comparisons show a clear advantage over standard."
    )
    n_per = pooled["online"].n // len(RULES)
    data = {
        "seeds": st.config.seeds,
        "robots_per_rule_and_mode": n_per,
        "comparisons": [
            {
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
            for c in comps
        ],
    }
    return write_result(
        out,
        "statistics",
        ExperimentResult(
            "statistics",
            TITLE,
            f"{st.config.seeds} seed(s) per cell, {n_per} robots per rule and mode. A rate is "
            "the fraction of robots with final payoff > 0.95; with one seed the robots differ "
            "by (η, λ), so a rate measures robustness to the parameters.",
            ours,
            claims(PAPER),
            verdict,
            online_better and len(beats) >= 2,
            [],
            data,
        ),
    )
