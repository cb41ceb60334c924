"""The fresh-seed check of the calibration (issue 31, point 5): its fresh seeds are fresh, its
other two sets are the calibration's and the results' own runs, its rule, and a tiny run whose
numbers are recomputed here from the store."""

from __future__ import annotations

import importlib
import json
import math
from pathlib import Path

import numpy as np
import pytest

from onlineq.config import world_from
from onlineq.experiments.analysis.stats import Estimate
from onlineq.experiments.sweeps.registry import REGISTRY
from onlineq.experiments.sweeps.spec import SweepConfig

fs = importlib.import_module("onlineq.experiments.beyond.fresh_seeds")


def _seeds(name: str, seeds: int = 10) -> dict[tuple[str, int], int]:
    """(cell, replicate) -> seed of every run of experiment `name` at `seeds` replicates."""
    return {
        (json.dumps(r.cell, sort_keys=True), r.replicate): r.seed
        for r in SweepConfig(experiments=[name], seeds=seeds).expand()
    }


def test_the_fresh_seeds_are_no_other_experiments_seeds() -> None:
    fresh = {
        r.seed
        for r in SweepConfig(experiments=["fresh_seeds"], seeds=20).expand()
        if r.cell.get("world") == "v0.2"
    }
    assert len(fresh) == 20 * 6
    for name, exp in REGISTRY.items():
        if name == "fresh_seeds" or exp.derived:
            continue
        assert not fresh & set(_seeds(name).values()), name


def test_the_other_two_sets_are_the_calibrations_and_the_results_own_runs() -> None:
    calibration = _seeds("calibration")
    figure_5 = _seeds("figure_5")
    n_cal = n_res = n_fresh = 0
    for (cell, rep), seed in _seeds("fresh_seeds").items():
        world = json.loads(cell).get("world")
        if world == "v0.1":
            assert calibration[cell, rep] == seed
            n_cal += 1
        elif world is None:
            assert figure_5[cell, rep] == seed
            n_res += 1
        else:
            assert (cell, rep) not in calibration and (cell, rep) not in figure_5
            n_fresh += 1
    assert n_cal == n_res == n_fresh == 60


def test_the_three_sets_train_in_the_same_world() -> None:
    worlds = {
        json.dumps(r.config.world.model_dump(mode="json"), sort_keys=True)
        for r in SweepConfig(experiments=["fresh_seeds"]).expand()
    }
    assert worlds == {json.dumps(world_from("paper").model_dump(mode="json"), sort_keys=True)}


def _e(lo: float, hi: float, n: int = 10) -> Estimate:
    return Estimate((lo + hi) / 2, lo, hi, n)


def test_the_rule_matches_inside_the_band_and_misses_outside() -> None:
    t = fs.TARGETS
    assert fs.match(_e(0.0, 0.025), "timeout") == "matches"
    assert fs.match(_e(0.0, 0.036), "timeout") == "inconclusive"
    assert fs.match(_e(0.036, 0.08), "timeout") == "misses"
    assert fs.match(_e(t.length * 0.95, t.length * 1.05), "length") == "matches"
    assert fs.match(_e(t.length * 1.11, t.length * 1.2), "length") == "misses"
    assert fs.match(_e(0.0, 0.0), "crash") == "matches"
    assert fs.match(_e(0.0, 0.0, n=4), "crash") == "not judged"
    assert fs.match(Estimate(0.01, math.nan, math.nan, 10), "crash") == "not judged"
    assert fs.verdict(["matches"] * 3) == ("holds", True)
    assert fs.verdict(["matches", "misses", "inconclusive"]) == ("does not hold", False)
    assert fs.verdict(["matches", "inconclusive", "matches"]) == ("inconclusive", None)
    assert fs.verdict(["matches", "not judged", "misses"]) == ("not judged", None)


@pytest.fixture(scope="module")
def quick(tmp_path_factory: pytest.TempPathFactory) -> Path:
    from onlineq.cli import main

    out = tmp_path_factory.mktemp("fresh_seeds")
    args = ["reproduce", "--quick", "--experiment", "fresh_seeds", "--out", str(out)]
    assert main([*args, "--workers", "2", "--no-progress"]) == 0
    return out


def test_a_quick_run_reports_every_robot_from_its_own_runs(quick: Path) -> None:
    import onlineq
    from onlineq.experiments import Store

    data = json.loads((quick / "fresh_seeds.json").read_text())
    st = Store.open(quick / "store")
    md = (quick / "fresh_seeds.md").read_text()
    assert md.count("**Verdict.**") == 1 and "fresh seeds, measured here" in md
    for group, pin in fs.GROUPS.items():
        recs = data["records"][group]
        assert [r["replicate"] for r in recs] == list(range(fs.SEEDS))
        cells = [{**pin, "mode": "online", "rule": r, "eta": 2.0, "lam": 0.25} for r in fs.RULES]
        for rec in recs:
            runs = [run for c in cells for run in st.find(c) if run.replicate == rec["replicate"]]
            assert len(runs) == 3
            lengths = [st.summary(run.run_id)["final_trial_length"] for run in runs]
            lengths = [x for x in lengths if x is not None]
            want = float(np.mean(lengths)) if lengths else math.nan
            assert rec["length"] == pytest.approx(want, nan_ok=True)
        # O2 of one robot per set, from `onlineq.evaluate` on its own test rooms
        robot = next(r for r in st.find(cells[-1]) if r.replicate == 0)
        assert recs[0]["seed"] == robot.seed
        ev = onlineq.evaluate(
            onlineq.Agent.load(st.agent_path(robot.run_id)),
            rooms=100,
            max_steps=200,
            world=robot.config.world,
            seed=robot.seed,
        )
        assert (recs[0]["crash"], recs[0]["timeout"]) == (ev.crash / 100, ev.timeout / 100)
        est = data["estimates"][group]
        for key in ("length", "crash", "timeout", "goal"):
            values = [r[key] for r in recs]
            assert est[key]["value"] == pytest.approx(np.nanmean(values))
            assert est[key]["n"] == fs.SEEDS
    assert data["verdict"].split(" (")[0] in {"holds", "does not hold", "inconclusive"}
    assert set(data["judged"]) == set(fs.OBSERVABLES)
    assert (quick / "fresh_seeds.png").stat().st_size > 10_000
    # the figure again from the JSON alone (as from the copy under docs/data/)
    again = fs.redraw(quick / "fresh_seeds.json", quick / "again.png")
    assert again.stat().st_size > 10_000
