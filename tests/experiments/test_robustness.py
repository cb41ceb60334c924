"""Robustness across worlds: the cells are the findings' cells on each world (the calibrated
world's are the paper experiments' own), and the analysis judges every finding on each world."""

from __future__ import annotations

import importlib
import json
from pathlib import Path

from onlineq.cli import main
from onlineq.experiments.analysis.paper_findings import REPLAY_KEYS
from onlineq.experiments.sweeps.registry import REGISTRY, Runs, experiment

rb = importlib.import_module("onlineq.experiments.beyond.robustness")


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
    """One seed per cell (a toy copy of the experiment): shown, not judged. The toy also runs the
    calibrated world's replay cells with frozen targets: rows ′ measure them there, and say "not
    run" on the worlds without them."""
    frozen = tuple(
        {**c, **rb.FROZEN} for c in rb.RUNS.quick if c["mode"] == "replay" and "world" not in c
    )
    assert frozen
    toy = Runs(full=rb.RUNS.full, quick=rb.RUNS.quick + frozen, seeds=1)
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
        first, *others = data["frozen"].values()  # the calibrated world, then the v0.1 ones
        assert first["seeds"] == 1 and set(first["verdicts"]) == set(REPLAY_KEYS)
        assert others and all(o is None for o in others)
        row6 = next(line for line in md.splitlines() if line.startswith("| 6′ |"))
        assert row6.count("not run") == len(others) and "not judged: " in row6
        # frozen targets are other runs: the spread of their final payoffs (7′) is not 7's
        assert first["estimates"]["7"] != data["estimates"][next(iter(rb.WORLDS))]["7"]
        assert "With frozen replay targets: calibrated (v0.2): 6′ not judged" in md
    finally:
        REGISTRY.pop("robustness_toy", None)
