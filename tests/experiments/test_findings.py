"""The findings' verdict rule and a quick run recomputed by hand from the store (issue 10)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from onlineq.experiments.analysis.paper_findings import FINDINGS, MIN_SEEDS, judge
from onlineq.experiments.analysis.stats import PERCENTILE, STUDENT_T, Estimate


@pytest.mark.parametrize(
    ("lo", "hi", "sign", "want"),
    [
        (0.01, 0.2, 1, "holds"),
        (-0.2, -0.01, 1, "does not hold (reversed)"),
        (-0.04, 0.04, 1, "does not hold (no difference)"),
        (-0.04, 0.2, 1, "inconclusive"),
        (-0.2, -0.01, -1, "holds"),
        (0.01, 0.2, -1, "does not hold (reversed)"),
        (-0.06, 0.01, -1, "inconclusive"),
    ],
)
def test_the_verdict_rule(lo: float, hi: float, sign: int, want: str) -> None:
    est = Estimate((lo + hi) / 2, lo, hi, 10)
    assert judge(est, sign, 0.05, 10) == want


def test_too_few_seeds_are_not_judged() -> None:
    assert judge(Estimate(0.5, 0.4, 0.6, 3), 1, 0.05, MIN_SEEDS - 1) == "not judged"
    assert judge(Estimate(0.5, 0.4, 0.6, 5), 1, 0.05, MIN_SEEDS) == "holds"


def test_the_findings_are_those_of_the_docs() -> None:
    text = (Path(__file__).parents[2] / "docs" / "results.md").read_text("utf-8")
    table = text[text.index("How each finding is judged") :]
    for f in FINDINGS:
        assert f"| {f.key} |" in table or (f.key in "6a6b6c" and "| 6a–c |" in table), f.key


@pytest.fixture(scope="module")
def quick(tmp_path_factory: pytest.TempPathFactory) -> Path:
    from onlineq.cli import main

    out = tmp_path_factory.mktemp("findings")
    assert main(["reproduce", "--quick", "--seeds", "2", "--out", str(out), "--no-progress"]) == 0
    return out


def test_a_quick_run_gives_the_differences_computed_by_hand(quick: Path) -> None:
    from onlineq.experiments import Store
    from onlineq.experiments.analysis.grids import QUICK_ETAS, QUICK_LAMS

    data = json.loads((quick / "findings.json").read_text())
    st = Store.open(quick / "store")
    by = {f["key"]: f for f in data["findings"]}

    def rate(mode: str, rule: str) -> np.ndarray:
        out = []
        for lam in QUICK_LAMS:
            for eta in QUICK_ETAS:
                cell = {"mode": mode, "rule": rule, "eta": eta, "lam": lam}
                out.append(np.mean([st.summary(r.run_id)["successful"] for r in st.find(cell)]))
        return np.asarray(out)

    assert by["3"]["value"] == pytest.approx(
        np.mean(rate("online", "mcql") - rate("online", "standard"))
    )
    pooled = np.mean(
        [rate("online", r) - rate("replay", r) for r in ("standard", "qlambda", "mcql")]
    )
    assert by["6"]["value"] == pytest.approx(pooled)
    f8 = [
        [st.summary(r.run_id)["final_steps"] for r in st.find(c)]
        for c in (
            {"mode": "online", "rule": "mcql", "eta": 1.0, "lam": 0.5},
            {"mode": "online", "rule": "mcql", "eta": 1.0, "lam": 0.5, "gamma": 1.0},
        )
    ]
    assert by["16"]["value"] == pytest.approx(np.mean(f8[1]) - np.mean(f8[0]))
    assert all(f["verdict"] == "not judged" for f in data["findings"])  # 2 seeds < 5
    for f in data["findings"]:  # the revised rule, Holm and the old rule: none judges 2 seeds
        assert f["holm_verdict"] == f["old_verdict"] == "not judged"
        assert f["method"] == STUDENT_T and f["old_method"] == PERCENTILE
    assert data["family"] == "paper findings"
    assert f"measured Δ [95 % CI: {STUDENT_T}]" in (quick / "findings.md").read_text()
    assert data["seeds"] == 2 and len(data["table3_robots"]) == 2
    for f in data["findings"]:
        lo, hi = f["ci95"]
        assert lo <= f["value"] <= hi


def test_the_learning_test_uses_the_test_rooms_of_evaluate() -> None:
    # `_learning_test` walks the "test-rooms" stream with a core World; its rooms must be the
    # rooms `onlineq.evaluate` / `trajectory` test on.
    import onlineq
    from onlineq import _core
    from onlineq.config import world_from

    agent = onlineq.train(onlineq.TrainConfig(trials=3, seed=4)).agent
    w = world_from("paper", 200)
    core = _core.World(w.to_core_json(), 7, "test-rooms")
    for k in range(4):
        if k > 0:
            core.reset()
        traj = onlineq.trajectory(agent, world=w, seed=7, index=k)
        room = traj.room if hasattr(traj, "room") else traj["room"]
        assert json.loads(core.room_json()) == room


def test_grids_of_unequal_seeds_are_cut_to_the_common_replicates() -> None:
    """10-seed on-line cells beside 5-seed replay-variant cells (the robustness rows ′): the
    estimates use replicates 0-4 of both, as if both had 5."""
    import importlib

    import numpy as np

    fd = importlib.import_module("onlineq.experiments.analysis.paper_findings")

    rng = np.random.default_rng(7)

    def grid(seeds: int) -> dict[str, dict[str, np.ndarray]]:
        return {
            r: {k: rng.random((36, seeds)) for k in ("success", "payoff", "updates", "above")}
            for r in fd.RULES
        }

    on, re = grid(10), grid(5)
    n, (on5, re5) = fd._common_seeds(on, re)
    assert n == 5
    assert all(a.shape == (36, 5) for g in (on5, re5) for m in g.values() for a in m.values())
    assert np.array_equal(on5["mcql"]["payoff"], on["mcql"]["payoff"][:, :5])
    est = fd._grid_estimates(on5, re5)
    cut = {r: {k: a[:, :5] for k, a in m.items()} for r, m in on.items()}
    assert est["6"].as_dict() == fd._grid_estimates(cut, re)["6"].as_dict()


def test_the_table_shows_the_old_new_and_holm_verdicts_with_changes_in_bold() -> None:
    """Finding 4 at 10 seeds: above 0 but short of its margin (0.044 < 0.05): it held by the rule
    of 2026-12-15 and holds only below the margin now; finding 8 holds by any rule."""
    from onlineq.experiments.analysis.paper_findings import judge_findings
    from onlineq.experiments.paper.findings import findings_table

    by = {f.key: f for f in FINDINGS}
    rng = np.random.default_rng(3)
    x4, x8 = 0.044 + 0.01 * rng.standard_normal(10), 0.39 + 0.02 * rng.standard_normal(10)
    from onlineq.experiments.analysis.stats import mean_over_seeds

    est = {"4": mean_over_seeds(x4), "8": mean_over_seeds(x8)}
    old = {k: mean_over_seeds(v, PERCENTILE) for k, v in (("4", x4), ("8", x8))}
    res = judge_findings([by["4"], by["8"]], est, old, {"4": 10, "8": 10})
    assert [r["old_verdict"] for r in res] == ["holds", "holds"]
    assert [r["verdict"] for r in res] == ["holds, below the margin of practical size", "holds"]
    assert res[0]["holm_verdict"] == res[0]["verdict"]  # both tiny p-values survive Holm
    table = findings_table(res)
    row4, row8 = (line for line in table.splitlines() if line.startswith(("| 4 |", "| 8 |")))
    assert "| holds | **holds, below the margin of practical size** |" in row4
    assert row8.endswith("| holds | holds | holds |")
