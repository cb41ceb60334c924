"""Crash safety: a sweep killed with SIGKILL at several points resumes to the same bits."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import time
from pathlib import Path

from exp_helpers import assert_same_store, run_cli, tiny

from onlineq.experiments.sweeps.runner import run_sweep
from onlineq.experiments.sweeps.spec import SweepConfig
from onlineq.experiments.sweeps.store import Store, check_run

N_RUNS = 12


def _config() -> SweepConfig:
    # long enough runs (~0.1-0.3 s each) that a kill lands mid-sweep
    return SweepConfig(
        base=tiny(trials=1500, max_steps=200),
        grid={
            "mode": ["online", "replay"],
            "rule": ["standard", "qlambda", "mcql"],
            "lam": [0.0, 1.0],
        },
    )


def _complete(path: Path) -> dict[str, tuple[str, int]]:
    """Complete runs: id -> (attempt id, summary mtime_ns)."""
    out = {}
    runs = path / "runs"
    for d in sorted(runs.iterdir()) if runs.is_dir() else []:
        if check_run(path, d.name).state == "complete":
            s = d / "summary.json"
            out[d.name] = (json.loads(s.read_text())["attempt"], s.stat().st_mtime_ns)
    return out


def _sweep_and_kill(cfg_file: Path, store: Path, after: int) -> int:
    """Starts the sweep CLI, SIGKILLs it once `after` more runs are complete; returns count."""
    start = len(_complete(store)) if store.exists() else 0
    proc = run_cli(
        ["sweep", str(cfg_file), "--out", str(store), "--workers", "1", "--no-progress"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and proc.poll() is None:
            if store.exists() and (store / "runs").exists():
                done = len(list(store.glob("runs/*/summary.json")))
                if done >= start + after:
                    break
            time.sleep(0.002)
        os.kill(proc.pid, signal.SIGKILL)
    finally:
        proc.wait()
    return len(_complete(store))


def test_sigkill_at_several_points_then_resume_equals_an_uninterrupted_sweep(
    tmp_path: Path,
) -> None:
    cfg = _config()
    assert len(cfg.expand()) == N_RUNS
    cfg_file = tmp_path / "sweep.json"
    cfg_file.write_text(json.dumps(cfg.canonical()))
    store = tmp_path / "killed"
    seen: dict[str, tuple[str, int]] = {}
    kills = 0
    for after in (1, 3, 2):
        n = _sweep_and_kill(cfg_file, store, after)
        done = _complete(store)
        assert n == len(done)
        # nothing complete was ever recomputed: same attempt id, same summary mtime
        assert {k: done[k] for k in seen} == seen
        seen = done
        if n < N_RUNS:
            kills += 1
        # every file in the store is whole: each run is complete, partial (no summary) or
        # missing, never a half-written file under its final name
        for spec in Store.open(store).runs:
            assert check_run(store, spec.run_id).state in ("complete", "partial", "missing")
    assert kills >= 2, "the sweep finished before it could be killed: runs too short"
    assert len(seen) < N_RUNS
    rep = run_sweep(cfg, store, workers=2, progress=False)
    assert sorted(rep.skipped) == sorted(seen)
    assert len(rep.ran) == N_RUNS - len(seen)
    done = _complete(store)
    assert {k: done[k] for k in seen} == seen
    assert len(done) == N_RUNS
    assert not list(store.glob("runs/*/.*")), "temporary files left behind"
    # and the result equals a sweep run straight through
    straight = tmp_path / "straight"
    run_sweep(cfg, straight, workers=2, progress=False)
    assert_same_store(straight, store)
