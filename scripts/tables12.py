"""Tables 1-2 over seeds, from a store: successful robots of 36 per seed (mean [95 % interval over
seeds], `stats.mean_over_seeds`), and the updates and trial length of the successful robots,
beside the paper's (docs/results.md, "Tables 1 and 2").

The report's `table_1` / `table_2` pool the robots of all seeds (e.g. 355/360); this prints the
per-seed counts the paper's "of 36" compares with. Only the paper's own cells are read (run ids of
Figs. 4-5's grid: no world pin, no option), so a store grown by other studies gives the same table.

    python scripts/tables12.py out/seeds5/store
"""

from __future__ import annotations

import sys

from onlineq import paper_data, results
from onlineq.experiments.grids import PAPER_ETAS, PAPER_LAMS
from onlineq.experiments.stats import mean_over_seeds

NAMES = {"standard": "Standard", "qlambda": "Q(λ)", "mcql": "MCQ-L"}
PAPER_CELL = r"(online|replay)-(standard|qlambda|mcql)-eta[0-9.]+-lam[0-9.]+-s[0-9]+"
HEADER = (
    "| | ours: successful of 36, mean over seeds [95 % CI] | per seed | ours: updates (M) "
    "| ours: length | paper: successful | paper: updates (M) | paper: length |"
)


def main(store: str) -> None:
    df = results.load(store)
    df = df[(df.state == "complete") & df.eta.isin(PAPER_ETAS) & df.lam.isin(PAPER_LAMS)]
    df = df[df.run_id.str.fullmatch(PAPER_CELL)].drop_duplicates("run_id")
    print(HEADER)
    print("|---|---|---|---|---|---|---|---|")
    for mode, label in (("replay", "replay"), ("online", "on-line")):
        paper = paper_data.TABLE_1 if mode == "replay" else paper_data.TABLE_2
        for rule in NAMES:
            d = df[(df["mode"] == mode) & (df.rule == rule)]
            cells = d.groupby("replicate").size()
            if not (cells == len(PAPER_ETAS) * len(PAPER_LAMS)).all():
                print(f"| {label}, {NAMES[rule]} | incomplete: {cells.tolist()} |")
                continue
            per = d.groupby("replicate").successful.sum()
            est = mean_over_seeds(per.astype(float).tolist())
            ok = d[d.successful]
            upd = ok.total_updates.mean() / 1e6 if len(ok) else float("nan")
            length = ok.final_trial_length.mean() if len(ok) else float("nan")
            p = paper[rule]
            seeds = " / ".join(str(int(x)) for x in per)
            print(
                f"| {label}, {NAMES[rule]} | {est.text(1)} | {seeds} | {upd:.2f} | {length:.1f} "
                f"| {p['successful']} | {p['updates_millions']} | {p['trial_length']} |"
            )


if __name__ == "__main__":
    main(sys.argv[1])
