"""Extending a store (`--extend`): a sweep that only adds runs grows the store; its runs are kept
and the result is the store a fresh sweep of the larger config would have written."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from exp_helpers import assert_same_store, tiny

from onlineq.experiments.sweeps.runner import run_sweep
from onlineq.experiments.sweeps.spec import SweepConfig
from onlineq.experiments.sweeps.store import Store, StoreMismatchError


def _cfg(seeds: int, lams: tuple[float, ...] = (0.0,), trials: int = 30) -> SweepConfig:
    return SweepConfig(
        base=tiny(trials=trials),
        grid={"rule": ["mcql", "standard"], "lam": list(lams)},
        seeds=seeds,
    )


def _attempts(path: Path) -> dict[str, str]:
    return {
        d.name: json.loads((d / "summary.json").read_text())["attempt"]
        for d in sorted((path / "runs").iterdir())
    }


def test_more_seeds_and_cells_extend_to_the_fresh_store(tmp_path: Path) -> None:
    small, big = _cfg(1), _cfg(2, lams=(0.0, 1.0))
    grown, fresh = tmp_path / "grown", tmp_path / "fresh"
    run_sweep(small, grown, workers=1, progress=False)
    before = _attempts(grown)
    with pytest.raises(StoreMismatchError, match="--extend"):
        run_sweep(big, grown, workers=1, progress=False)  # refused without extend
    assert _attempts(grown) == before
    report = run_sweep(big, grown, workers=1, progress=False, extend=True)
    assert sorted(report.skipped) == sorted(before)  # the old runs were kept, not redone
    assert len(report.ran) == len(big.expand()) - len(before)
    after = _attempts(grown)
    assert {k: after[k] for k in before} == before
    st = Store.open(grown)
    assert st.config.canonical() == big.canonical()
    assert st.manifest["extended"][0]["sweep"] == small.canonical()
    run_sweep(big, fresh, workers=1, progress=False)
    assert_same_store(grown, fresh)  # same bits as a store created for the big sweep


@pytest.mark.parametrize(
    "other",
    [
        _cfg(1, trials=31),  # every run's config changes
        SweepConfig(base=tiny(trials=30), grid={"rule": ["mcql"], "lam": [0.0]}, seeds=1),
    ],
    ids=["changed-run", "fewer-runs"],
)
def test_an_extension_that_changes_or_drops_a_run_is_refused(tmp_path: Path, other) -> None:
    st = tmp_path / "st"
    run_sweep(_cfg(1), st, workers=1, progress=False)
    manifest = (st / "manifest.json").read_bytes()
    with pytest.raises(StoreMismatchError, match="cannot extend: run "):
        run_sweep(other, st, workers=1, progress=False, extend=True)
    assert (st / "manifest.json").read_bytes() == manifest  # nothing written


def _cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "onlineq", *args], capture_output=True, text=True, timeout=300
    )


def test_cli_extend(tmp_path: Path) -> None:
    small, big = tmp_path / "small.json", tmp_path / "big.json"
    small.write_text(_cfg(1).model_dump_json())
    big.write_text(_cfg(2).model_dump_json())
    st = tmp_path / "st"
    assert _cli("sweep", str(small), "--out", str(st), "--no-progress").returncode == 0
    refused = _cli("sweep", str(big), "--out", str(st), "--no-progress")
    assert refused.returncode == 2
    assert "--extend" in refused.stderr and "Traceback" not in refused.stderr
    done = _cli("sweep", str(big), "--out", str(st), "--no-progress", "--extend")
    assert done.returncode == 0, done.stderr
    assert "extended from 2 to 4 runs" in done.stderr
    assert len(Store.open(st).runs) == 4


def test_an_experiment_that_declares_more_runs_extends_under_the_same_sweep(
    tmp_path: Path,
) -> None:
    """`--experiment X --extend` after X gained cells: same sweep config, longer run list."""
    from onlineq.experiments.sweeps.registry import REGISTRY, Runs, experiment

    a, b = {"lam": 0.0, "trials": 20, "t_trials": 10}, {"lam": 1.0, "trials": 20, "t_trials": 10}
    st = tmp_path / "st"

    def register(*cells: dict) -> None:
        REGISTRY.pop("extend_toy", None)
        experiment("extend_toy", "toy", group="beyond", runs=Runs(full=cells, quick=cells))(
            lambda s, o: None
        )

    try:
        register(a)
        cfg = SweepConfig(base=tiny(), experiments=["extend_toy"])
        run_sweep(cfg, st, workers=1, progress=False)
        register(a, b)
        with pytest.raises(StoreMismatchError, match="run list differs"):
            run_sweep(cfg, st, workers=1, progress=False)
        report = run_sweep(cfg, st, workers=1, progress=False, extend=True)
        assert len(report.skipped) == 1 and len(report.ran) == 1
    finally:
        REGISTRY.pop("extend_toy", None)
