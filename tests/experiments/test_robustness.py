"""Robustness across worlds: the cells are the findings' cells on each world (the calibrated
world's are the paper experiments' own), and the analysis judges every finding on each world."""

from __future__ import annotations

import importlib
import json
from pathlib import Path

from onlineq.cli import main
from onlineq.experiments.registry import REGISTRY, Runs, experiment

rb = importlib.import_module("onlineq.experiments.robustness")


def test_each_world_has_the_findings_cells_and_the_default_reuses_the_papers() -> None:
    cells = REGISTRY["robustness"].cells(False)
    paper = [c for name in rb.USES for c in REGISTRY[name].cells(False)]
    assert all(c in cells for c in paper)  # the same dicts: the paper's runs
    for pin in (w for w in rb.WORLDS.values() if w is not None):
        pinned = [c for c in cells if all(c.get(k) == v for k, v in pin.items())]
        if pin == {"world": "v0.1"}:  # the room-15 world's cells also carry world = v0.1
            pinned = [c for c in pinned if "world.room_size" not in c]
        assert len(pinned) == len(paper)
    assert len(cells) == len(rb.WORLDS) * len(paper)


def test_a_quick_run_judges_every_finding_on_every_world(tmp_path: Path) -> None:
    """One seed per cell (a toy copy of the experiment): shown, not judged."""
    toy = Runs(full=rb.RUNS.full, quick=rb.RUNS.quick, seeds=1)
    experiment("robustness_toy", "toy", group="beyond", runs=toy)(rb.robustness)
    try:
        out = tmp_path / "rb"
        args = ["reproduce", "--quick", "--experiment", "robustness_toy", "--out", str(out)]
        assert main([*args, "--workers", "2", "--no-progress"]) == 0
        data = json.loads((out / "robustness.json").read_text())
        assert list(data["verdicts"]) == list(rb.WORLDS)
        keys = {f.key for f in rb.FINDINGS}
        for verdicts in data["verdicts"].values():
            assert set(verdicts) == keys and set(verdicts.values()) == {"not judged"}
        # each world was measured on its own runs: the estimates differ between worlds
        est = [tuple(e["value"] for e in d.values()) for d in data["estimates"].values()]
        assert len(set(est)) == len(est)
        md = (out / "robustness.md").read_text()
        assert "fewer than 5 seeds: not judged" in md
    finally:
        REGISTRY.pop("robustness_toy", None)
