"""Crash safety (issue 6): SIGKILL at random moments, damaged files, incompatible stores, a run
that really diverges.

Also part of this row, elsewhere in the suite (see docs/reliability.md):
``tests/experiments/test_exp_resume.py`` (kills right after a run completes) and
``tests/experiments/test_exp_store.py::test_damaged_runs_are_detected_reported_and_redone``
(seven kinds of damage, detected on load and on resume, redone).
"""

from __future__ import annotations

import json
import os
import random
import shutil
import signal
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest
from exp_helpers import assert_same_store, run_cli, tiny

import onlineq
import onlineq.results
from onlineq.experiments.sweeps.runner import run_sweep
from onlineq.experiments.sweeps.spec import SweepConfig
from onlineq.experiments.sweeps.store import (
    NotAStoreError,
    Store,
    StoreError,
    StoreVersionError,
    check_run,
    read_log,
)

KILLS = 6
"""SIGKILLs the random-kill test aims for (each followed by a resume)."""


def _sweep() -> SweepConfig:
    return SweepConfig(
        base=tiny(trials=2000, max_steps=200),
        grid={"rule": ["standard", "qlambda", "mcql"], "lam": [0.0, 0.5, 1.0], "mode": ["online"]},
        seeds=2,
    )


def _listing(path: Path) -> dict[str, bytes]:
    """Every file under `path` with its bytes (to prove nothing changed)."""
    return {
        str(p.relative_to(path)): p.read_bytes() for p in sorted(path.rglob("*")) if p.is_file()
    }


def _complete(path: Path) -> dict[str, tuple[str, int]]:
    out = {}
    for d in sorted((path / "runs").iterdir()) if (path / "runs").is_dir() else []:
        if check_run(path, d.name).state == "complete":
            s = d / "summary.json"
            out[d.name] = (json.loads(s.read_text())["attempt"], s.stat().st_mtime_ns)
    return out


def _wait_group_gone(pgid: int, timeout: float = 30.0) -> None:
    """Waits until no process of the process group `pgid` is left (bounded)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            os.killpg(pgid, 0)
        except ProcessLookupError:
            return
        time.sleep(0.01)
    raise AssertionError(f"processes of the killed sweep (group {pgid}) alive after {timeout} s")


def _assert_whole(store: Path) -> None:
    """After a kill: no run is corrupt, and every file under its final name is whole."""
    if not (store / "manifest.json").exists():
        assert not (store / "runs").exists() or not any((store / "runs").iterdir())
        return
    st = Store.open(store)  # the manifest is whole
    for spec in st.runs:
        state = check_run(store, spec.run_id).state
        assert state in ("complete", "partial", "missing"), (spec.run_id, state)
        d = store / "runs" / spec.run_id
        if (d / "log.parquet").exists():
            assert len(read_log(d / "log.parquet")["payoff"]) == spec.config.trials
        if (d / "agent.npz").exists():
            onlineq.Agent.load(d / "agent.npz")


def test_sigkill_at_random_moments_then_resume_equals_an_uninterrupted_sweep(
    tmp_path: Path,
) -> None:
    cfg = _sweep()
    n_runs = len(cfg.expand())
    cfg_file = tmp_path / "sweep.json"
    cfg_file.write_text(json.dumps(cfg.canonical()))
    # the uninterrupted reference first; its wall time calibrates the kill moments
    straight = tmp_path / "straight"
    t0 = time.monotonic()
    run_sweep(cfg, straight, workers=1, progress=False)
    per_run = (time.monotonic() - t0) / n_runs
    store = tmp_path / "killed"
    rng = random.Random(20240606)
    seen: dict[str, tuple[str, int]] = {}
    kills, attempts, partial = 0, 0, 0
    while kills < KILLS and attempts < 4 * KILLS:
        attempts += 1
        workers = 1 + attempts % 2  # alternate 1 and 2 worker processes
        proc = run_cli(
            [
                "sweep",
                str(cfg_file),
                "--out",
                str(store),
                "--no-progress",
                "--workers",
                f"{workers}",
            ],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            start_new_session=True,  # its workers share its process group (see below)
        )
        try:
            # a random moment, relative to progress (robust to a loaded machine): the first
            # attempt dies while starting or creating the store; later ones one run later plus a
            # random part of a run (mid-training, mid-write, between runs)
            if attempts == 1:
                wait_runs, extra = -1, rng.uniform(0.0, 1.0)
            else:
                wait_runs, extra = 0, rng.uniform(0.0, 1.2) * per_run
            target = len(seen) + wait_runs
            start = time.monotonic()
            while proc.poll() is None and time.monotonic() - start < 120:
                if wait_runs < 0 or len(list(store.glob("runs/*/summary.json"))) > target:
                    break
                time.sleep(0.001)
            time.sleep(extra)
            finished = proc.poll() is not None
            if not finished:
                os.kill(proc.pid, signal.SIGKILL)
        finally:
            proc.wait()
        # Only the sweep process was killed; its workers die on their own (their parent's
        # death). A worker may still finish the run it holds the lock for, so the snapshot below
        # waits until the whole process group is gone.
        _wait_group_gone(proc.pid)
        _assert_whole(store)
        if (store / "manifest.json").exists():
            partial += sum(c.state == "partial" for c in Store.open(store).scan().values())
        done = _complete(store)
        assert {k: done[k] for k in seen} == seen, "a complete run was recomputed or changed"
        seen = done
        if finished:
            assert proc.returncode == 0
            break
        kills += 1
    assert kills >= KILLS - 1, f"only {kills} kills landed in {attempts} attempts"
    print(
        f"\nsurvived {kills} SIGKILLs ({partial} left a run half-written); "
        f"{len(seen)}/{n_runs} runs complete before the resume"
    )
    rep = run_sweep(cfg, store, workers=2, progress=False)
    assert sorted(rep.skipped) == sorted(seen)
    assert len(rep.ran) == n_runs - len(seen)
    assert {k: v for k, v in _complete(store).items() if k in seen} == seen
    assert len(_complete(store)) == n_runs
    assert not list(store.glob("runs/*/.*")), "temporary files left behind"
    assert_same_store(straight, store)


# ---- damaged files -----------------------------------------------------------------------------


@pytest.fixture(scope="module")
def small_store(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("ref") / "store"
    run_sweep(SweepConfig(base=tiny(), grid={"lam": [0.0, 1.0]}), path, workers=1, progress=False)
    return path


def _cfg_small() -> SweepConfig:
    return SweepConfig(base=tiny(), grid={"lam": [0.0, 1.0]})


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("name", ["log.parquet", "agent.npz", "summary.json"])
def test_a_random_byte_flip_anywhere_is_detected_on_load_and_redone_on_resume(
    small_store: Path, tmp_path: Path, name: str, seed: int
) -> None:
    path = tmp_path / "store"
    shutil.copytree(small_store, path)
    victim = "lam1-s0"
    f = path / "runs" / victim / name
    data = bytearray(f.read_bytes())
    rng = random.Random(seed)
    if seed == 5:
        data = data[: rng.randrange(len(data))]  # truncated
    else:
        data[rng.randrange(len(data))] ^= 1 << rng.randrange(8)  # one flipped bit
    f.write_bytes(bytes(data))
    state = check_run(path, victim).state
    assert state == "corrupt"
    df = onlineq.results.load(path)
    assert df.attrs["incomplete"] == [victim]
    with pytest.raises(StoreError, match="corrupt"):
        Store.open(path).log(victim)
    rep = run_sweep(_cfg_small(), path, workers=1, progress=False)
    assert rep.ran == [victim] and [r[:2] for r in rep.redone] == [(victim, "corrupt")]
    assert_same_store(small_store, path)


@pytest.mark.parametrize(
    "damage", ["truncate", "empty", "flip", "not_json", "wrong_format", "no_runs"]
)
def test_a_damaged_manifest_is_refused_on_load_and_on_resume_and_nothing_changes(
    small_store: Path, tmp_path: Path, damage: str
) -> None:
    path = tmp_path / "store"
    shutil.copytree(small_store, path)
    m = path / "manifest.json"
    text = m.read_bytes()
    if damage == "truncate":
        m.write_bytes(text[: len(text) // 2])
    elif damage == "empty":
        m.write_bytes(b"")
    elif damage == "flip":
        m.write_bytes(text.replace(b"{", b"\xff", 1))
    elif damage == "not_json":
        m.write_text("[1, 2, 3]")
    elif damage == "wrong_format":
        m.write_text(json.dumps({**json.loads(text), "format": "someone-else"}))
    else:
        d = json.loads(text)
        del d["runs"]
        m.write_text(json.dumps(d))
    before = _listing(path)
    for action in (
        lambda: onlineq.results.load(path),
        lambda: run_sweep(_cfg_small(), path, workers=1, progress=False),
    ):
        with pytest.raises(NotAStoreError, match="manifest"):
            action()
    assert _listing(path) == before


def test_an_incompatible_store_version_is_refused_everywhere_and_nothing_changes(
    small_store: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from onlineq.cli import main

    path = tmp_path / "store"
    shutil.copytree(small_store, path)
    m = json.loads((path / "manifest.json").read_text())
    m["format_version"] = 3
    m["onlineq_version"] = "9.9.9"
    (path / "manifest.json").write_text(json.dumps(m))
    before = _listing(path)
    for action in (
        lambda: Store.open(path),
        lambda: onlineq.results.load(path),
        lambda: run_sweep(_cfg_small(), path, workers=1, progress=False),
    ):
        with pytest.raises(StoreVersionError, match=r"format version 3 .*9\.9\.9.*incompatible"):
            action()
    cfg_file = tmp_path / "sweep.json"
    cfg_file.write_text(json.dumps(_cfg_small().canonical()))
    for argv in (
        ["sweep", str(cfg_file), "--out", str(path), "--no-progress"],
        ["plot", str(path), "--out", str(tmp_path / "figs")],
        ["report", str(path), "--out", str(tmp_path / "rep")],
    ):
        assert main(argv) == 2
        assert "incompatible" in capsys.readouterr().err
    assert _listing(path) == before
    assert not (tmp_path / "figs").exists() and not (tmp_path / "rep").exists()


# ---- a run that really diverges ----------------------------------------------------------------

DIVERGING = {"eta": 1000.0, "world.goal_payoff": 1e308}
"""A valid config whose weights really overflow: the goal payoff 1e308 times η = 1000 makes the
first goal trial's TD update inf (then NaN). No fake train function is involved."""


def test_a_really_diverging_run_stops_is_recorded_with_its_trial_and_the_sweep_goes_on(
    tmp_path: Path,
) -> None:
    base = tiny(trials=300, max_steps=200, eta=DIVERGING["eta"])
    cfg = SweepConfig(base=base, grid={"world.goal_payoff": [1.0, 1e308, 2.0]})
    rep = run_sweep(cfg, tmp_path / "s", workers=2, progress=False)
    st = Store.open(tmp_path / "s")
    (rid,) = [r.run_id for r in st.runs if r.config.world.goal_payoff == 1e308]
    assert [d[0] for d in rep.diverged] == [rid]
    assert sorted(rep.ran) == sorted(r.run_id for r in st.runs)  # the others ran too
    s = st.summary(rid)
    t = s["diverged_at"]
    assert s["status"] == "diverged" and s["successful"] is False and s["final_payoff"] is None
    log = st.log(rid)
    # training stopped at the diverged trial: the first goal (the 1e308 payoff) is the last trial
    assert s["trials"] == len(log["payoff"]) == t + 1 < 300
    assert log["outcome"][t] == 1 and not np.any(log["outcome"][:t] == 1)
    # its agent file holds the non-finite weights, and loading it says so instead of using them
    with np.load(st.agent_path(rid), allow_pickle=False) as z:
        assert not np.isfinite(z["params"]).all()
    with pytest.raises(ValueError, match=r"weights = (NaN|inf|-inf): every weight must be finite"):
        onlineq.Agent.load(st.agent_path(rid))
    for other in st.runs:
        if other.run_id != rid:
            o = st.summary(other.run_id)
            assert (o["status"], o["diverged_at"], o["trials"]) == ("ok", None, 300)
    # and the same run in-process reports the same trial
    res = onlineq.train(st.spec(rid).config)
    assert res.diverged_at == t
    # a diverged run is complete: a resume keeps it
    assert run_sweep(cfg, tmp_path / "s", workers=1, progress=False).ran == []
