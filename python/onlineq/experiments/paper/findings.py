"""The findings table: every finding of the paper over seeds, measured (`analysis.paper_findings`),
drawn as a forest of intervals, and written as a table with its verdicts.

# References
Rummery & Niranjan (1994), Tables 1-3, Figs. 4-8, §5.3-§6.3.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from onlineq.experiments.analysis.experiment_result import (
    ExperimentResult,
    StoreLike,
    md_table,
    open_store,
    write_result,
)
from onlineq.experiments.analysis.grids import RULE_NAMES, RULES
from onlineq.experiments.analysis.paper_findings import (
    FAMILY,
    FINDINGS,
    MIN_SEEDS,
    measure_findings,
)
from onlineq.experiments.analysis.stats import Estimate, mean_over_seeds
from onlineq.experiments.sweeps.registry import experiment

__all__ = ["findings", "findings_table"]

TITLE = "The paper's findings over seeds: measured differences, intervals, verdicts"


def _robot_rows(label: str, robots: list[dict[str, Any]]) -> list[list[str]]:
    rows = []
    keys = [
        ("frozen, greedy, 200 steps", "frozen_200"),
        ("frozen, T = 0.01, 200 steps", "t001_200"),
        ("frozen, greedy, 100 steps", "frozen_100"),
    ]
    if robots and "learning_200" in robots[0]:
        keys.append(("still learning on-line, greedy, 200 steps", "learning_200"))
    for name, k in keys:
        cols = [
            mean_over_seeds([x[k][m] for x in robots])
            for m in ("goal", "crash", "timeout", "payoff")
        ]
        rows.append([label, name] + [c.text(1, 100.0) for c in cols[:3]] + [cols[3].text(3)])
    return rows


def _figure(results: list[dict[str, Any]], out: Path) -> str:
    from onlineq.plots import forest, new_figure, save

    skipped = [r["verdict"] == "not judged" for r in results]
    names = [
        f"{r['finding'].key}. {r['finding'].claim}" + (" (not judged)" if grey else "")
        for r, grey in zip(results, skipped, strict=True)
    ]
    scaled = []
    for r in results:
        f, e = r["finding"], r["estimate"]
        lo, hi = sorted((f.sign * e.lo / f.margin, f.sign * e.hi / f.margin))
        scaled.append(Estimate(f.sign * e.value / f.margin, lo, hi, e.n))
    method = results[0]["estimate"].method if results else ""
    fig = new_figure(11, 0.34 * len(results) + 1.4)
    ax = fig.subplots()
    forest(
        ax,
        names,
        scaled,
        target=0.0,
        tolerance=1.0,
        highlight=[r["verdict"] == "holds" for r in results],
        not_judged=skipped,
    )
    ax.set_xlabel(
        "Δ in units of the finding's margin m; right of 0 = the paper's direction; band: ±m"
    )
    ax.set_title(
        f"The paper's findings: measured Δ with 95 % intervals over seeds\n({method})\n"
        "red: holds; blue: does not hold or inconclusive; "
        f"grey, hollow: not judged (< {MIN_SEEDS} seeds)",
        fontsize=10,
    )
    save(fig, out / "findings.png")
    return "findings.png"


def _changed(text: str, before: str) -> str:
    """`text`, in bold when it differs from `before` (a verdict that changed)."""
    return f"**{text}**" if text != before else text


def findings_table(results: list[dict[str, Any]]) -> str:
    """The findings as a Markdown table: claim, Δ with its interval (and the interval's
    method), claimed sign, then the verdicts side by side: the rule of 2026-12-15 on its
    percentile-bootstrap interval, the revised rule, the revised rule Holm-adjusted over the
    family (docs/results.md, "The revised verdict rules"); a verdict that changed from the
    column before is in bold."""
    rows = []
    for r in results:
        f, e = r["finding"], r["estimate"]
        rows.append(
            [
                f.key,
                f.claim,
                f.quantity,
                f"{e.text(3)}{f.unit}",
                ("> 0" if f.sign > 0 else "< 0") + f" (m = {f.margin:g}{f.unit})",
                r["old_verdict"],
                _changed(r["verdict"], r["old_verdict"]),
                _changed(r["holm_verdict"], r["verdict"]),
            ]
        )
    method = results[0]["estimate"].method if results else ""
    head = [
        "#",
        "finding (paper)",
        "Δ",
        f"measured Δ [95 % CI: {method}]",
        "claim",
        "verdict, rule of 2026-12-15 (percentile bootstrap)",
        "verdict, revised rule",
        f"revised, Holm-adjusted ({FAMILY})",
    ]
    return md_table(head, rows)


def ours(m: dict[str, Any], png: str) -> str:
    """The forest, the findings table, the success rates and the robots' tests."""
    best = m["best_cell"]
    robots = md_table(
        ["robot", "test", "goal %", "crash %", "time-out %", "mean payoff"],
        _robot_rows("Table 3 robot (η = 2, λ = 0.25)", m["robots"])
        + _robot_rows(
            f"best on-line MCQ-L cell (η = {best['eta']:g}, λ = {best['lam']:g})", m["best_robots"]
        ),
    )
    rates = ", ".join(
        f"{mode} {RULE_NAMES[r]} {100 * m['rates'][mode][r]:.0f} %"
        for mode in ("replay", "online")
        for r in RULES
    )
    return (
        f"![{png}]({png})\n\n{findings_table(m['results'])}\n\n"
        f"Success rates over all cells and seeds: {rates}.\n\n"
        "The Table 3 robot of every seed and the best on-line MCQ-L cell's robots, on their seeds' "
        f"{m['rooms']} test rooms (mean over seeds [95 % CI]):\n\n{robots}"
    )


def _counts(results: list[dict[str, Any]], key: str) -> str:
    counts: dict[str, int] = {}
    for r in results:
        counts[r[key]] = counts.get(r[key], 0) + 1
    return ", ".join(f"{v} {k}" for k, v in sorted(counts.items(), key=lambda kv: -kv[1]))


def judge(m: dict[str, Any]) -> str:
    """How many findings got each verdict, unadjusted and Holm-adjusted (none judged below
    `MIN_SEEDS` seeds)."""
    res = m["results"]
    changed = sum(r["verdict"] != r["old_verdict"] for r in res)
    return (
        f"Over {m['seeds']} seed(s), by the revised rule: {_counts(res, 'verdict')}; "
        f"Holm-adjusted over the {FAMILY}: {_counts(res, 'holm_verdict')}; "
        f"{changed} verdict(s) differ from the rule of 2026-12-15"
        + (
            " (fewer than 5 seeds: not judged; run `onlineq reproduce --seeds 10`)."
            if m["seeds"] < MIN_SEEDS
            else "."
        )
    )


def data(m: dict[str, Any]) -> dict[str, Any]:
    """The JSON record: every finding with its estimate and verdict, and the robots' tests."""
    return {
        "seeds": m["seeds"],
        "rooms": m["rooms"],
        "family": FAMILY,
        "findings": [
            {
                "key": r["finding"].key,
                "claim": r["finding"].claim,
                "quantity": r["finding"].quantity,
                "sign": r["finding"].sign,
                "margin": r["finding"].margin,
                **r["estimate"].as_dict(),
                "verdict": r["verdict"],
                "holm_verdict": r["holm_verdict"],
                "p": r["p"],
                "p_holm": r["p_holm"],
                "old_ci95": r["old_estimate"].as_dict()["ci95"],
                "old_method": r["old_estimate"].method,
                "old_verdict": r["old_verdict"],
            }
            for r in m["results"]
        ],
        "rates": m["rates"],
        "table3_robots": m["robots"],
        "best_cell": m["best_cell"],
        "best_robots": m["best_robots"],
    }


@experiment("findings", TITLE, uses=("figure_4", "figure_5", "table_3", "figure_8"), paper=FINDINGS)
def findings(store: StoreLike, out: str | os.PathLike[str]) -> ExperimentResult:
    """Every finding of the paper as a measured difference with its interval and verdict."""
    st, out = open_store(store), Path(out)
    m = measure_findings(st)
    png = _figure(m["results"], out)
    setting = (
        f"The runs of Figs. 4, 5 and 8 and Table 3; {m['seeds']} seed(s) per cell. Rules, "
        'margins and the verdict rules: docs/results.md, "How each finding is judged" (2026-12-15) '
        'and "The revised verdict rules" (issue 31: Student-t intervals, practical size, Holm).'
    )
    paper = "The claims of §5.3-§6.3 as listed; the paper gives one robot per cell, no intervals."
    return write_result(
        out,
        "findings",
        ExperimentResult(
            "findings", TITLE, setting, ours(m, png), paper, judge(m), None, [png], data(m)
        ),
    )
