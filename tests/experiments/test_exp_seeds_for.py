"""Replicates per experiment (`SweepConfig.experiment_seeds`, `--seeds-for NAME=N`): the paper's
cells at one count beside another experiment's at another, in one sweep (and so one store that a
10-seed reproduction can be extended from)."""

from __future__ import annotations

import json
import subprocess
import sys
from collections import Counter
from typing import Any

import pytest
from pydantic import ValidationError

from onlineq.experiments.sweeps.registry import REGISTRY
from onlineq.experiments.sweeps.spec import SweepConfig


def _per_cell(cfg: SweepConfig) -> dict[str, int]:
    """Replicates of each cell of the expanded run list."""
    return dict(Counter(json.dumps(r.cell, sort_keys=True) for r in cfg.expand()))


def _cells_of(name: str) -> set[str]:
    """The canonical cells (as the runs record them) of one experiment's full runs."""
    return set(_per_cell(SweepConfig(experiments=[name])))


def test_each_experiment_gets_its_count_and_a_shared_cell_the_most() -> None:
    cfg = SweepConfig(
        experiments=["figure_4", "replay_targets"],
        seeds=2,
        experiment_seeds={"replay_targets": 7},
    )
    counts = _per_cell(cfg)
    fig4 = _cells_of("figure_4")
    own = _cells_of("replay_targets") - fig4
    assert fig4 and own
    # replay_targets needs Fig. 4's cells too (its "current" variant): they get 7, not 2
    assert {counts[k] for k in fig4} == {7}
    assert {counts[k] for k in own} == {7}
    lower = SweepConfig(
        experiments=["figure_4", "replay_targets"],
        seeds=6,
        experiment_seeds={"figure_4": 3},
    )
    counts = _per_cell(lower)
    # figure_4 asks for 3, replay_targets for 6 (the sweep's seeds) on the same cells: 6
    assert {counts[k] for k in fig4} == {6}
    only_fig4 = SweepConfig(experiments=["figure_4"], seeds=6, experiment_seeds={"figure_4": 3})
    assert set(_per_cell(only_fig4).values()) == {3}


def test_the_least_an_experiment_declares_still_holds() -> None:
    least = REGISTRY["robustness"].runs.seeds  # type: ignore[union-attr]
    cfg = SweepConfig(experiments=["robustness"], quick=True, experiment_seeds={"robustness": 1})
    assert set(_per_cell(cfg).values()) == {least}
    # and the sweep says so (`run_sweep` prints a note), not silently
    assert least > 1 and cfg.seeds_raised() == {"robustness": (1, least)}
    enough = {"robustness": least}
    assert (
        SweepConfig(experiments=["robustness"], quick=True, experiment_seeds=enough).seeds_raised()
        == {}
    )
    full = SweepConfig(
        experiments=["figure_4", "replay_momentum"], experiment_seeds={"replay_momentum": 5}
    )
    assert full.seeds_raised() == {"replay_momentum": (5, 10)}


def test_without_experiment_seeds_the_sweep_is_unchanged() -> None:
    a = SweepConfig(experiments=["figure_4"], quick=True, seeds=2)
    b = SweepConfig(experiments=["figure_4"], quick=True, seeds=2, experiment_seeds={})
    assert a.canonical() == b.canonical()
    assert [r.run_id for r in a.expand()] == [r.run_id for r in b.expand()]


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        (
            {"experiments": ["figure_4"], "experiment_seeds": {"robustness": 5}},
            "experiment_seeds: 'robustness' is not an experiment of this sweep",
        ),
        (
            {"grid": {"lam": [0.0]}, "experiment_seeds": {"figure_4": 5}},
            "experiment_seeds: only for experiments",
        ),
        ({"experiments": ["figure_4"], "experiment_seeds": {"figure_4": 0}}, "experiment_seeds"),
    ],
    ids=["not-in-sweep", "grid", "zero"],
)
def test_bad_experiment_seeds_name_the_field(kwargs: dict[str, Any], message: str) -> None:
    with pytest.raises((ValueError, ValidationError), match=message):
        SweepConfig(**kwargs)


def _cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "onlineq", *args], capture_output=True, text=True, timeout=120
    )


@pytest.mark.parametrize(
    ("value", "message"),
    [("robustness", "expected NAME=N"), ("robustness=0", "must be >= 1"), ("=3", "NAME=N")],
)
def test_cli_seeds_for_rejects_a_malformed_value(tmp_path, value: str, message: str) -> None:
    out = tmp_path / "out"
    r = _cli("reproduce", "--quick", "--seeds-for", value, "--out", str(out), "--no-progress")
    assert r.returncode == 2
    assert "--seeds-for" in r.stderr and message in r.stderr
    assert not out.exists()  # nothing written


def test_cli_seeds_for_an_experiment_not_selected_is_refused(tmp_path) -> None:
    out = tmp_path / "out"
    r = _cli(
        "reproduce", "--quick", "--seeds-for", "robustness=5", "--out", str(out), "--no-progress"
    )
    assert r.returncode != 0
    assert "experiment_seeds: 'robustness' is not an experiment of this sweep" in r.stderr
    assert not (out / "store" / "manifest.json").exists()
