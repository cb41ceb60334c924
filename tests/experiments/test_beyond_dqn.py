"""The deep baseline (`dqn_baseline`): its measures on synthetic logs, the message without the
extra, and (with ``onlineq[baselines]`` installed) a DQN trained for a few hundred steps."""

from __future__ import annotations

import importlib
import sys
from pathlib import Path

import numpy as np
import pytest

import onlineq

dq = importlib.import_module("onlineq.experiments.dqn_baseline")


def test_measures_on_a_synthetic_log() -> None:
    # 2,000 episodes of 10 steps: payoff 0.5, then 1.0 from episode 1,000 on
    payoff = np.where(np.arange(2000) < 1000, 0.5, 1.0)
    env_steps = 10 * np.arange(1, 2001)
    m = dq._measures(payoff, env_steps, int(env_steps[-1]))
    assert m["final"] == 1.0  # the last 10 % of the steps
    # the 500-episode average passes 0.95 once 451 of its episodes pay 1: episode 1450
    assert m["to_095"] == env_steps[1450]
    assert np.isnan(dq._measures(np.full(100, 0.5), env_steps[:100], 1000)["to_095"])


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


def test_dqn_trains_a_few_hundred_steps() -> None:
    pytest.importorskip(
        "stable_baselines3",
        reason="the optional extra is not installed: pip install 'onlineq[baselines]'",
    )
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


def test_without_the_extra_the_section_says_so(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    from onlineq.experiments.store import Store
    from onlineq.experiments.sweep import SweepConfig

    monkeypatch.setitem(sys.modules, "stable_baselines3", None)
    st = Store.create_or_open(tmp_path / "s", SweepConfig(experiments=["dqn_baseline"]))
    result = dq.dqn_baseline(st, tmp_path / "out")
    assert result.holds is None and "pip install 'onlineq[baselines]'" in result.verdict
    md = (tmp_path / "out" / "dqn_baseline.md").read_text()
    assert "Not run" in md and "**Verdict.**" in md
