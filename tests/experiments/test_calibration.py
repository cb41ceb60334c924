"""The calibration study's code (issue 10): the score, the choice rule, and a tiny run of the
experiment whose numbers are recomputed here from the store."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from onlineq.experiments.analysis.stats import Estimate
from onlineq.experiments.beyond.calibration import (
    ANATOMY_KINDS,
    BASELINE,
    FINALIST_SEEDS,
    TARGETS,
    Candidate,
    choose,
    score,
)


def test_the_targets_are_the_papers_numbers() -> None:
    assert TARGETS.length == pytest.approx((57.8 + 52.6 + 49.6) / 3)
    assert (TARGETS.crash, TARGETS.timeout) == (0.005, 0.015)


def test_the_score_is_one_at_each_tolerance_edge_and_zero_on_target() -> None:
    t = TARGETS
    assert score(t.length, t.crash, t.timeout) == 0.0
    assert score(t.length * 1.1, t.crash, t.timeout) == pytest.approx(1.0)
    assert score(t.length * 0.9, t.crash + 0.01, t.timeout) == pytest.approx(2.0)
    assert score(t.length, t.crash, t.timeout - 0.02) == pytest.approx(1.0)
    assert np.allclose(score(np.array([t.length, 2 * t.length]), t.crash, t.timeout), [0, 10])


def _m(cand: Candidate, s: float, seeds: int = 5) -> dict:
    return {"candidate": cand, "score": Estimate(s, s, s, seeds), "seeds": seeds}


WORLD = {"robot_radius": 0.2, "move_distance": 0.25, "obstacles": {"count_min": 3}}


def test_choice_takes_the_lowest_score_and_excludes_learner_choices() -> None:
    a = Candidate("robot radius", "0.1", {"world.robot_radius": 0.1})
    b = Candidate("move distance d", "0.15", {"world.move_distance": 0.15})
    learner = Candidate("init", "0.5", {"init_range": 0.5}, learner=True)
    pick = choose([_m(BASELINE, 9.0), _m(a, 3.0), _m(b, 1.0), _m(learner, 0.1)], WORLD)
    assert pick["chosen"]["candidate"] is b
    assert [m["candidate"] for m in pick["finalists"]] == [b]


def test_within_the_margin_the_simplest_then_the_closest_to_v0_1_wins() -> None:
    one = Candidate("move distance d", "0.15", {"world.move_distance": 0.15})
    near = Candidate("robot radius", "0.1", {"world.robot_radius": 0.1})
    far = Candidate("robot radius", "0", {"world.robot_radius": 0.0})
    two = Candidate(
        "combo", "r 0.1, d 0.15", {"world.robot_radius": 0.1, "world.move_distance": 0.15}
    )
    # the combination scores best, but a one-parameter candidate is within 0.5 of it
    pick = choose([_m(two, 1.0), _m(one, 1.4), _m(BASELINE, 5.0)], WORLD)
    assert pick["chosen"]["candidate"] is one
    # two one-parameter candidates within the margin: the closer to v0.1 (|0.1/0.2 - 1| = 0.5
    # against |0.15/0.25 - 1| = 0.4 and |0 - 0.2| with v0.1 = 0.2: 1.0)
    pick = choose([_m(near, 1.0), _m(one, 1.2), _m(far, 0.9)], WORLD)
    assert pick["chosen"]["candidate"] is one
    assert {m["candidate"].key for m in pick["finalists"]} == {one.key, near.key, far.key}
    # out of the margin, the score decides
    assert choose([_m(near, 1.0), _m(one, 1.6)], WORLD)["chosen"]["candidate"] is near


def test_the_choice_is_final_only_when_every_finalist_has_enough_seeds() -> None:
    a = Candidate("robot radius", "0.1", {"world.robot_radius": 0.1})
    b = Candidate("move distance d", "0.15", {"world.move_distance": 0.15})
    assert not choose([_m(a, 1.0, FINALIST_SEEDS), _m(b, 1.3, 5)], WORLD)["final"]
    assert choose([_m(a, 1.0, FINALIST_SEEDS), _m(b, 1.3, FINALIST_SEEDS)], WORLD)["final"]
    assert choose([_m(a, 1.0, FINALIST_SEEDS), _m(b, 2.0, 5)], WORLD)["final"]


def test_a_min_max_pair_counts_as_one_parameter() -> None:
    c = Candidate("count", "1-3", {"world.obstacles.count_min": 1, "world.obstacles.count_max": 3})
    assert c.n_params == 1
    assert Candidate("x", "y", {"world.a": 1, "world.b_min": 2}).n_params == 2


@pytest.fixture(scope="module")
def quick_calibration(tmp_path_factory: pytest.TempPathFactory) -> Path:
    from onlineq.cli import main

    out = tmp_path_factory.mktemp("calibration")
    code = main(
        ["reproduce", "--quick", "--experiment", "calibration", "--out", str(out), "--no-progress"]
    )
    assert code == 0
    return out


def test_a_quick_calibration_reports_every_candidate_from_its_own_runs(
    quick_calibration: Path,
) -> None:
    import onlineq
    from onlineq.experiments import Store

    out = quick_calibration
    data = json.loads((out / "calibration.json").read_text())
    assert (out / "calibration.png").stat().st_size > 1000
    md = (out / "calibration.md").read_text()
    st = Store.open(out / "store")
    for cand in data["candidates"]:
        assert f"| {cand['label']}" in md
        assert cand["seeds"] == 5 and len(cand["per_seed"]["length"]) == 5
        # O1 recomputed from the summaries of the on-line runs of each seed
        changes = cand["changes"]
        cells = [
            {"world": "v0.1", **changes, "mode": "online", "rule": r, "eta": 2.0, "lam": 0.25}
            for r in ("standard", "qlambda", "mcql")
        ]
        for s, got in enumerate(cand["per_seed"]["length"]):
            lengths = [
                st.summary(run.run_id)["final_trial_length"]
                for c in cells
                for run in st.find(c)
                if run.replicate == s
            ]
            lengths = [x for x in lengths if x is not None]
            want = float(np.mean(lengths)) if lengths else None
            assert got == (pytest.approx(want) if want is not None else None)
        # O2 from the frozen robot on its own test rooms, as `onlineq.evaluate` gives them
        robot = next(r for r in st.find({**cells[2]}) if r.replicate == 0)
        ev = onlineq.evaluate(
            onlineq.Agent.load(st.agent_path(robot.run_id)),
            rooms=100,
            max_steps=200,
            world=robot.config.world,
            seed=robot.seed,
        )
        assert cand["per_seed"]["crash"][0] == ev.crash / 100
        assert cand["per_seed"]["timeout"][0] == ev.timeout / 100
        # the score of the means; the anatomy's kinds add up to the outcomes
        means = [np.nanmean(cand["per_seed"][k]) for k in ("length", "crash", "timeout")]
        assert cand["score"]["value"] == pytest.approx(float(score(*means)))
        a = cand["anatomy"]
        crash = a["head_on"] + a["outside_arc"] + a["between_rays"]
        assert crash == pytest.approx(np.mean(cand["per_seed"]["crash"]))
        assert a["loop"] + a["no_loop"] == pytest.approx(np.mean(cand["per_seed"]["timeout"]))
        assert set(a) == set(ANATOMY_KINDS)
        lo, hi = cand["score"]["ci95"]
        assert lo <= cand["score"]["value"] <= hi
    assert data["chosen"] in {f"{c['axis']} = {c['label']}" for c in data["candidates"]}
    assert not math.isnan(data["candidates"][0]["length"]["value"])
