"""The results store: atomic files, verification, resume of partial/corrupt runs, refusals."""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pytest
from exp_helpers import assert_same_store, tiny

import onlineq.results
from onlineq.experiments.sweeps import job as run
from onlineq.experiments.sweeps.runner import final_window, run_sweep
from onlineq.experiments.sweeps.spec import SweepConfig
from onlineq.experiments.sweeps.store import (
    NotAStoreError,
    Store,
    StoreError,
    StoreMismatchError,
    StoreVersionError,
    atomic_write_bytes,
    check_run,
    read_log,
    run_dir,
)


def _cfg(**kw: object) -> SweepConfig:
    return SweepConfig(base=tiny(), grid={"rule": ["mcql", "standard"], "lam": [0.0, 1.0]}, **kw)


@pytest.fixture(scope="module")
def reference(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """An uninterrupted run of the 4-run sweep (the reference the other stores must equal)."""
    path = tmp_path_factory.mktemp("ref") / "store"
    run_sweep(_cfg(), path, workers=2, progress=False)
    return path


def _attempts(path: Path) -> dict[str, tuple[str, int]]:
    out = {}
    for d in sorted((path / "runs").iterdir()):
        s = d / "summary.json"
        try:
            out[d.name] = (json.loads(s.read_text())["attempt"], s.stat().st_mtime_ns)
        except (OSError, ValueError, KeyError):
            continue
    return out


def test_a_sweep_writes_verified_runs_that_match_train(reference: Path) -> None:
    st = Store.open(reference)
    assert [c.state for c in st.scan().values()] == ["complete"] * 4
    manifest = json.loads((reference / "manifest.json").read_text())
    assert manifest["format_version"] == 2 and len(manifest["runs"]) == 4  # logs with run_id
    assert [r["seed"] for r in manifest["runs"]] == [r.seed for r in _cfg().expand()]
    spec = st.runs[1]
    train = run._train_fn(None)
    res = train(spec.config)
    log = st.log(spec.run_id)
    for col in ("payoff", "outcome", "steps", "updates", "temperature"):
        np.testing.assert_array_equal(log[col], np.asarray(getattr(res, col)))
    s = st.summary(spec.run_id)
    w = final_window(spec.config.trials)
    assert w == 8
    assert s["final_payoff"] == pytest.approx(float(np.mean(res.payoff[-w:])))
    assert s["goals"] + s["crashes"] + s["timeouts"] == s["trials"] == 40
    assert s["total_updates"] == int(np.sum(res.updates, dtype=np.int64))
    goal_steps = res.steps[-w:][res.outcome[-w:] == 1]
    if len(goal_steps):
        assert s["final_trial_length"] == pytest.approx(float(np.mean(goal_steps)))
    else:
        assert s["final_trial_length"] is None
    assert s["successful"] == (s["final_payoff"] > 0.95)


def test_rerun_of_a_complete_sweep_recomputes_nothing(reference: Path, tmp_path: Path) -> None:
    import shutil

    path = tmp_path / "store"
    shutil.copytree(reference, path)
    before = _attempts(path)
    rep = run_sweep(_cfg(), path, workers=2, progress=False)
    assert rep.ran == [] and len(rep.skipped) == 4
    assert _attempts(path) == before


@pytest.mark.parametrize(
    ("damage", "state"),
    [
        ("flip_log", "corrupt"),
        ("truncate_log", "corrupt"),
        ("truncate_agent", "corrupt"),
        ("truncate_summary", "corrupt"),
        ("delete_summary", "partial"),
        ("delete_log", "corrupt"),
        ("garbage_summary", "corrupt"),
    ],
)
def test_damaged_runs_are_detected_reported_and_redone(
    reference: Path, tmp_path: Path, damage: str, state: str, capsys: pytest.CaptureFixture[str]
) -> None:
    import shutil

    path = tmp_path / "store"
    shutil.copytree(reference, path)
    victim = Store.open(path).runs[2].run_id
    d = path / "runs" / victim
    if damage == "flip_log":
        b = bytearray((d / "log.parquet").read_bytes())
        b[len(b) // 2] ^= 0xFF
        (d / "log.parquet").write_bytes(bytes(b))
    elif damage.startswith("truncate_"):
        f = (
            d
            / {"log": "log.parquet", "agent": "agent.npz", "summary": "summary.json"}[
                damage.split("_")[1]
            ]
        )
        f.write_bytes(f.read_bytes()[: f.stat().st_size // 2])
    elif damage == "delete_summary":
        (d / "summary.json").unlink()
    elif damage == "delete_log":
        (d / "log.parquet").unlink()
    elif damage == "garbage_summary":
        (d / "summary.json").write_text('{"run_id": "someone-else", "files": {}}')
    assert check_run(path, victim).state == state
    # load reports it, never uses it
    df = onlineq.results.load(path)
    assert df.attrs["incomplete"] == [victim]
    row = df.set_index("run_id").loc[victim]
    assert row["state"] == state
    assert row["final_payoff"] is None or np.isnan(row["final_payoff"])
    with pytest.raises(StoreError, match=state):
        Store.open(path).log(victim)
    # resume redoes exactly that run, reports it, and the store equals the reference
    before = _attempts(path)
    rep = run_sweep(_cfg(), path, workers=1, progress=False)
    assert rep.ran == [victim]
    assert [r[:2] for r in rep.redone] == [(victim, state)]
    assert f"redoing {victim}: {state}" in capsys.readouterr().out
    after = _attempts(path)
    assert {k: v for k, v in after.items() if k != victim} == {
        k: v for k, v in before.items() if k != victim
    }
    assert_same_store(reference, path)


def test_a_different_sweep_is_refused_before_anything_is_written(
    reference: Path, tmp_path: Path
) -> None:
    import shutil

    path = tmp_path / "store"
    shutil.copytree(reference, path)
    listing = sorted(p.relative_to(path) for p in path.rglob("*"))
    other = SweepConfig(base=tiny(), grid={"rule": ["mcql"], "lam": [0.0, 1.0]})
    with pytest.raises(StoreMismatchError, match=r"different sweep.*grid\.rule"):
        run_sweep(other, path, workers=1, progress=False)
    with pytest.raises(StoreMismatchError, match="seeds"):
        run_sweep(_cfg(seeds=2), path, workers=1, progress=False)
    assert sorted(p.relative_to(path) for p in path.rglob("*")) == listing


def test_an_incompatible_store_version_is_refused(reference: Path, tmp_path: Path) -> None:
    import shutil

    path = tmp_path / "store"
    shutil.copytree(reference, path)
    m = json.loads((path / "manifest.json").read_text())
    m["format_version"] = 99
    (path / "manifest.json").write_text(json.dumps(m))
    for action in (
        lambda: Store.open(path),
        lambda: onlineq.results.load(path),
        lambda: run_sweep(_cfg(), path, workers=1, progress=False),
    ):
        with pytest.raises(StoreVersionError, match=r"format version 99.*incompatible"):
            action()


def test_a_directory_that_is_not_a_store_is_refused(tmp_path: Path) -> None:
    with pytest.raises(NotAStoreError, match="not an onlineq results store"):
        onlineq.results.load(tmp_path)
    with pytest.raises(NotAStoreError, match="no such directory"):
        Store.open(tmp_path / "nope")
    (tmp_path / "manifest.json").write_text('{"format": "something else"}')
    with pytest.raises(NotAStoreError, match="not an onlineq results store manifest"):
        Store.open(tmp_path)
    (tmp_path / "manifest.json").write_text("{truncated")
    with pytest.raises(NotAStoreError, match="unreadable manifest"):
        Store.open(tmp_path)
    busy = tmp_path / "busy"
    busy.mkdir()
    (busy / "notes.txt").write_text("mine")
    with pytest.raises(NotAStoreError, match="not an onlineq results store"):
        run_sweep(_cfg(), busy, workers=1, progress=False)
    assert [p.name for p in busy.iterdir()] == ["notes.txt"]


@pytest.mark.parametrize("bad", ["../evil", "..", ".", "a/b", "", ".hidden", "x\0y"])
def test_run_paths_never_escape_the_store(tmp_path: Path, bad: str) -> None:
    with pytest.raises(StoreError, match="run id"):
        run_dir(tmp_path, bad)


def test_atomic_write_keeps_the_old_file_when_the_writer_fails(tmp_path: Path) -> None:
    from onlineq.experiments.sweeps.store import atomic_write

    target = tmp_path / "f.json"
    atomic_write_bytes(target, b"old")

    def boom(p: Path) -> None:
        p.write_bytes(b"half")
        raise OSError("disk full")

    with pytest.raises(OSError, match="disk full"):
        atomic_write(target, boom)
    assert target.read_bytes() == b"old"
    assert [p.name for p in tmp_path.iterdir()] == ["f.json"]


def test_results_load_gives_summaries_and_logs(reference: Path) -> None:
    df, logs = onlineq.results.load(reference, logs=True)
    assert list(df.run_id) == [r.run_id for r in _cfg().expand()]
    assert set(df.state) == {"complete"}
    assert {"rule", "lam", "eta", "world.max_steps", "final_payoff", "total_updates"} <= set(
        df.columns
    )
    assert list(df["rule"]) == ["mcql", "mcql", "standard", "standard"]
    for rid, log in logs.items():
        raw = read_log(reference / "runs" / rid / "log.parquet")
        np.testing.assert_array_equal(log["payoff"].to_numpy(), raw["payoff"])
        row = df.set_index("run_id").loc[rid]
        assert row["total_updates"] == int(log["updates"].sum())
        assert row["trials"] == len(log)


def test_files_get_the_usual_permissions(reference: Path) -> None:
    mask = os.umask(0o022)
    os.umask(mask)
    for f in (reference / "manifest.json", *reference.glob("runs/*/summary.json")):
        assert os.stat(f).st_mode & 0o777 == 0o666 & ~mask, f


def test_a_second_sweep_on_a_running_store_is_refused(reference: Path, tmp_path: Path) -> None:
    import shutil

    path = tmp_path / "store"
    shutil.copytree(reference, path)
    with Store.open(path).lock(), pytest.raises(StoreError, match="another sweep is running"):
        run_sweep(_cfg(), path, workers=1, progress=False)
    assert run_sweep(_cfg(), path, workers=1, progress=False).ran == []  # lock released
