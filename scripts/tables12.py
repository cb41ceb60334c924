"""Tables 1-2 over seeds, from a store: successful robots of 36 per seed (mean [95 % interval over
seeds], `stats.mean_over_seeds`), and the updates and trial length of the successful robots,
beside the paper's (docs/results.md, "Tables 1 and 2").

The report's `table_1` / `table_2` pool the robots of all seeds (e.g. 355/360); this prints the
per-seed counts the paper's "of 36" compares with. Only the paper's own cells are read
(`grids.grid_cell` of Figs. 4-5's grid, found in the store), so a store grown by other studies
gives the same table.

    python scripts/tables12.py out/seeds5/store
"""

from __future__ import annotations

import sys

from onlineq import paper_data
from onlineq.experiments.analysis.grids import RULE_NAMES, RULES, axes, grid_cell
from onlineq.experiments.analysis.experiment_result import summaries
from onlineq.experiments.analysis.stats import mean_over_seeds
from onlineq.experiments.sweeps.store import Store

HEADER = (
    "| | ours: successful of 36, mean over seeds [95 % CI] | per seed | ours: updates (M) "
    "| ours: length | paper: successful | paper: updates (M) | paper: length |"
)


def main(path: str) -> None:
    st = Store.open(path)
    etas, lams = axes(st)
    print(HEADER)
    print("|---|---|---|---|---|---|---|---|")
    for mode, label in (("replay", "replay"), ("online", "on-line")):
        paper = paper_data.TABLE_1 if mode == "replay" else paper_data.TABLE_2
        for rule in RULES:
            runs = [
                s
                for e in etas
                for lam in lams
                for s in summaries(st, grid_cell(mode, rule, e, lam))
            ]
            per: dict[int, int] = {}
            for s in runs:
                per[s["replicate"]] = per.get(s["replicate"], 0) + bool(s["successful"])
            est = mean_over_seeds([float(per[k]) for k in sorted(per)])
            ok = [s for s in runs if s["successful"]]
            upd = sum(s["total_updates"] for s in ok) / len(ok) / 1e6 if ok else float("nan")
            length = sum(s["final_trial_length"] for s in ok) / len(ok) if ok else float("nan")
            p = paper[rule]
            seeds = " / ".join(str(per[k]) for k in sorted(per))
            name = f"{label}, {RULE_NAMES[rule]}"
            print(
                f"| {name} | {est.text(1)} | {seeds} | {upd:.2f} | {length:.1f} "
                f"| {p['successful']} | {p['updates_millions']} | {p['trial_length']} |"
            )


if __name__ == "__main__":
    main(sys.argv[1])
