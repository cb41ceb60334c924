"""Smoke test of ``onlineq reproduce --quick --beyond``: every experiment of group "beyond" runs
on its quick budget, writes its section, and its numbers are recomputed here from the store and
its side runs; a second invocation recomputes nothing. Plus the continuing study's own measures
on synthetic windows."""

from __future__ import annotations

import importlib
import json
import math
from pathlib import Path

import numpy as np
import pytest

from onlineq.cli import main
from onlineq.experiments import run_experiments
from onlineq.experiments.sweeps.registry import REGISTRY
from onlineq.experiments.sweeps.side_runs import load_side, side_compute, side_dir
from onlineq.experiments.sweeps.store import Store

cw = importlib.import_module("onlineq.experiments.beyond.continuing_world")
tr = importlib.import_module("onlineq.experiments.beyond.tabular_rules")
BEYOND = ["replay_momentum", "continuing_world", "tabular_rules", "modern_rules"]
VERDICTS = {"holds", "does not hold", "inconclusive", "not judged"}


@pytest.fixture(scope="module")
def beyond(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("beyond")
    args = ["reproduce", "--quick", "--beyond", "--out", str(out), "--workers", "2"]
    assert main([*args, "--no-progress"]) == 0
    return out


def test_the_beyond_group_is_these_experiments_in_report_order() -> None:
    assert [n for n, e in REGISTRY.items() if e.group == "beyond"] == BEYOND
    assert [n for n, e in REGISTRY.items() if e.group == "baselines"] == ["dqn_baseline"]


def test_every_beyond_experiment_writes_its_section(beyond: Path) -> None:
    md = (beyond / "report.md").read_text()
    for name in BEYOND:
        exp = REGISTRY[name]
        assert f"## {exp.title}" in md
        section = (beyond / f"{name}.md").read_text()
        assert section.count("**Verdict.**") == 1 and "**Setting.**" in section
        assert (beyond / f"{name}.png").stat().st_size > 10_000
        data = json.loads((beyond / f"{name}.json").read_text())
        assert data["verdict"].split(" (")[0] in VERDICTS
        # fewer than 5 seeds (the quick side runs): shown, not judged
        if name in ("continuing_world", "tabular_rules"):
            assert data["verdict"] == "not judged"
    assert "## Figure 4" in md  # --beyond adds to the paper's experiments
    # the header's compute counts the side runs too
    count, seconds = side_compute(Store.open(beyond / "store"))
    assert count > 0 and f"; side runs {seconds:.1f} s (sum over {count})" in md


def test_replay_momentum_rates_are_the_stores(beyond: Path) -> None:
    st = Store.open(beyond / "store")
    data = json.loads((beyond / "replay_momentum.json").read_text())
    for v in data["variants"]:
        ids = [rid for cell in v["run_ids"] for rid in cell]
        assert len(ids) == 2 * 10  # 2 quick cells x 10 seeds
        rate = np.mean([st.summary(rid)["successful"] for rid in ids])
        assert v["success"]["value"] == pytest.approx(rate)
        if v["variant"].startswith("replay-mu"):
            assert all(st.spec(rid).config.momentum > 0 for rid in ids)
        else:
            assert all(st.spec(rid).config.momentum == 0 for rid in ids)


def test_continuing_learners_are_paired_with_the_episodic_robots(beyond: Path) -> None:
    st = Store.open(beyond / "store")
    data = json.loads((beyond / "continuing_world.json").read_text())
    learners, frozen, robots = cw.side_runs(st)
    assert len(learners) == len(cw.GAMMAS) * len(cw.LEARNERS) * cw.QUICK_SIDE_SEEDS
    by_rep = {r.replicate: r for r in robots}
    for run in learners:
        rep = int(run.key.rsplit("-s", 1)[1])
        assert run.spec["config"]["seed"] == by_rep[rep].seed  # robot k's weights and rooms
    for run in frozen:
        rid = run.spec["agent_run"]
        assert run.spec["agent_sha256"] == st.summary(rid)["files"]["agent.npz"]
    # the table's frozen rates are the side runs' own counts
    d = side_dir(st, "continuing_world-frozen")
    goals = [cw.rates(load_side(d, r), None)["goals"] for r in frozen]
    assert data["frozen"]["goals"]["value"] == pytest.approx(np.mean(goals))
    # Δ payoff: the learner's payoff rate minus its own episodic robot's, seed by seed
    ref = {f"s{i}": p for i, p in enumerate(data["frozen"]["per_seed"])}
    for row in data["learners"]:
        diffs = [p["payoff"] - ref[f"s{i}"]["payoff"] for i, p in enumerate(row["per_seed"])]
        assert row["diff_payoff"]["value"] == pytest.approx(np.mean(diffs))


def test_tabular_rates_are_the_side_runs(beyond: Path) -> None:
    st = Store.open(beyond / "store")
    data = json.loads((beyond / "tabular_rules.json").read_text())
    runs, keys = tr.side_runs(st)
    d = side_dir(st, "tabular_rules")
    specs = {r.key: r for r in runs}
    assert len(runs) == len(tr.ENVS) * 2 * 4 * 2 * tr.QUICK_SEEDS
    for row in data["rows"]:
        label = next(e.label for e in tr.ENVS if e.label == row["env"])
        grid = keys[(label, row["exploration"], row["rule"])]
        at = [int(load_side(d, specs[k])["converged_at"]) for cell in grid for k in cell]
        assert row["converged"]["value"] == pytest.approx(np.mean([a >= 0 for a in at]))


def test_a_second_analysis_recomputes_no_side_run(
    beyond: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    side = beyond / "store" / "side"
    before = {p: p.stat().st_mtime_ns for p in side.rglob("*.json")}
    assert len(before) == 24 + 3 + 96
    capsys.readouterr()
    results = run_experiments(beyond / "store", beyond, ["continuing_world", "tabular_rules"])
    assert [r.name for r in results] == ["continuing_world", "tabular_rules"]
    assert "side runs" not in capsys.readouterr().out
    assert {p: p.stat().st_mtime_ns for p in side.rglob("*.json")} == before


def _windows(goals: list[int], crashes: list[int], steps: int = 1000) -> dict[str, np.ndarray]:
    n = len(goals)
    return {
        "window_steps": np.full(n, steps),
        "goals": np.asarray(goals),
        "crashes": np.asarray(crashes),
        "timeouts": np.zeros(n, dtype=int),
        "payoff": np.asarray(goals, dtype=float),
        "diverged_at": np.asarray(-1),
    }


def test_continuing_rates_over_the_last_tenth() -> None:
    res = _windows([0] * 18 + [30, 40], [80] * 18 + [2, 4])
    late = cw.rates(res, 0.1)
    assert (late["goals"], late["crashes"]) == (35.0, 3.0)
    whole = cw.rates(res, None)
    assert whole["goals"] == pytest.approx(70 / 20) and whole["crashes"] == pytest.approx(1446 / 20)
    diverged = {**res, "diverged_at": np.asarray(1234)}
    assert all(math.isnan(v) for v in cw.rates(diverged, 0.1).values())


def test_continuing_verdict_needs_both_goals_and_crashes() -> None:
    assert cw.verdict("holds", "holds") == ("holds", True)
    assert cw.verdict("holds", "does not hold") == ("does not hold", False)
    assert cw.verdict("inconclusive", "holds") == ("inconclusive", None)
    assert cw.verdict("holds", "not judged") == ("not judged", None)
