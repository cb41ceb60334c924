"""The deep baseline (`dqn_baseline`): its measures on synthetic logs, the message without the
extra, and (with ``onlineq[baselines]`` installed) a DQN trained for a few hundred steps."""

from __future__ import annotations

import importlib
import sys
from pathlib import Path

import numpy as np
import pytest

import onlineq

dq = importlib.import_module("onlineq.experiments.beyond.dqn_baseline")


def test_measures_on_a_synthetic_log() -> None:
    # 2,000 episodes of 10 steps: payoff 0.5, then 1.0 from episode 1,000 on
    payoff = np.where(np.arange(2000) < 1000, 0.5, 1.0)
    env_steps = 10 * np.arange(1, 2001)
    m = dq._measures(payoff, env_steps, int(env_steps[-1]))
    assert m["final"] == 1.0  # the last 10 % of the steps
    # the 500-episode average passes 0.95 once 451 of its episodes pay 1: episode 1450
    assert m["to_095"] == env_steps[1450]
    assert np.isnan(dq._measures(np.full(100, 0.5), env_steps[:100], 1000)["to_095"])


def test_outcome_shares_of_the_final_window() -> None:
    # 10 episodes of 10 steps; the last 10 % of 100 steps holds the episodes ending after step 90:
    # only the last one. Then 20 episodes over 200 steps: the last two end in the window.
    g, c, t = int(onlineq.Outcome.GOAL), int(onlineq.Outcome.CRASH), int(onlineq.Outcome.TIMEOUT)
    steps = 10 * np.arange(1, 11)
    assert dq._ends(np.array([g] * 9 + [c]), steps, 100) == {
        "goal": 0.0,
        "crash": 1.0,
        "timeout": 0.0,
    }
    steps = 10 * np.arange(1, 21)
    ends = dq._ends(np.array([c] * 18 + [t, g]), steps, 200)
    assert ends == {"goal": 0.5, "crash": 0.0, "timeout": 0.5}
    assert all(np.isnan(v) for v in dq._ends(np.array([g]), np.array([10]), 1000).values())
    md, data = dq._ends_table(
        [("a", "A", [{"outcome": np.array([g, c]), "env_steps": np.array([5, 10]), "total": 10}])]
    )
    assert data["a"]["goal"]["value"] == 0.0 and data["a"]["crash"]["value"] == 1.0
    assert "| A | 0.000" in md and "descriptive, not judged" in md


def test_figure_grids_end_with_the_shortest_run_and_start_where_a_curve_can() -> None:
    short, long_ = np.arange(1.0, 11.0), np.arange(1.0, 21.0)  # 10 and 20 episodes' ends
    even = dq._grid([short, long_], log=False)
    assert even is not None and even[0] == 0 and even[-1] == 10 and len(even) == 200
    geo = dq._grid([short, long_], log=True)  # windows of 5 and 10: curves start at x = 5
    assert geo is not None and geo[0] == pytest.approx(5) and geo[-1] == pytest.approx(10)
    assert np.allclose(geo[1:] / geo[:-1], geo[1] / geo[0])  # geometric
    assert dq._grid([], log=True) is None and dq._grid([np.zeros(3)], log=False) is None


def test_episode_curves_are_smoothed_and_interpolated() -> None:
    payoff = np.arange(10, dtype=float)
    x = np.arange(1, 11) * 2.0
    grid = np.array([0.0, 10.0, 20.0, 30.0])
    y = dq.episode_curve(payoff, x, grid)  # window 5: means of 5, first at x = 10
    assert np.isnan(y[0]) and y[1] == pytest.approx(2.0) and y[2] == pytest.approx(7.0)
    assert np.isnan(y[3])


def test_without_the_extra_the_reason_names_it(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "stable_baselines3", None)  # import fails
    why = dq.sb3_missing()
    assert why is not None and "pip install 'onlineq[baselines]'" in why


def test_dqn_trains_a_few_hundred_steps(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    pytest.importorskip(
        "stable_baselines3",
        reason="the optional extra is not installed: pip install 'onlineq[baselines]'",
    )
    import tempfile

    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))  # where SB3 puts a default log
    monkeypatch.delenv("SB3_LOGDIR", raising=False)
    spec = {
        "baseline": "dqn",
        "env": "onlineq/RobotNav-v0",
        "steps": 300,
        "observation": "coded",
        "world": onlineq.WorldConfig(max_steps=30).model_dump(mode="json"),
        "seed": 7,
        "torch_threads": 1,
    }
    out = dq.train_dqn(spec)
    n = len(out["payoff"])
    assert int(out["total_steps"]) == 300 and n >= 300 // 30
    assert np.all(np.diff(out["env_steps"]) == out["steps"][1:])  # lengths add up
    assert out["env_steps"][0] == out["steps"][0] and out["env_steps"][-1] <= 300
    assert set(out["outcome"].tolist()) <= {1, 2, 3}
    assert np.all((out["payoff"] >= 0) & (out["payoff"] <= 1))
    assert np.all(out["payoff"][out["outcome"] == 1] == 1.0)  # a goal pays 1 (§5.2)
    assert np.all(np.diff(out["time"]) >= 0)
    # SB3's default q-network: 26 inputs, two hidden layers of 64, 6 outputs
    assert int(out["params"]) == (26 * 64 + 64) + (64 * 64 + 64) + (64 * 6 + 6)
    again = dq.train_dqn(spec)
    assert np.array_equal(again["payoff"], out["payoff"])  # seeded: the same episodes
    assert list(tmp_path.glob("SB3-*")) == []  # no SB3-<time> log directory left behind


def test_without_the_extra_the_section_says_so(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    from onlineq.experiments.sweeps.spec import SweepConfig
    from onlineq.experiments.sweeps.store import Store

    monkeypatch.setitem(sys.modules, "stable_baselines3", None)
    st = Store.create_or_open(tmp_path / "s", SweepConfig(experiments=["dqn_baseline"]))
    result = dq.dqn_baseline(st, tmp_path / "out")
    assert result.holds is None and "pip install 'onlineq[baselines]'" in result.verdict
    md = (tmp_path / "out" / "dqn_baseline.md").read_text()
    assert "Not run" in md and "**Verdict.**" in md


def _stand_in_dqn(spec: dict, store_dir: Path | None = None) -> dict[str, np.ndarray]:
    """A stand-in for `train_dqn` (no SB3 needed): 400 episodes drawn from the spec's seed."""
    rng = np.random.default_rng(spec["seed"])
    steps = rng.integers(5, 40, 400)
    env_steps = np.cumsum(steps)
    outcome = rng.choice([1, 2, 3], 400, p=[0.7, 0.2, 0.1])
    return {
        "payoff": np.where(outcome == 1, 1.0, rng.uniform(0, 0.5, 400)),
        "outcome": outcome,
        "steps": steps,
        "env_steps": env_steps,
        "time": env_steps / 1000.0,
        "params": np.asarray(6214),
        "total_steps": np.asarray(int(env_steps[-1])),
        "wall_time": np.asarray(float(env_steps[-1]) / 1000.0),
    }


def test_the_sweep_computes_the_dqn_runs_and_analyse_reads_them(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    """The analysis path with SB3 stood in for: the sweep computes the DQN runs the experiment
    declares (one per MCQ-L robot), `analyse` reads them (its final payoffs are theirs), and
    without them it raises and computes nothing."""
    import shutil

    from onlineq.experiments.sweeps.runner import run_sweep
    from onlineq.experiments.sweeps.side_runs import MissingSideRunsError, load_batch
    from onlineq.experiments.sweeps.spec import SweepConfig
    from onlineq.experiments.sweeps.store import Store

    monkeypatch.setattr(dq, "sb3_missing", lambda: None)
    monkeypatch.setattr(dq, "_versions", lambda: {"stable_baselines3": "0", "torch": "0"})
    monkeypatch.setattr(dq, "train_dqn", _stand_in_dqn)
    cfg = SweepConfig(experiments=["dqn_baseline"], quick=True)
    rep = run_sweep(cfg, tmp_path / "s", backend="inline", progress=False)
    assert rep.total == dq.SEEDS and rep.side_failed == []
    st = Store.open(tmp_path / "s")
    (batch,) = dq.side_batches(st)
    assert len(batch.runs) == dq.SEEDS and batch.fn is _stand_in_dqn
    logs = load_batch(st, batch)  # complete: the sweep computed them
    result = dq.dqn_baseline(st, tmp_path / "out")
    finals = [
        dq._measures(
            logs[r.key]["payoff"], logs[r.key]["env_steps"], int(logs[r.key]["total_steps"])
        )
        for r in batch.runs
    ]
    got = result.data["learners"]["dqn"]["final_payoff"]["value"]
    assert got == pytest.approx(np.mean([f["final"] for f in finals]))
    assert result.data["learners"]["dqn"]["params"] == 6214
    assert result.data["dqn_specs"] == [r.spec for r in batch.runs]
    shutil.rmtree(tmp_path / "s" / "side" / "dqn_baseline")
    with pytest.raises(MissingSideRunsError, match="dqn_baseline/dqn-s0 is missing"):
        dq.dqn_baseline(st, tmp_path / "out2")
    assert not (tmp_path / "s" / "side" / "dqn_baseline").exists()
