"""The grid studies beyond the paper (`replay_momentum`, `modern_rules`): their cells reuse the
paper's runs exactly, their comparisons are the numbers they say, their verdicts follow the rules
of their docstrings."""

from __future__ import annotations

import importlib
from itertools import product

import numpy as np
import pytest

from onlineq.experiments.analysis.grid_studies import QUICK_BUDGET, Comparison, compare
from onlineq.experiments.analysis.grids import grid_runs
from onlineq.experiments.sweeps.registry import REGISTRY
from onlineq.experiments.sweeps.spec import SweepConfig

rm = importlib.import_module("onlineq.experiments.beyond.replay_momentum")
mr = importlib.import_module("onlineq.experiments.beyond.modern_rules")


def test_momentum_zero_and_online_are_the_paper_grids_own_cells() -> None:
    cells = REGISTRY["replay_momentum"].cells(False)
    for mode in ("replay", "online"):
        paper = grid_runs(mode).cells(False)
        assert all(c in cells for c in paper)  # the same dicts: the same runs, no momentum key
    momentum = [c for c in cells if "momentum" in c]
    assert len(momentum) == 2 * 108 and {c["momentum"] for c in momentum} == {0.5, 0.9}
    assert len(cells) == 4 * 108
    # one sweep with the paper: the shared cells are one run each, with the study's seeds
    cfg = SweepConfig(experiments=["figure_4", "figure_5", "replay_momentum"])
    ids = [r.run_id for r in cfg.expand()]
    assert len(ids) == len(set(ids)) == 4 * 108 * rm.SEEDS
    assert "replay-mcql-eta2-lam0.25-s9" in ids and "replay-mcql-eta2-lam0.25-momentum0.9-s9" in ids


def test_modern_rules_reuse_fig5_for_standard_and_mcql_and_add_the_rest() -> None:
    cells = REGISTRY["modern_rules"].cells(False)
    fig5 = grid_runs("online").cells(False)
    assert [c for c in fig5 if c["rule"] != "qlambda"] == [c for c in cells if c in fig5]
    obgd = [c for c in cells if c.get("step_size") == "obgd"]
    assert len(obgd) == 3 * 3 * 36 and {c["rule"] for c in obgd} == {"standard", "mcql", "expected"}
    assert all(c["kappa"] in (1.0, 2.0, 4.0) for c in obgd)
    assert sum(c["rule"] == "expected" and "step_size" not in c for c in cells) == 36
    SweepConfig(experiments=["modern_rules"])  # every cell is a valid TrainConfig


def test_quick_cells_are_tiny_and_valid() -> None:
    for name in ("replay_momentum", "modern_rules"):
        quick = REGISTRY[name].cells(True)
        assert quick and all(c.items() >= QUICK_BUDGET.items() for c in quick)
        runs = SweepConfig(experiments=[name], quick=True).expand()
        assert all(r.config.trials == QUICK_BUDGET["trials"] for r in runs)
        assert len(runs) <= 100


def _arrays(values: dict[tuple[str, str], float], cells: int = 6, seeds: int = 8) -> dict:
    rng = np.random.default_rng(3)
    out = {}
    for key, p in values.items():
        success = (rng.random((cells, seeds)) < p).astype(float)
        final = 0.9 + 0.1 * success + rng.normal(0, 0.01, (cells, seeds))
        out[key] = {"success": success, "final": final, "diverged": np.zeros((cells, seeds))}
    return out


def test_compare_is_the_mean_over_cells_of_the_per_cell_difference() -> None:
    arrays = _arrays(
        {("a", "mcql"): 0.9, ("b", "mcql"): 0.2, ("a", "standard"): 0.5, ("b", "standard"): 0.5}
    )
    e, verdict = compare(arrays, Comparison("a − b", "a", "b", ("mcql",)))
    want = (arrays[("a", "mcql")]["success"] - arrays[("b", "mcql")]["success"]).mean()
    assert e.value == pytest.approx(want) and e.lo > 0 and verdict == "holds"
    # pooled over rules: the cells of both rules stacked
    e2, _ = compare(arrays, Comparison("a − b", "a", "b", ("mcql", "standard")))
    diff = [arrays[("a", r)]["success"] - arrays[("b", r)]["success"] for r in ("mcql", "standard")]
    assert e2.value == pytest.approx(np.concatenate(diff).mean())
    # between rules: a's mcql against a's standard
    e3, _ = compare(arrays, Comparison("x", "a", "a", ("mcql",), b_rules=("standard",)))
    assert e3.value == pytest.approx(
        (arrays[("a", "mcql")]["success"] - arrays[("a", "standard")]["success"]).mean()
    )
    # spread: s.d. over cells of the cell means
    e4, _ = compare(arrays, Comparison("s", "b", "a", ("mcql",), "spread", ">", 0.01))
    sd = lambda k: np.std(arrays[(k, "mcql")]["final"].mean(axis=1))  # noqa: E731
    assert e4.value == pytest.approx(sd("b") - sd("a"))


JUDGEMENTS = ("holds", "does not hold", "inconclusive")


def _rm_verdict(gap0: str, help5: str, gap5: str, help9: str, gap9: str) -> tuple[str, object]:
    return rm.verdict(
        {"gap0": gap0, "help0.5": help5, "gap0.5": gap5, "help0.9": help9, "gap0.9": gap9}
    )


def test_replay_momentum_verdict_follows_its_rule() -> None:
    assert (
        _rm_verdict("inconclusive", "holds", "does not hold", "holds", "does not hold")[1] is None
    )
    assert _rm_verdict("holds", "holds", "does not hold", "does not hold", "holds") == (
        "holds",
        True,
    )
    assert _rm_verdict("holds", "holds", "holds", "does not hold", "holds") == (
        "does not hold",
        False,
    )
    assert _rm_verdict("holds", "inconclusive", "holds", "does not hold", "holds") == (
        "does not hold",
        False,
    )
    assert (
        _rm_verdict("holds", "inconclusive", "inconclusive", "does not hold", "holds")[0]
        == "inconclusive"
    )
    assert _rm_verdict("not judged", "holds", "holds", "holds", "holds") == ("not judged", None)
    # exhaustively: "holds" exactly when some μ helps and leaves no gap (given a gap to close)
    for js in product(JUDGEMENTS, repeat=4):
        _, holds = _rm_verdict("holds", *js)
        closes = (js[0] == "holds" and js[1] == "does not hold") or (
            js[2] == "holds" and js[3] == "does not hold"
        )
        assert (holds is True) == closes, js


def test_modern_rules_verdict_needs_one_kappa_for_every_rule() -> None:
    rules = ("standard", "mcql", "expected")

    def verdict(table: dict[float, tuple[str, str, str]]) -> tuple[str, object]:
        return mr.verdict(
            {f"{r}-k{k:g}": j for k, js in table.items() for r, j in zip(rules, js, strict=True)},
            rules,
        )

    h, n, i = "holds", "does not hold", "inconclusive"
    assert verdict({1.0: (h, h, n), 2.0: (h, h, h), 4.0: (n, n, n)}) == ("holds", True)
    assert verdict({1.0: (h, h, n), 2.0: (h, n, h), 4.0: (n, h, h)}) == ("does not hold", False)
    assert verdict({1.0: (h, h, i), 2.0: (h, n, h), 4.0: (n, h, h)}) == ("inconclusive", None)
    assert verdict({1.0: (h, h, h), 2.0: (h, h, "not judged"), 4.0: (h, h, h)})[0] == "not judged"


def _effective_arrays(offset: float) -> dict[tuple[str, str], dict[str, np.ndarray]]:
    """Success and final payoff of every cell a function of the effective step η / (1 − μ)
    only (plus `offset` for μ > 0), λ outer, η inner, 4 identical seeds."""
    etas, lams = rm.DESIGN.axes(False)
    f = lambda step: 1.0 / (1.0 + step)  # noqa: E731
    out = {}
    for m, rule in product((0.0, *rm.MOMENTA), ("standard", "qlambda", "mcql")):
        key = "replay" if m == 0 else f"replay-mu{m:g}"
        v = np.array([f(eta / (1 - m)) + (offset if m else 0.0) for _ in lams for eta in etas])
        out[(key, rule)] = {
            "success": np.repeat(v[:, None], 4, 1),
            "final": np.repeat(v[:, None], 4, 1),
        }
    return out


def test_effective_step_pairs_each_momentum_cell_with_the_plain_cell_at_eta_over_1_minus_mu() -> (
    None
):
    etas, lams = rm.DESIGN.axes(False)
    pairs = rm._effective_pairs(0.5, False)
    assert len(pairs) == 3 * len(lams)  # η ∈ {0.5, 1, 2} → {1, 2, 4}, every λ
    for a, b, _ in pairs:
        assert a // len(etas) == b // len(etas)  # the same λ
        assert etas[b % len(etas)] == pytest.approx(2 * etas[a % len(etas)])
    assert {etas[a % len(etas)] for a, _, _ in rm._effective_pairs(0.9, False)} == {0.1}
    # a grid where a cell's outcome depends on the effective step alone: Δ = 0; shifted: Δ = shift
    for offset in (0.0, -0.2):
        text, data = rm.effective_step(_effective_arrays(offset), False)
        rows = data["effective_step"]
        assert len(rows) == 2 * 4  # two momenta × (pooled + three rules)
        for row in rows:
            assert row["success"]["value"] == pytest.approx(offset)
            assert row["final_payoff"]["value"] == pytest.approx(offset)
        assert [r["cells"] for r in rows[:4]] == [54, 18, 18, 18]
        assert "not judged" in text
    # the quick grid (η ∈ {0.5, 2}) has no such pair: no table
    assert rm.effective_step(_effective_arrays(0.0), True) == ("", {})
