"""Smoke runs of the examples in `examples/` on tiny budgets, each checked against an independent
computation: the step-level loop against `onlineq.tasks.run_episodes`, the sweep analysis's pandas
and polars tables against the store's logs in NumPy, the custom worlds against their configs and
`onlineq.evaluate`, and the Stable-Baselines3 example (skipped where SB3 is absent; its refusal
without SB3 is tested everywhere). `tests/test_tasks.py` runs the CartPole and cliff examples."""

from __future__ import annotations

import importlib.util
import itertools
import math
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import onlineq
import onlineq.results
from onlineq.tasks import run_episodes

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def example(name: str):
    spec = importlib.util.spec_from_file_location(f"example_{name}", EXAMPLES / f"{name}.py")
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


# -- the step-level loop ---------------------------------------------------------------------


def test_step_loop_temperature_is_the_papers_schedule():
    loop = example("step_loop")
    ts = [loop.temperature(k, 100) for k in range(101)]
    assert ts[0] == pytest.approx(0.05) and ts[40] == pytest.approx(0.01)
    assert all(a >= b for a, b in itertools.pairwise(ts))  # falls, then stays
    assert ts[-1] == pytest.approx(0.01)


def test_step_loop_makes_the_calls_of_run_episodes():
    """The example's hand-written loop and the library's driver, from the same agent, env seed
    and schedule, give the same episodes and the same learned weights bit for bit."""
    loop = example("step_loop")
    episodes = 12
    res = loop.run(episodes, rule="mcql", seed=4)
    agent = onlineq.Agent(rule="mcql", mode="online", eta=1.0, lam=0.5, gamma=0.99, seed=4)
    env = gym.make("onlineq/RobotNav-v0")
    ref = run_episodes(
        env, agent, episodes, temperature=lambda k: loop.temperature(k, episodes), seed=4
    )
    np.testing.assert_array_equal(res["payoff"], ref.returns)
    np.testing.assert_array_equal(res["steps"], ref.lengths)
    assert res["agent"].updates == agent.updates > 0
    for k, w in agent.weights.items():
        np.testing.assert_array_equal(res["agent"].weights[k], w)
    assert all(o in (onlineq.Outcome.GOAL, onlineq.Outcome.CRASH, onlineq.Outcome.TIMEOUT)
               for o in res["outcome"])  # fmt: skip


def test_step_loop_main_prints_each_tenth_and_the_test(capsys):
    loop = example("step_loop")
    assert loop.main(["--episodes", "20", "--test-rooms", "5"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == 11 and lines[0].startswith("episodes     0-    1: mean payoff ")
    assert lines[-1].startswith("greedy test on 5 new rooms: mean payoff ")


# -- a sweep and its analysis with pandas and polars -----------------------------------------


@pytest.fixture(scope="module")
def swept(tmp_path_factory: pytest.TempPathFactory):
    pytest.importorskip("polars")
    sweep = example("sweep_analysis")
    out = tmp_path_factory.mktemp("sweep") / "store"
    assert sweep.main(["--out", str(out), "--trials", "60", "--seeds", "2", "--workers", "1"]) == 0
    return sweep, out


def test_sweep_example_pandas_table_is_the_runs_summaries(swept):
    sweep, out = swept
    table = sweep.with_pandas(out)
    df = onlineq.results.load(out)
    assert len(df) == 8 and set(df.state) == {"complete"}  # 2 x 2 cells x 2 seeds
    assert len(table) == 4 and list(table.runs) == [2, 2, 2, 2]
    for row in table.itertuples():
        cell = df[(df.eta == row.eta) & (df.lam == row.lam)]
        assert row.final_payoff == pytest.approx(cell.final_payoff.mean())
        assert row.success_rate == pytest.approx((cell.final_payoff > 0.95).mean())


def test_sweep_example_polars_curves_are_the_logs_block_means(swept):
    sweep, out = swept
    curves = sweep.with_polars(out, blocks=4)
    df, logs = onlineq.results.load(out, logs=True)
    assert curves.height == 4 * 4 and sorted(set(curves["block"])) == [0, 1, 2, 3]
    for row in curves.iter_rows(named=True):
        ids = df[(df.eta == row["eta"]) & (df.lam == row["lam"])].run_id
        # trial t of 60 is in block t * 4 // 60: 15 trials a block, for each of the two robots
        payoff = np.concatenate([logs[i].payoff.to_numpy()[np.arange(60) * 4 // 60 == row["block"]]
                                 for i in ids])  # fmt: skip
        assert payoff.size == 30
        assert row["payoff"] == pytest.approx(payoff.mean())


def test_sweep_example_resumes_without_rerunning(swept, capsys):
    sweep, out = swept
    capsys.readouterr()
    assert sweep.main(["--out", str(out), "--trials", "60", "--seeds", "2", "--workers", "1"]) == 0
    assert "8 runs, 8 already complete, 0 run now" in capsys.readouterr().out


# -- custom worlds: the circle world and a denser room ---------------------------------------


def test_custom_worlds_are_the_circle_preset_and_a_denser_paper_room():
    cw = example("custom_world")
    ws = cw.worlds()
    paper = onlineq.world_from("paper")
    assert ws["circle"] == onlineq.world_from("circle")
    assert ws["circle"].obstacles.kind == "circles"
    dense = ws["dense"]
    assert (dense.obstacles.count_min, dense.obstacles.count_max) == (8, 12)
    assert dense.obstacles.count_min > paper.obstacles.count_max
    # every other field is the paper's
    assert dense.model_dump(exclude={"obstacles"}) == paper.model_dump(exclude={"obstacles"})
    fields = {"count_min", "count_max"}
    assert dense.obstacles.model_dump(exclude=fields) == paper.obstacles.model_dump(exclude=fields)


def test_custom_world_rooms_hold_the_configured_obstacles():
    import json

    from onlineq import _core

    cw = example("custom_world")
    for name, (lo, hi) in {"dense": (8, 12), "circle": (10, 20)}.items():
        core = _core.World(cw.worlds()[name].to_core_json(), 3)
        for _ in range(20):
            room = json.loads(core.room_json())
            assert lo <= len(room["obstacles"]) <= hi, name
            core.reset()


def test_custom_world_run_tests_each_robot_in_each_world(capsys, tmp_path):
    cw = example("custom_world")
    res = cw.run(trials=30, rooms=4, seed=2)
    assert set(res) == {(a, b) for a in ("paper", "dense") for b in ("paper", "circle", "dense")}
    agent = onlineq.train(
        onlineq.TrainConfig(eta=2.0, lam=0.25, trials=30, seed=2, world=cw.dense_room())
    ).agent
    ref = onlineq.evaluate(agent, rooms=4, world="circle", seed=3)
    np.testing.assert_array_equal(res["dense", "circle"].payoff, ref.payoff)
    assert cw.main(["--trials", "20", "--rooms", "2", "--png", str(tmp_path)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == 6 + 3 and lines[0].startswith("trained in paper, tested in paper ")
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "rooms_circle.png",
        "rooms_dense.png",
        "rooms_paper.png",
    ]


def test_sweep_example_without_polars_says_so_before_sweeping(monkeypatch, capsys, tmp_path):
    """Without polars the example stops in one line naming the extra, and nothing is swept."""
    sweep = example("sweep_analysis")
    monkeypatch.setitem(sys.modules, "polars", None)  # as if not installed
    out = tmp_path / "store"
    assert sweep.main(["--out", str(out), "--trials", "20", "--seeds", "1"]) == 2
    err = capsys.readouterr()
    (line,) = err.err.strip().splitlines()
    assert err.out == "" and line.startswith("sweep_analysis.py: polars is not installed")
    assert line.endswith("pip install 'onlineq[examples]'")
    assert not out.exists()


# -- Stable-Baselines3 (optional extra) ------------------------------------------------------


def test_sb3_example_without_sb3_is_one_line_and_exit_2(monkeypatch, capsys):
    sb3 = example("sb3_robotnav")
    monkeypatch.setitem(sys.modules, "stable_baselines3", None)  # as if not installed
    assert sb3.main(["--steps", "100"]) == 2
    err = capsys.readouterr()
    (line,) = err.err.strip().splitlines()
    assert err.out == "" and line.startswith("sb3_robotnav.py: stable-baselines3 is not installed")
    assert line.endswith("pip install 'onlineq[baselines]'")


@pytest.mark.parametrize("algo", ["ppo", "dqn"])
def test_sb3_example_smoke(algo, capsys, monkeypatch, tmp_path):
    pytest.importorskip("stable_baselines3", reason="the optional extra onlineq[baselines]")
    monkeypatch.setenv("SB3_LOGDIR", str(tmp_path))  # SB3's default (empty) log directories
    sb3 = example("sb3_robotnav")
    r = sb3.run(algo, steps=256, episodes=3, seed=0)
    assert set(r) == {algo, "mcql", "mcql_steps"}
    assert 0.0 <= r[algo] <= 1.0 and 0.0 <= r["mcql"] <= 1.0 and r["mcql_steps"] >= 10
    assert sb3.main(["--algo", algo, "--steps", "128", "--episodes", "2"]) == 0
    assert capsys.readouterr().out.startswith(f"{algo.upper()} after 128 steps: ")
    assert not math.isnan(r["mcql"])
    # its greedy test through SB3's evaluate_policy is onlineq.evaluate's on the same rooms
    agent = onlineq.train(onlineq.TrainConfig(trials=20, seed=1)).agent
    ref = onlineq.evaluate(agent, env=gym.make("onlineq/RobotNav-v0"), episodes=3, seed=5)
    assert sb3.greedy_payoff(agent, 3, 5) == pytest.approx(ref.mean_payoff)
