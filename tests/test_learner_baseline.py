"""The learners' defaults reproduce the results saved before the options of issues 10, 11 and 18
existed, bit for bit (SHA-256 of the final weights and of the per-trial log).

`tests/data/learner_baseline_v0.json` was written by ``python tests/test_learner_baseline.py``
on commit 17d2d47, before any learner option was added. Each entry pins the whole configuration,
the world included, to the values of that day (a full `WorldConfig` dict, not "the default
world", which is meant to change): new fields take their defaults, and those must be today's.

Covered: `train` for every rule x mode (separate nets), shared nets, a bootstrapped timeout, and
a step-level run of `Agent.begin/step/end` with Boltzmann draws for every rule x mode.
"""

from __future__ import annotations

import hashlib
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import onlineq

BASELINE = Path(__file__).parent / "data" / "learner_baseline_v0.json"
KEYS = ("w_hidden", "b_hidden", "w_out", "b_out")
RULES = ("standard", "mcql", "qlambda")
MODES = ("online", "replay")


def _sha(*arrays: np.ndarray) -> str:
    h = hashlib.sha256()
    for a in arrays:
        h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()


def _weights_sha(agent: onlineq.Agent) -> str:
    w = agent.weights
    return _sha(*(w[k].astype("<f8") for k in KEYS))


def _train_configs(world: dict[str, Any]) -> list[dict[str, Any]]:
    base = {
        "eta": 2.0,
        "lam": 0.7,
        "gamma": 0.99,
        "n_hidden": 3,
        "init_range": 0.1,
        "trials": 25,
        "seed": 11,
        "t_start": 0.3,
        "t_end": 0.05,
        "t_trials": 20,
        "bootstrap_timeout": False,
        "architecture": "separate",
        "world": {**world, "max_steps": 40},
    }
    out = [{**base, "rule": r, "mode": m} for r in RULES for m in MODES]
    out += [{**base, "rule": r, "mode": "online", "architecture": "shared"} for r in RULES]
    out += [{**base, "rule": r, "mode": m, "bootstrap_timeout": True} for r in RULES for m in MODES]
    return out


def _measure_train(cfg: dict[str, Any]) -> dict[str, str]:
    res = onlineq.train(onlineq.TrainConfig.model_validate(cfg))
    log = _sha(
        res.payoff.astype("<f8"),
        res.outcome.astype("u1"),
        res.steps.astype("<u4"),
        res.updates.astype("<u4"),
        res.temperature.astype("<f8"),
    )
    return {"weights": _weights_sha(res.agent), "log": log}


def _agent_kwargs(rule: str, mode: str) -> dict[str, Any]:
    return {"rule": rule, "mode": mode, "eta": 0.9, "lam": 0.6, "gamma": 0.95, "seed": 5}


def _measure_steps(rule: str, mode: str) -> dict[str, Any]:
    """Five trials of random observations, Boltzmann draws at T = 0.2, every third trial ended
    by a bootstrap at T = 0.2."""
    agent = onlineq.Agent(**_agent_kwargs(rule, mode))
    rng = np.random.default_rng(7)
    actions = []
    for k in range(5):
        n = int(rng.integers(1, 12))
        actions.append(agent.begin(rng.uniform(0, 1, 26), temperature=0.2))
        for _ in range(n - 1):
            actions.append(agent.step(float(rng.uniform(-0.1, 0.1)), rng.uniform(0, 1, 26), 0.2))
        if k % 3 == 2:
            agent.end(float(rng.uniform(0, 1)), rng.uniform(0, 1, 26), 0.2)
        else:
            agent.end(float(rng.uniform(0, 1)))
    return {"actions": actions, "weights": _weights_sha(agent), "updates": agent.updates}


def measure(world: dict[str, Any]) -> dict[str, Any]:
    """Everything the baseline pins, measured with the current code."""
    return {
        "world": world,
        "train": [{"config": c, **_measure_train(c)} for c in _train_configs(world)],
        "steps": [{"rule": r, "mode": m, **_measure_steps(r, m)} for r in RULES for m in MODES],
    }


def _saved() -> dict[str, Any]:
    data: dict[str, Any] = json.loads(BASELINE.read_text())
    return data


@pytest.mark.parametrize("k", range(len(_train_configs({}))))
def test_training_runs_reproduce_the_saved_baseline(k):
    saved = _saved()["train"][k]
    got = _measure_train(saved["config"])
    assert got == {"weights": saved["weights"], "log": saved["log"]}, saved["config"]


@pytest.mark.parametrize(("rule", "mode"), [(r, m) for r in RULES for m in MODES])
def test_step_level_runs_reproduce_the_saved_baseline(rule, mode):
    saved = next(s for s in _saved()["steps"] if (s["rule"], s["mode"]) == (rule, mode))
    got = _measure_steps(rule, mode)
    assert got["actions"] == saved["actions"]
    assert got["updates"] == saved["updates"]
    assert got["weights"] == saved["weights"]


def test_the_baseline_covers_what_it_claims():
    """The saved file has every entry this module measures, and a world pinned in full."""
    saved = _saved()
    assert len(saved["train"]) == len(_train_configs({}))
    assert {(s["rule"], s["mode"]) for s in saved["steps"]} == {
        (r, m) for r in RULES for m in MODES
    }
    assert {"room_size", "robot_radius", "move_distance", "obstacles", "coding"} <= set(
        saved["world"]
    )
    for entry in saved["train"]:
        assert entry["config"]["world"]["robot_radius"] == saved["world"]["robot_radius"]


if __name__ == "__main__":  # pragma: no cover - writes the baseline (run once, before changes)
    world = onlineq.WorldConfig().model_dump(mode="json")
    BASELINE.parent.mkdir(exist_ok=True)
    BASELINE.write_text(json.dumps(measure(world), indent=1) + "\n")
    print(f"wrote {BASELINE}", file=sys.stderr)
