"""The study of issue 30 (`replay_updates`): its cells reuse Figs. 4-5's runs on the calibrated
world and `replay_targets`' on v0.1's; rules 1-3 of its docstring on constructed grids (known
counts, so known distances and words); a quick run writes its section from the store."""

from __future__ import annotations

import importlib
import json
from pathlib import Path

import numpy as np
import pytest

from onlineq.cli import main
from onlineq.experiments.analysis.grids import grid_runs
from onlineq.experiments.sweeps.registry import REGISTRY
from onlineq.experiments.sweeps.spec import SweepConfig

ru = importlib.import_module("onlineq.experiments.beyond.replay_updates")


def test_cells_reuse_the_paper_grids_and_replay_targets() -> None:
    cells = REGISTRY["replay_updates"].cells(False)
    assert len(cells) == 8 * 108
    for mode in ("replay", "online"):
        assert all(c in cells for c in grid_runs(mode).cells(False))
    v01_shared = [
        c
        for c in REGISTRY["replay_targets"].cells(False)
        if c.get("world") == "v0.1" and "replay_targets" not in c
    ]
    assert len(v01_shared) == 2 * 108 and all(c in cells for c in v01_shared)
    summed = [c for c in cells if c.get("replay_updates") == "summed"]
    passes = [c for c in cells if c.get("replay_passes") == 3]
    assert len(summed) == len(passes) == 2 * 108
    assert all(c["mode"] == "replay" for c in summed + passes)
    ids = [r.run_id for r in SweepConfig(experiments=["replay_updates"]).expand()]
    assert len(ids) == len(set(ids)) == 8 * 108 * ru.SEEDS
    assert "v0.1-replay-mcql-eta2-lam0.25-replay_updatessummed-s4" in ids


def grids(counts: dict[str, tuple[int, int, int]], seeds: int = 5) -> dict:
    """Arrays of every variant of the study where, per rule, the first k cells succeed for every
    seed (k from `counts[protocol]`, standard / Q(λ) / MCQ-L; on-line: every cell)."""
    out = {}
    for v in ru.DESIGN.variants:
        protocol = v.key.removeprefix("v0.1-")
        for r, k in zip(ru.RULES, counts.get(protocol, (36, 36, 36)), strict=True):
            s = np.zeros((36, seeds))
            s[:k] = 1.0
            out[(v.key, r)] = {"success": s}
    return out


def test_distance_and_counts_on_known_grids() -> None:
    arrays = grids({"replay": (3, 10, 20), "summed": (1, 12, 14)})
    n = [ru.successful(arrays, "replay", r).value * 36 for r in ru.RULES]
    assert n == pytest.approx([3, 10, 20])
    assert ru.distance(arrays, "replay").value == pytest.approx(2 + 2 + 6)
    assert ru.distance(arrays, "v0.1-summed").value == pytest.approx(0.0)
    assert ru.distance(arrays, "online").value == pytest.approx(35 + 24 + 22)


@pytest.mark.parametrize(
    ("counts", "word"),
    [
        ((1, 12, 14), "reproduces"),
        ((5, 8, 18), "reproduces"),  # every rule exactly 4 robots off
        ((1, 12, 19), "does not reproduce"),  # MCQ-L 5 robots off
        ((6, 12, 14), "does not reproduce"),  # standard 5 off
        ((4, 8, 12), "reproduces"),
    ],
)
def test_rule_1_on_known_grids(counts: tuple[int, int, int], word: str) -> None:
    arrays = grids({"summed": counts})
    judged = ru._judged(arrays, False)
    assert ru.reproduces(judged, "summed") == word
    assert ru.reproduces(judged, "v0.1-summed") == word


def test_rule_1_needs_the_orderings_and_five_seeds() -> None:
    # every count within ±4 on the means (5 / 8 / 14), but Q(λ)'s 8 is 20 robots in two seeds of
    # five and none in three: Q(λ) − standard is not shown above 0, so rule 1 is inconclusive
    arrays = grids({"summed": (5, 8, 14)})
    q = np.zeros((36, 5))
    q[:20, 3:] = 1.0
    arrays[("summed", "qlambda")] = {"success": q}
    judged = ru._judged(arrays, False)
    assert ru.successful(arrays, "summed", "qlambda").value * 36 == pytest.approx(8.0)
    assert judged["summed:within"] == "holds"
    assert judged["summed:mcql"] == "holds"
    assert judged["summed:qlambda"] == "inconclusive"
    assert ru.reproduces(judged, "summed") == "inconclusive"
    # an ordering that does not hold: no reproduction, whatever the counts
    assert ru.reproduces({**judged, "summed:qlambda": "does not hold"}, "summed") == (
        "does not reproduce"
    )
    four = ru._judged(grids({"summed": (1, 12, 14)}, seeds=4), False)
    assert four["summed:within"] == "not judged"
    assert ru.reproduces(four, "summed") == "not judged"
    assert ru.verdict(four) == ("not judged", None)


@pytest.mark.parametrize(
    ("summed", "passes", "word"),
    [
        ("reproduces", "does not reproduce", "holds"),
        ("does not reproduce", "reproduces", "holds"),
        ("does not reproduce", "does not reproduce", "does not hold"),
        ("does not reproduce", "inconclusive", "inconclusive"),
        ("not judged", "not judged", "not judged"),
    ],
)
def test_rule_3_the_headline(summed: str, passes: str, word: str) -> None:
    judged = {}
    for v, w in (("summed", summed), ("passes3", passes)):
        if w == "reproduces":
            judged.update({f"{v}:within": "holds", f"{v}:mcql": "holds", f"{v}:qlambda": "holds"})
        elif w == "does not reproduce":
            judged.update({f"{v}:within": "does not hold"})
        elif w == "inconclusive":
            judged.update({f"{v}:within": "holds", f"{v}:mcql": "holds"})
            judged[f"{v}:qlambda"] = "inconclusive"
        else:
            judged[f"{v}:within"] = "not judged"
    assert ru.verdict(judged)[0] == word
    # v0.1's words never change the headline
    judged.update({"v0.1-summed:within": "holds", "v0.1-summed:mcql": "holds"})
    judged["v0.1-summed:qlambda"] = "holds"
    assert ru.verdict(judged)[0] == word


def test_the_table_1_part_on_known_grids() -> None:
    arrays = grids({"replay": (3, 10, 20), "summed": (1, 12, 14), "passes3": (1, 12, 19)})
    text, data = ru.beside_table_1(arrays, False)
    rows = {(d["world"], d["protocol"]): d for d in data["table_1"]}
    assert len(rows) == 8
    assert rows[("paper", "summed")]["reproduces_table_1"] == "reproduces"
    assert rows[("paper", "passes3")]["reproduces_table_1"] == "does not reproduce"
    assert rows[("v0.1", "replay")]["distance"]["value"] == pytest.approx(10.0)
    assert rows[("paper", "online")]["reproduces_table_1"] == "—"
    assert rows[("paper", "summed")]["online_more_robust"] == "holds"
    assert "distance D" in text and "Finding 6 per rule" in text


def test_quick_run_writes_its_section(tmp_path: Path) -> None:
    out = tmp_path / "ru"
    args = ["reproduce", "--quick", "--experiment", "replay_updates", "--out", str(out)]
    assert main([*args, "--workers", "2", "--no-progress"]) == 0
    data = json.loads((out / "replay_updates.json").read_text())
    assert data["worlds"] == ["paper", "v0.1"]
    assert data["verdict"] == "not judged"  # one rule: rules 1 and 3 need the three
    assert data["judged"]["summed:within"] == "not judged"
    assert "summed:gap" in data["judged"]
    md = (out / "replay_updates.md").read_text()
    for label in ("on-line − replay, summed", "on-line − v0.1: replay, 3 passes"):
        assert label in md
    manifest = json.loads((out / "store" / "manifest.json").read_text())
    configs = [r["config"] for r in manifest["runs"]]
    assert sum(c["replay_updates"] == "summed" for c in configs) == 2 * 2 * 5
    assert sum(c["replay_passes"] == 3 for c in configs) == 2 * 2 * 5
