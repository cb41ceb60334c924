"""The paper's experiments: `reproduce --quick` end to end, tables against their logs, contours."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest
from exp_helpers import tiny

from onlineq import paper_data
from onlineq.experiments import (
    EXPERIMENTS,
    MissingRunsError,
    figure_4,
    figure_8,
    table_1,
)
from onlineq.experiments.analysis.cells import payoff_at_updates
from onlineq.experiments.analysis.grids import PAPER_ETAS, PAPER_LAMS, QUICK_ETAS, QUICK_LAMS, RULES
from onlineq.experiments.sweeps.runner import final_window, run_sweep
from onlineq.experiments.sweeps.spec import SweepConfig
from onlineq.experiments.sweeps.store import Store, read_log
from onlineq.reproduce import reproduce


def test_reproduce_quick_writes_every_experiment(quick: Path) -> None:
    for name in EXPERIMENTS:
        assert (quick / f"{name}.json").is_file() and (quick / f"{name}.md").is_file(), name
        if name.startswith("figure"):
            png = (quick / f"{name}.png").read_bytes()
            assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000, name
    md = (quick / "report.md").read_text()
    for title in (
        "Figure 4",
        "Figure 5",
        "Table 1",
        "Table 2",
        "Figure 6",
        "Table 3",
        "Figure 7",
        "Figure 8",
        "Beyond the paper: measured comparisons",
        "The paper's findings over seeds",
    ):
        assert f"## {title}" in md, title
    from onlineq.experiments import REGISTRY

    # one section per experiment of the paper group: its own runs' and the derived ones
    assert md.count("**Verdict.**") == len(EXPERIMENTS) + sum(
        1 for e in REGISTRY.values() if e.group == "paper" and e.derived
    )
    assert "onlineq version" in md and "cores" in md and "wall time" in md
    html = (quick / "report.html").read_text()
    srcs = re.findall(r'<img [^>]*src="([^"]+)"', html)
    images = sorted([*quick.glob("*.png"), *quick.glob("*.gif")])
    assert len(srcs) == len(images) >= 6
    assert all(s.startswith(("data:image/png;base64,", "data:image/gif;base64,")) for s in srcs)
    assert "<table>" in html and "Table 3" in html


def test_quick_contours_have_a_cell_per_grid_point(quick: Path) -> None:
    for name in ("figure_4", "figure_5"):
        data = json.loads((quick / f"{name}.json").read_text())
        for rule in RULES:
            cells = data["rules"][rule]["cells"]
            assert len(cells) == 9
            assert {(c["eta"], c["lam"]) for c in cells} == {
                (e, v) for e in (0.5, 2.0, 4.0) for v in (0.0, 0.5, 1.0)
            }
    f6 = json.loads((quick / "figure_6.json").read_text())
    assert len(f6["rules"]["mcql"]["cells"]) == 9
    assert f6["updates_threshold"] == pytest.approx(1.5e6 * 300 / 50_000)


def _recount(store: Path, mode: str) -> dict[str, tuple[int, int, list[float]]]:
    """Successes per rule over the grid, recomputed from the raw logs (not the summaries)."""
    st = Store.open(store)
    etas, lams = (QUICK_ETAS, QUICK_LAMS) if st.config.quick else (PAPER_ETAS, PAPER_LAMS)
    out = {}
    for rule in RULES:
        runs = [
            r
            for r in st.runs
            if r.cell.get("mode") == mode
            and r.cell.get("rule") == rule
            and set(r.cell) == {"mode", "rule", "eta", "lam"}
            and r.cell["eta"] in etas
            and r.cell["lam"] in lams
        ]
        succ, upd = 0, []
        for r in runs:
            log = read_log(store / "runs" / r.run_id / "log.parquet")
            w = final_window(r.config.trials)
            if float(np.mean(log["payoff"][-w:])) > 0.95:
                succ += 1
                upd.append(log["updates"].sum() / 1e6)
        out[rule] = (succ, len(runs), upd)
    return out


def test_tables_1_and_2_match_the_logs(quick: Path) -> None:
    for name, mode in (("table_1", "replay"), ("table_2", "online")):
        data = json.loads((quick / f"{name}.json").read_text())
        recount = _recount(quick / "store", mode)
        for row in data["rows"]:
            succ, n, upd = recount[row["rule"]]
            assert (row["successful"], row["robots"], row["cells"]) == (succ, n, 9)
            if upd:
                assert row["updates_millions"] == pytest.approx(float(np.mean(upd)))
            else:
                assert row["updates_millions"] is None
        assert data["paper"] == (paper_data.TABLE_1 if mode == "replay" else paper_data.TABLE_2)


def test_table_3_counts_add_up(quick: Path) -> None:
    data = json.loads((quick / "table_3.json").read_text())
    rows = data["robots"][0]["rows"]
    assert [(r["max_steps"], r["temperature"]) for r in rows] == [
        (m, t) for m in (100, 200, 500) for t in (0.0, 0.01)
    ]
    for r in rows:
        assert r["goal"] + r["crash"] + r["timeout"] == r["rooms"] == 100
        assert 0.0 <= r["payoff"] <= 1.0
    # the same greedy robot on the same rooms can only gain goals with more steps allowed
    greedy = [r for r in rows if r["temperature"] == 0.0]
    assert greedy[0]["goal"] <= greedy[1]["goal"] <= greedy[2]["goal"]
    assert greedy[0]["crash"] <= greedy[1]["crash"] <= greedy[2]["crash"]


def test_figure_8_compares_the_two_discounts(quick: Path) -> None:
    data = json.loads((quick / "figure_8.json").read_text())
    assert set(data["variants"]) == {"0.99", "1"}
    st = Store.open(quick / "store")
    for v in data["variants"].values():
        s = st.summary(v["run_ids"][0])
        assert s["config"]["gamma"] == v["gamma"] and v["final_payoff"] == s["final_payoff"]


def test_rerunning_reproduce_recomputes_no_run(quick: Path) -> None:
    before = {p.parent.name: p.stat().st_mtime_ns for p in quick.glob("store/runs/*/summary.json")}
    reproduce(quick, quick=True, workers=2, progress=False)
    after = {p.parent.name: p.stat().st_mtime_ns for p in quick.glob("store/runs/*/summary.json")}
    assert after == before and len(before) == 57


def test_full_grid_contours_have_36_cells(tmp_path: Path) -> None:
    """The full (non-quick) grid, with tiny robots: 36 cells per rule, and Table 1 from them."""
    cfg = SweepConfig(experiments=["figure_4", "table_1"], base=tiny(trials=10, max_steps=20))
    run_sweep(cfg, tmp_path / "store", workers=2, progress=False)
    f4 = figure_4(tmp_path / "store", tmp_path)
    for rule in RULES:
        cells = f4.data["rules"][rule]["cells"]
        assert len(cells) == 36 and sum(c["n"] for c in cells) == 36
    t1 = table_1(tmp_path / "store", tmp_path)
    assert [r["robots"] for r in t1.data["rows"]] == [36, 36, 36]
    recount = _recount(tmp_path / "store", "replay")
    assert [r["successful"] for r in t1.data["rows"]] == [recount[r][0] for r in RULES]
    # experiments whose runs this store lacks say so
    with pytest.raises(MissingRunsError, match="no run for cell"):
        figure_8(tmp_path / "store", tmp_path)


def test_payoff_at_updates_takes_the_window_ending_at_the_threshold() -> None:
    payoff = np.array([0.0, 0.1, 0.2, 0.3, 0.4, 0.5])
    updates = np.array([10, 10, 10, 10, 10, 10])  # cumulative 10, 20, ..., 60
    assert payoff_at_updates(payoff, updates, 30, 2) == (pytest.approx(0.15), 2, True)
    assert payoff_at_updates(payoff, updates, 31, 2) == (pytest.approx(0.25), 3, True)
    assert payoff_at_updates(payoff, updates, 5, 3) == (pytest.approx(0.0), 0, True)
    assert payoff_at_updates(payoff, updates, 1000, 2) == (pytest.approx(0.45), 5, False)
