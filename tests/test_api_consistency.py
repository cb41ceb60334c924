"""One consistent API (issue 32): `onlineq.tasks` is there after ``import onlineq``; `evaluate`,
`trajectory` and `anatomy` take an agent or a path and test in the agent's own world."""

from __future__ import annotations

import subprocess
import sys

import numpy as np

import onlineq
from onlineq.config import TrainConfig


def test_onlineq_tasks_is_loaded_by_import_onlineq():
    code = "import onlineq; print(onlineq.tasks.run_episodes.__name__, 'tasks' in onlineq.__all__)"
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert r.stdout.split() == ["run_episodes", "True"]


def test_anatomy_takes_a_path_and_the_agents_world(tmp_path):
    res = onlineq.train(TrainConfig(world="circle", trials=5, seed=2))
    path = tmp_path / "agent.npz"
    res.agent.save(path, run={"trials": 5, "config": res.config.model_dump(mode="json")})
    by_path = onlineq.anatomy(path, rooms=20)
    assert by_path.world == res.config.world
    same = onlineq.anatomy(res.agent, rooms=20, world="circle")
    np.testing.assert_array_equal(by_path.outcome, same.outcome)
    np.testing.assert_array_equal(by_path.kind, same.kind)
    paper = onlineq.anatomy(path, rooms=20, world="paper")
    assert paper.world == onlineq.world_from("paper")
