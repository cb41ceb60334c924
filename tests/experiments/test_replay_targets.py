"""The replay-protocol study (`replay_targets`, issue 18): its cells reuse Figs. 4-5's runs on the
calibrated world and pin v0.1's world for the rest; its verdict follows its docstring's rule; a
quick run writes its section from the store."""

from __future__ import annotations

import importlib
import json
from pathlib import Path

import pytest

from onlineq.cli import main
from onlineq.experiments.analysis.grids import grid_runs
from onlineq.experiments.sweeps.registry import REGISTRY
from onlineq.experiments.sweeps.spec import SweepConfig

rt = importlib.import_module("onlineq.experiments.beyond.replay_targets")


def test_current_and_online_on_the_calibrated_world_are_the_paper_grids_own_cells() -> None:
    cells = REGISTRY["replay_targets"].cells(False)
    for mode in ("replay", "online"):
        assert all(c in cells for c in grid_runs(mode).cells(False))
    frozen = [c for c in cells if c.get("replay_targets") == "frozen"]
    assert len(frozen) == 2 * 108 and all(c["mode"] == "replay" for c in frozen)
    v01 = [c for c in cells if c.get("world") == "v0.1"]
    assert len(v01) == 3 * 108 and len(cells) == 6 * 108
    ids = [r.run_id for r in SweepConfig(experiments=["figure_4", "replay_targets"]).expand()]
    assert len(ids) == len(set(ids)) == 6 * 108 * rt.SEEDS
    assert "v0.1-replay-mcql-eta2-lam0.25-replay_targetsfrozen-s4" in ids


@pytest.mark.parametrize(
    ("gaps", "word"),
    [
        (("holds", "holds"), "holds"),
        (("holds", "does not hold"), "does not hold"),
        (("does not hold", "inconclusive"), "does not hold"),
        (("holds", "inconclusive"), "inconclusive"),
        (("not judged", "holds"), "not judged"),
    ],
)
def test_verdict_needs_the_gap_under_both_protocols(gaps: tuple[str, str], word: str) -> None:
    judged = {"protocol": "inconclusive", "gap_current": gaps[0], "gap_frozen": gaps[1]}
    assert rt.verdict(judged)[0] == word


def test_quick_run_writes_its_section(tmp_path: Path) -> None:
    out = tmp_path / "rt"
    args = ["reproduce", "--quick", "--experiment", "replay_targets", "--out", str(out)]
    assert main([*args, "--workers", "2", "--no-progress"]) == 0
    data = json.loads((out / "replay_targets.json").read_text())
    assert data["worlds"] == ["paper", "v0.1"]
    md = (out / "replay_targets.md").read_text()
    for label in ("frozen − current", "v0.1: on-line − replay, frozen"):
        assert label in md
    manifest = json.loads((out / "store" / "manifest.json").read_text())
    assert sum(r["config"]["replay_targets"] == "frozen" for r in manifest["runs"]) == 2 * 2 * 5
