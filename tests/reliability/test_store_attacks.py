"""The results store under attack (issue 15): one regression test per numbered bug of the issue,
each of which failed on the code before its fix, and the less severe ones (a dead worker, a held
run lock, sizes declared by inputs). The store fuzzer is `test_store_fuzz.py`.

Every command here that could hang or eat memory on a broken store (a FIFO, ``/dev/zero``) runs
in a subprocess with a timeout and an address-space limit, so a regression fails the test instead
of hanging the suite or the machine.
"""

from __future__ import annotations

import contextlib
import json
import os
import resource
import shutil
import signal
import subprocess
import sys
import time
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from exp_helpers import SUBPROCESS_PRELUDE, assert_same_store, tiny

import onlineq
import onlineq.results
from onlineq.config import TrainConfig
from onlineq.experiments.sweeps.runner import run_sweep
from onlineq.experiments.sweeps.spec import SweepConfig
from onlineq.experiments.sweeps.store import NotAStoreError, Store, StoreError, check_run

RUNS = ("lam0-eta0.5-s0", "lam0-eta1-s0", "lam1-eta0.5-s0", "lam1-eta1-s0")


def _sweep() -> SweepConfig:
    return SweepConfig(
        base=tiny(trials=12, max_steps=20), grid={"lam": [0.0, 1.0], "eta": [0.5, 1.0]}
    )


@pytest.fixture(scope="module")
def pristine(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A finished 4-run store, never modified (each test copies it)."""
    path = tmp_path_factory.mktemp("pristine") / "store"
    run_sweep(_sweep(), path, workers=1, progress=False)
    assert [r.run_id for r in Store.open(path).runs] == list(RUNS)
    return path


@pytest.fixture
def store(pristine: Path, tmp_path: Path) -> Path:
    path = tmp_path / "store"
    shutil.copytree(pristine, path, symlinks=True)
    return path


@pytest.fixture
def cfg_file(tmp_path: Path) -> Path:
    path = tmp_path / "sweep.json"
    path.write_text(json.dumps(_sweep().canonical()))
    return path


@dataclass
class Result:
    rc: int | None
    """Exit code; None if it had to be killed after the timeout (it hung)."""
    out: str
    err: str


def _limit_memory() -> None:  # pragma: no cover - runs in the child
    resource.setrlimit(resource.RLIMIT_AS, (3 << 30, 3 << 30))


def _cli(args: list[str], timeout: float = 60, code: str | None = None) -> Result:
    """The CLI (or `code`) in a subprocess limited to 3 GiB of address space and `timeout` s."""
    code = code or SUBPROCESS_PRELUDE + f"sys.exit(main({args!r}))\n"
    proc = subprocess.Popen(
        [sys.executable, "-c", code],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=_limit_memory,
        start_new_session=True,
    )
    try:
        out, err = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        out, err = proc.communicate()
        return Result(None, out, err)
    return Result(proc.returncode, out, err)


def _load_states(store: Path) -> Result:
    """``results.load`` in a subprocess: prints ``{run_id: state}`` as JSON."""
    code = (
        "import json, onlineq.results\n"
        f"df = onlineq.results.load({str(store)!r})\n"
        "print(json.dumps(dict(zip(df.run_id, df.state))))\n"
    )
    return _cli([], code=code)


def _one_line_error(res: Result, command: str) -> None:
    """Exit code 2 and exactly one line on stderr, `onlineq <command>: error: ...`."""
    assert res.rc == 2, res
    assert "Traceback" not in res.err, res.err
    lines = res.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"onlineq {command}: error: "), res.err


def _snapshot(root: Path) -> dict[str, Any]:
    """Every entry below `root`, links not followed: kind and bytes (or link target)."""
    out: dict[str, Any] = {}
    for dirpath, dirnames, filenames in os.walk(root):
        for name in dirnames + filenames:
            p = Path(dirpath) / name
            rel = str(p.relative_to(root))
            if p.is_symlink():
                out[rel] = ("link", os.readlink(p))
            elif p.is_dir():
                out[rel] = ("dir",)
            elif p.is_file():
                out[rel] = ("file", p.read_bytes())
            else:
                out[rel] = ("special",)
    return out


# ---- 1. a kill during store creation ----------------------------------------------------------


@pytest.mark.parametrize("leftover", ["runs", "runs+locks", "temporary manifest", "empty"])
def test_a_sweep_killed_while_creating_its_store_resumes(
    pristine: Path, tmp_path: Path, cfg_file: Path, leftover: str
) -> None:
    """What a SIGKILL during creation can leave (the old order made ``runs/`` before renaming
    ``manifest.json`` into place; the new one writes the manifest first) is taken as empty: the
    resume creates the store and runs it all, equal to an uninterrupted sweep."""
    from onlineq.cli import main

    st = tmp_path / "st"
    st.mkdir()
    if leftover.startswith("runs"):
        (st / "runs").mkdir()
    if leftover == "runs+locks":
        (st / "locks").mkdir()
    if leftover == "temporary manifest":
        (st / ".manifest.json.abc123.tmp").write_text('{"format": "onlineq-res')
    assert main(["sweep", str(cfg_file), "--out", str(st), "--workers", "1", "--no-progress"]) == 0
    assert_same_store(pristine, st)
    assert sorted(p.name for p in st.iterdir()) == [
        ".lock",
        "locks",
        "manifest.json",
        "runs",
        "sessions",
    ]


def test_a_store_creation_that_dies_before_its_manifest_leaves_a_resumable_directory(
    pristine: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The creation is interrupted exactly where a SIGKILL did the damage: at the manifest's
    write. Then a resume (in the same process, nothing patched) completes the store."""
    import onlineq.experiments.sweeps.store as store_mod

    st = tmp_path / "st"
    real = store_mod.atomic_write_bytes

    def killed(path: Path, data: bytes) -> None:
        raise KeyboardInterrupt  # the process dies here

    monkeypatch.setattr(store_mod, "atomic_write_bytes", killed)
    with pytest.raises(KeyboardInterrupt):
        run_sweep(_sweep(), st, workers=1, progress=False)
    monkeypatch.setattr(store_mod, "atomic_write_bytes", real)
    run_sweep(_sweep(), st, workers=1, progress=False)
    assert_same_store(pristine, st)


def test_a_directory_with_files_of_its_own_is_still_refused(tmp_path: Path) -> None:
    st = tmp_path / "st"
    (st / "runs").mkdir(parents=True)
    (st / "runs" / "mine.txt").write_text("not a run")
    with pytest.raises(NotAStoreError, match="not an onlineq results store"):
        run_sweep(_sweep(), st, workers=1, progress=False)
    assert (st / "runs" / "mine.txt").read_text() == "not a run"
    assert sorted(p.name for p in st.rglob("*")) == ["mine.txt", "runs"]


# ---- 2. the manifest is cross-checked against each summary ------------------------------------


def _edit_manifest(store: Path, edit: str) -> list[str]:
    """Applies one edit to the manifest; returns the run ids whose entry it changed."""
    path = store / "manifest.json"
    m = json.loads(path.read_text())
    runs = m["runs"]
    if edit == "eta":
        runs[0]["config"]["eta"] = 0.4  # its summary (and its results) say 0.5
        changed = [runs[0]["run_id"]]
    elif edit == "swap configs":
        runs[0]["config"], runs[1]["config"] = runs[1]["config"], runs[0]["config"]
        changed = [runs[0]["run_id"], runs[1]["run_id"]]
    elif edit == "seed":
        runs[2]["seed"] += 1
        runs[2]["config"]["seed"] += 1
        changed = [runs[2]["run_id"]]
    elif edit == "cell":
        runs[3]["cell"]["lam"] = 0.5
        changed = [runs[3]["run_id"]]
    else:
        raise AssertionError(edit)
    path.write_text(json.dumps(m))
    return changed


@pytest.mark.parametrize("edit", ["eta", "swap configs", "seed", "cell", "no runs"])
def test_an_edited_manifest_is_refused_by_load_report_and_sweep_alike(
    store: Path, tmp_path: Path, cfg_file: Path, edit: str, capsys: pytest.CaptureFixture[str]
) -> None:
    """Issue 33, point 9: a run list that is not the sweep's (``"runs": []`` gave "runs: 0"
    beside complete runs; an edited entry) is refused by `results.load` and `report` as by
    `sweep`, in one line, and nothing is written."""
    from onlineq.cli import main

    if edit == "no runs":
        m = json.loads((store / "manifest.json").read_text())
        m["runs"] = []
        (store / "manifest.json").write_text(json.dumps(m))
    else:
        _edit_manifest(store, edit)
    before = _snapshot(store)
    with pytest.raises(NotAStoreError, match=r"invalid manifest .*(edited|no runs)"):
        onlineq.results.load(store)
    capsys.readouterr()
    assert main(["report", str(store), "--out", str(tmp_path / "rep")]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "manifest.json" in err, err
    assert not (tmp_path / "rep").exists()
    assert main(["sweep", str(cfg_file), "--out", str(store), "--no-progress"]) == 2
    assert _snapshot(store) == before


def test_a_summary_of_another_run_is_never_presented_under_the_manifests_config(
    store: Path,
) -> None:
    """A consistent manifest, but a run directory holding another run's files: that run is
    corrupt (the summary is cross-checked against the manifest's run), the others complete."""
    a, b = store / "runs" / RUNS[0], store / "runs" / RUNS[1]
    tmp = store / "runs" / "swap"
    a.rename(tmp)
    b.rename(a)
    tmp.rename(b)
    df = onlineq.results.load(store).set_index("run_id")
    for rid in RUNS:
        want = "corrupt" if rid in RUNS[:2] else "complete"
        assert df.loc[rid, "state"] == want, (rid, df.loc[rid, "reason"])
    with pytest.raises(StoreError, match="corrupt"):
        Store.open(store).summary(RUNS[0])


def test_a_manifest_listing_a_run_twice_is_refused(store: Path) -> None:
    path = store / "manifest.json"
    m = json.loads(path.read_text())
    m["runs"][1] = m["runs"][0]
    path.write_text(json.dumps(m))
    with pytest.raises(StoreError, match="listed twice"):
        onlineq.results.load(store)


def test_a_summary_forged_for_another_config_is_corrupt(store: Path) -> None:
    """A summary re-signed (its own checksum recomputed) after its config was changed."""
    from onlineq.experiments.sweeps.store import write_summary

    d = store / "runs" / RUNS[1]
    s = json.loads((d / "summary.json").read_text())
    s["config"]["eta"] = 0.5
    write_summary(d, s)
    assert check_run(store, RUNS[1]).state == "complete"  # intact as a file...
    chk = Store.open(store).check(RUNS[1])
    assert chk.state == "corrupt" and "config.eta: summary 0.5, manifest 1.0" in chk.reason


# ---- 3. special files are never read blindly --------------------------------------------------


def _special(store: Path, outside: Path) -> dict[str, str]:
    """Replaces one file of each run by a special file; returns run id -> what was done."""
    runs = store / "runs"
    (runs / RUNS[0] / "summary.json").unlink()
    (runs / RUNS[0] / "summary.json").symlink_to("/dev/zero")
    (runs / RUNS[1] / "summary.json").unlink()
    os.mkfifo(runs / RUNS[1] / "summary.json")
    (runs / RUNS[2] / "log.parquet").unlink()
    os.mkfifo(runs / RUNS[2] / "log.parquet")
    shutil.copy(runs / RUNS[3] / "agent.npz", outside / "agent.npz")  # the same bytes, outside
    (runs / RUNS[3] / "agent.npz").unlink()
    (runs / RUNS[3] / "agent.npz").symlink_to(outside / "agent.npz")
    os.mkfifo(store / "sessions" / "20990101T000000-1-1.json")
    return {
        RUNS[0]: "summary.json -> /dev/zero",
        RUNS[1]: "summary.json a FIFO",
        RUNS[2]: "log.parquet a FIFO",
        RUNS[3]: "agent.npz a link outside",
    }


def test_special_files_in_runs_are_corrupt_and_redone_and_nothing_hangs(
    pristine: Path, store: Path, tmp_path: Path, cfg_file: Path
) -> None:
    outside = tmp_path / "outside"
    outside.mkdir()
    _special(store, outside)
    outside_before = _snapshot(outside)
    res = _load_states(store)
    assert res.rc == 0, res
    assert json.loads(res.out) == dict.fromkeys(RUNS, "corrupt")
    rep = _cli(["report", str(store), "--out", str(tmp_path / "rep")])
    assert rep.rc == 0, rep
    sweep = _cli(["sweep", str(cfg_file), "--out", str(store), "--workers", "1", "--no-progress"])
    assert sweep.rc == 0, sweep
    assert all(f"redoing {rid}: corrupt" in sweep.out for rid in RUNS), sweep.out
    assert_same_store(pristine, store)
    assert _snapshot(outside) == outside_before
    assert Path(store / "sessions" / "20990101T000000-1-1.json").is_fifo()  # left alone


@pytest.mark.parametrize("special", ["fifo", "/dev/zero", "link to a copy"])
def test_a_special_manifest_is_refused_everywhere_in_one_line(
    store: Path, tmp_path: Path, cfg_file: Path, special: str
) -> None:
    manifest = store / "manifest.json"
    copy = tmp_path / "manifest-copy.json"
    shutil.copy(manifest, copy)
    manifest.unlink()
    if special == "fifo":
        os.mkfifo(manifest)
    elif special == "/dev/zero":
        manifest.symlink_to("/dev/zero")
    else:
        manifest.symlink_to(copy)
    before = _snapshot(store)
    res = _load_states(store)
    assert res.rc == 1 and "manifest.json: is a" in res.err  # a StoreError: no hang, no MemoryError
    _one_line_error(_cli(["report", str(store), "--out", str(tmp_path / "rep")]), "report")
    _one_line_error(_cli(["sweep", str(cfg_file), "--out", str(store)]), "sweep")
    assert _snapshot(store) == before
    with pytest.raises(StoreError, match=r"manifest\.json: is a"):
        Store.open(store)


# ---- 4. symbolic links never lead out of the store --------------------------------------------


@pytest.mark.parametrize("own", ["runs", "locks", "sessions"])
def test_a_store_directory_linked_outside_is_refused_and_nothing_outside_changes(
    store: Path, tmp_path: Path, cfg_file: Path, own: str
) -> None:
    """Outside: a copy of the directory, with one run's summary missing (so a resume would
    clear and redo it there) and a file of the user's in it."""
    outside = tmp_path / "outside"
    shutil.move(store / own, outside)
    if own == "runs":
        (outside / RUNS[1] / "summary.json").unlink()
        (outside / RUNS[1] / "precious.txt").write_text("mine")
    else:
        (outside / "precious.txt").write_text("mine")
    (store / own).symlink_to(outside, target_is_directory=True)
    before = _snapshot(outside)
    with pytest.raises(StoreError, match=rf"{own}: is a symbolic link"):
        onlineq.results.load(store)
    _one_line_error(_cli(["report", str(store), "--out", str(tmp_path / "rep")]), "report")
    res = _cli(["sweep", str(cfg_file), "--out", str(store), "--workers", "1", "--no-progress"])
    _one_line_error(res, "sweep")
    assert "symbolic link" in res.err
    assert _snapshot(outside) == before


@pytest.mark.parametrize("name", ["summary.json", "log.parquet", "agent.npz"])
def test_a_run_file_linked_to_an_identical_copy_outside_is_never_followed(
    pristine: Path, store: Path, tmp_path: Path, name: str
) -> None:
    """Following the link would find the right bytes and call the run complete; it is corrupt."""
    outside = tmp_path / "outside"
    outside.mkdir()
    f = store / "runs" / RUNS[2] / name
    shutil.move(f, outside / name)
    f.symlink_to(outside / name)
    before = _snapshot(outside)
    chk = check_run(store, RUNS[2])
    assert chk.state == "corrupt" and "symbolic link" in chk.reason
    rep = run_sweep(_sweep(), store, workers=1, progress=False)
    assert rep.ran == [RUNS[2]]
    assert_same_store(pristine, store)
    assert _snapshot(outside) == before


# ---- 5. validation up to the core's limits ----------------------------------------------------


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("t_trials", 10**30),
        ("epsilon_trials", 10**30),
        ("t_start", 1e308),
        ("t_end", 1e7),
        ("trials", 10**9),
        ("world.placement_tries", 10_000_000),  # x 100 room_tries = 10^9 draws per room
    ],
)
def test_values_beyond_the_core_limits_are_refused_up_front(
    tmp_path: Path, field: str, value: Any, capsys: pytest.CaptureFixture[str]
) -> None:
    from pydantic import ValidationError

    from onlineq.cli import main

    head, _, leaf = field.partition(".")
    cfg: dict[str, Any] = {"trials": 10, "world": {"max_steps": 20}}
    if leaf:
        cfg[head][leaf] = value
    else:
        cfg[head] = value
    name = leaf or head
    with pytest.raises(ValidationError, match=name):
        TrainConfig.model_validate(cfg)
    sweep = tmp_path / "sweep.json"
    sweep.write_text(json.dumps({"base": cfg, "grid": {"lam": [0.0]}}))
    out = tmp_path / "st"
    assert main(["sweep", str(sweep), "--out", str(out), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert name in err and len(err.strip().splitlines()) == 1
    assert not out.exists()  # refused before the store was created


def test_the_core_refuses_the_same_values_naming_the_field() -> None:
    from onlineq import _core

    good = TrainConfig(trials=5, world={"max_steps": 10}).model_dump(mode="json")
    for path, value, field in [
        (("t_trials",), 2**64 - 1, "t_trials"),
        (("epsilon_trials",), 2**64 - 1, "epsilon_trials"),
        (("t_start",), 1e308, "t_start"),
        (("t_end",), 1e7, "t_end"),
        (("trials",), 10**9, "trials"),
        (("world", "max_steps"), 2_000_000, "world.max_steps"),
        (("world", "room_tries"), 2_000_000, "world.room_tries"),
        (("world", "placement_tries"), 20_000_000, "world.placement_tries"),
    ]:
        cfg = json.loads(json.dumps(good))
        *parents, leaf = path
        target = cfg
        for p in parents:
            target = target[p]
        target[leaf] = value
        with pytest.raises(ValueError, match=rf"{field} = "):
            _core.train(json.dumps(cfg))
    cfg = json.loads(json.dumps(good))
    cfg["world"].update(placement_tries=1_000_000, room_tries=100)
    with pytest.raises(ValueError, match=r"world\.room_tries = 100: placement_tries x room_tries"):
        _core.train(json.dumps(cfg))


def test_the_hottest_longest_schedule_allowed_keeps_every_temperature_finite() -> None:
    """At the limits (t_start = 1e6, t_end = 0, t_trials = 10^8) the schedule's arithmetic
    stays finite: the core's logged temperatures are finite, in [0, t_start], and equal to
    `TrainConfig.temperature`."""
    from onlineq.config import MAX_TEMPERATURE, MAX_TRIALS

    cfg = TrainConfig(
        trials=6,
        t_start=MAX_TEMPERATURE,
        t_end=0.0,
        t_trials=MAX_TRIALS,
        world={"max_steps": 5},
    )
    res = onlineq.train(cfg)
    temps = np.asarray(res.temperature)
    assert np.all(np.isfinite(temps)) and np.all((temps >= 0) & (temps <= MAX_TEMPERATURE))
    assert list(temps) == [cfg.temperature(t) for t in range(6)]


# ---- 6. exceptions that escaped -----------------------------------------------------------------


def _deep(n: int = 100_000) -> str:
    return "[" * n + "]" * n


@pytest.mark.parametrize("suffix", [".json", ".toml"])
def test_a_config_nested_too_deep_or_a_directory_or_a_fifo_is_one_line(
    tmp_path: Path, suffix: str, capsys: pytest.CaptureFixture[str]
) -> None:
    from onlineq.cli import main

    deep = tmp_path / f"deep{suffix}"
    deep.write_text(_deep() if suffix == ".json" else "a = " + _deep())
    folder = tmp_path / f"folder{suffix}"
    folder.mkdir()
    fifo = tmp_path / f"fifo{suffix}"
    os.mkfifo(fifo)
    commands = [["sweep", "--out", str(tmp_path / "st"), "--no-progress"], ["train", "--config"]]
    for path in (deep, folder):
        for cmd in commands:
            argv = [*cmd, str(path)]
            assert main(argv) == 2, argv
            err = capsys.readouterr().err
            assert len(err.strip().splitlines()) == 1 and str(path) in err, err
    for cmd in commands:  # a FIFO hung the reader: in a subprocess, with a timeout
        res = _cli([*cmd, str(fifo)], timeout=30)
        _one_line_error(res, cmd[0])
        assert "FIFO" in res.err
    assert not (tmp_path / "st").exists()


def test_a_deep_summary_is_one_corrupt_run_and_a_deep_manifest_one_line(
    pristine: Path, store: Path, tmp_path: Path, cfg_file: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from onlineq.cli import main

    (store / "runs" / RUNS[1] / "summary.json").write_text(_deep())
    df = onlineq.results.load(store).set_index("run_id")
    assert df.loc[RUNS[1], "state"] == "corrupt" and "nested" in df.loc[RUNS[1], "reason"]
    assert (df.state == "complete").sum() == 3
    assert main(["report", str(store), "--out", str(tmp_path / "rep")]) == 0
    assert main(["sweep", str(cfg_file), "--out", str(store), "--no-progress"]) == 0
    assert_same_store(pristine, store)
    capsys.readouterr()
    (store / "manifest.json").write_text(_deep())
    with pytest.raises(NotAStoreError, match="nested more than"):
        onlineq.results.load(store)
    for cmd in (
        ["report", str(store), "--out", str(tmp_path / "rep")],
        ["sweep", str(cfg_file), "--out", str(store)],
    ):
        assert main(cmd) == 2
        err = capsys.readouterr().err
        assert len(err.strip().splitlines()) == 1 and "nested" in err, err


def test_a_store_lock_that_is_a_directory_is_one_line(
    store: Path, cfg_file: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from onlineq.cli import main

    (store / ".lock").unlink()
    (store / ".lock").mkdir()
    assert main(["sweep", str(cfg_file), "--out", str(store), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and ".lock: is a directory" in err, err


def test_a_run_lock_that_is_a_directory_fails_that_run_only(
    pristine: Path, store: Path, cfg_file: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from onlineq.cli import main

    for rid in RUNS[:2]:
        shutil.rmtree(store / "runs" / rid)
    (store / "locks" / f"{RUNS[0]}.lock").unlink()
    (store / "locks" / f"{RUNS[0]}.lock").mkdir()
    assert main(["sweep", str(cfg_file), "--out", str(store), "--no-progress"]) == 1
    out, err = capsys.readouterr()
    assert "Traceback" not in out + err
    assert f"FAILED {RUNS[0]}: " in err and "is a directory, not a lock file" in err
    assert [c.state for c in Store.open(store).scan().values()] == ["missing"] + ["complete"] * 3


def test_a_deep_agent_meta_is_a_value_error(tmp_path: Path) -> None:
    path = tmp_path / "deep.npz"
    np.savez(path, meta=np.array(_deep(5000)), params=np.zeros(3))
    with pytest.raises(ValueError, match=r"agent file.*nested"):
        onlineq.Agent.load(path)


# ---- less severe: a dead worker, a held lock, declared sizes -----------------------------------


class KillOnce:
    """A train function that SIGKILLs its own worker on the first attempt of the runs with
    eta = 0.5 (a marker file per run remembers the attempt), and always if `always`."""

    def __init__(self, marks: Path, always: bool = False) -> None:
        self.marks = str(marks)
        self.always = always

    def __call__(self, cfg: TrainConfig) -> Any:
        mark = Path(self.marks) / f"{cfg.seed}"
        if cfg.eta == 0.5 and cfg.lam == 0.0 and (self.always or not mark.exists()):
            mark.write_text("killed")
            os.kill(os.getpid(), signal.SIGKILL)
        return onlineq.train(cfg)


def test_a_killed_worker_costs_only_the_run_in_flight(pristine: Path, tmp_path: Path) -> None:
    """Before: one SIGKILLed worker (BrokenProcessPool) failed every pending run."""
    marks = tmp_path / "marks"
    marks.mkdir()
    rep = run_sweep(_sweep(), tmp_path / "st", workers=2, progress=False, train_fn=KillOnce(marks))
    assert rep.failed == [] and sorted(rep.ran) == sorted(RUNS)
    assert [p.name for p in marks.iterdir()] != []  # the kill happened
    assert_same_store(pristine, tmp_path / "st")


def test_a_run_that_always_kills_its_worker_fails_alone(tmp_path: Path) -> None:
    from onlineq.experiments.sweeps.backends import WORKER_DIED
    from onlineq.experiments.sweeps.runner import SweepError

    marks = tmp_path / "marks"
    marks.mkdir()
    with pytest.raises(SweepError) as e:
        run_sweep(
            _sweep(),
            tmp_path / "st",
            workers=2,
            progress=False,
            train_fn=KillOnce(marks, always=True),
        )
    assert e.value.report.failed == [(RUNS[0], WORKER_DIED)]
    assert sorted(e.value.report.ran) == sorted(RUNS[1:])


_HOLD = """
import sys, time
from onlineq.experiments.sweeps.store import run_lock
with run_lock(sys.argv[1], sys.argv[2]):
    print("held", flush=True)
    time.sleep(600)
"""


def _hold_lock(store: Path, run_id: str) -> subprocess.Popen[str]:
    proc = subprocess.Popen(
        [sys.executable, "-c", _HOLD, str(store), run_id], stdout=subprocess.PIPE, text=True
    )
    assert proc.stdout is not None and proc.stdout.readline() == "held\n"
    return proc


def test_a_run_lock_held_by_a_live_process_is_waited_for_saying_who_holds_it(
    pristine: Path, store: Path, cfg_file: Path
) -> None:
    shutil.rmtree(store / "runs" / RUNS[2])
    holder = _hold_lock(store, RUNS[2])
    try:
        # with --lock-timeout: that run fails, naming the holder; the others are kept
        res = _cli(
            ["sweep", str(cfg_file), "--out", str(store), "--no-progress", "--lock-timeout", "0.5"]
        )
        assert res.rc == 1, res
        assert f"pid {holder.pid}" in res.err and "gave up after 0.5 s" in res.err
        assert f"FAILED {RUNS[2]}" in res.err and "Traceback" not in res.err
        # without: it waits, saying so, and goes on once the holder is gone
        proc = subprocess.Popen(
            [
                sys.executable,
                "-c",
                SUBPROCESS_PRELUDE + "sys.exit(main(sys.argv[1:]))",
                "sweep",
                str(cfg_file),
                "--out",
                str(store),
                "--workers",
                "1",
                "--no-progress",
            ],
            stderr=subprocess.PIPE,
            stdout=subprocess.DEVNULL,
            text=True,
        )
        assert proc.stderr is not None
        line = proc.stderr.readline()
        assert f"run {RUNS[2]}: waiting for its lock, held by pid {holder.pid}" in line, line
        assert proc.poll() is None
    finally:
        holder.kill()
        holder.wait()
        assert holder.stdout is not None
        holder.stdout.close()
    assert proc.wait(timeout=60) == 0
    proc.stderr.close()
    assert_same_store(pristine, store)


@pytest.mark.parametrize("bad", ["-1", "nan", "inf", "soon"])
def test_a_bad_lock_timeout_is_one_line(
    cfg_file: Path, tmp_path: Path, bad: str, capsys: pytest.CaptureFixture[str]
) -> None:
    from onlineq.cli import main

    argv = ["sweep", str(cfg_file), "--out", str(tmp_path / "st"), "--lock-timeout", bad]
    with pytest.raises(SystemExit) as e:
        main(argv)
    assert e.value.code == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "--lock-timeout" in err, err
    assert not (tmp_path / "st").exists()


def test_a_sweep_too_large_is_refused_before_its_runs_are_built(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    from onlineq.experiments.sweeps.spec import MAX_RUNS

    def never(self: SweepConfig) -> Any:
        raise AssertionError("expanded")

    monkeypatch.setattr(SweepConfig, "expand", never)
    with pytest.raises(ValueError, match=rf"grid: 100000 runs .* at most {MAX_RUNS}"):
        SweepConfig(
            grid={"eta": [1.0 + i for i in range(1000)], "lam": [i / 100 for i in range(100)]}
        )
    with pytest.raises(ValueError, match="cells: 20000 runs"):
        SweepConfig(cells=[{"eta": 1.0}] * 2, seeds=10_000)


def _bomb(path: Path, n: int) -> None:
    """An agent file whose params member declares and holds `n` float64 zeros (deflated)."""
    good = onlineq.Agent(seed=0).save(path.with_name("good.npz"))
    with np.load(good, allow_pickle=False) as z:
        meta = z["meta"]
    header = {"descr": "<f8", "fortran_order": False, "shape": (n,)}
    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_DEFLATED, compresslevel=1) as zf:
        with zf.open("meta.npy", "w") as f:
            np.lib.format.write_array(f, meta)
        with zf.open("params.npy", "w", force_zip64=True) as f:
            np.lib.format.write_array_header_1_0(f, header)
            chunk = bytes(8 << 20)
            for _ in range(n * 8 // len(chunk)):
                f.write(chunk)


def test_a_zip_bomb_agent_is_refused_from_its_declared_sizes(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """64 MiB of zeros deflated to a small file: refused before they are inflated (the whole
    member used to be read, then refused for its length)."""
    path = tmp_path / "bomb.npz"
    _bomb(path, 8 << 20)
    assert path.stat().st_size < (1 << 20)
    inflated = [0]
    real = zipfile.ZipExtFile.read

    def counting(self: zipfile.ZipExtFile, n: int = -1) -> bytes:
        data = real(self, n)
        inflated[0] += len(data)
        return data

    monkeypatch.setattr(zipfile.ZipExtFile, "read", counting)
    with pytest.raises(ValueError, match=r"params\.npy declares"):
        onlineq.Agent.load(path)
    assert inflated[0] < (1 << 20)


_FAKE_SWEEP = """
import subprocess, sys, time
from onlineq.experiments.sweeps.backends import start_reaper
sleep = [sys.executable, "-c", "import time; time.sleep(600)"]
before = subprocess.Popen(sleep)  # not the reaper's business
reaper = start_reaper()
# a daemon like Ray's agents: in its own session, with a child of its own
daemon = subprocess.Popen(
    [sys.executable, "-c", "import subprocess, sys, time; p = subprocess.Popen(sys.argv[1:]); "
     "print(p.pid, flush=True); time.sleep(600)", *sleep],
    stdout=subprocess.PIPE, text=True, start_new_session=True,
)
print(before.pid, reaper.pid, daemon.pid, daemon.stdout.readline().strip(), flush=True)
time.sleep(600)
"""


def _gone(pid: int, within: float) -> bool:
    from onlineq.experiments.sweeps import reaper

    deadline = time.monotonic() + within
    while time.monotonic() < deadline:
        if reaper._stat(pid) is None:
            return True
        time.sleep(0.05)
    return False


def _describe(pids: set[int]) -> str:
    """`pids` with the name, state and parent of each (from /proc), to tell which survived."""
    out = []
    for pid in sorted(pids):
        try:
            stat = Path(f"/proc/{pid}/stat").read_bytes()
        except OSError:
            out.append(f"{pid} (gone)")
            continue
        comm = stat[stat.index(b"(") + 1 : stat.rindex(b")")].decode(errors="replace")
        state, ppid = stat[stat.rindex(b")") + 2 :].split()[:2]
        out.append(f"{pid} {comm} state {state.decode()} parent {int(ppid)}")
    return "; ".join(out)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="the reaper reads /proc")
def test_the_reaper_kills_what_a_killed_sweep_started_and_nothing_else() -> None:
    proc = subprocess.Popen([sys.executable, "-c", _FAKE_SWEEP], stdout=subprocess.PIPE, text=True)
    assert proc.stdout is not None
    before, reaper, daemon, grandchild = map(int, proc.stdout.readline().split())
    proc.stdout.close()
    try:
        time.sleep(0.6)  # a few of the reaper's looks at the tree
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
        assert _gone(daemon, 10) and _gone(grandchild, 10) and _gone(reaper, 10)
        assert not _gone(before, 0.5)  # it existed before the reaper started: left alone
    finally:
        for pid in (before, daemon, grandchild):
            with contextlib.suppress(ProcessLookupError):
                os.kill(pid, signal.SIGKILL)


_RAYLET_SWEEP = """
import subprocess, sys
from onlineq.experiments.sweeps.backends import reaper_tag
sleep = [sys.executable, "-c", "import time; time.sleep(600)"]
sys.stdin.readline()
# a raylet started as the backend starts Ray's daemons: in its own session, with the tag; it
# starts a worker and exits at once, so the worker is orphaned before the reaper can see either
with reaper_tag(True):
    raylet = subprocess.Popen(
        [sys.executable, "-c", "import subprocess, sys; "
         "print(subprocess.Popen(sys.argv[1:]).pid, flush=True)", *sleep],
        stdout=subprocess.PIPE, text=True, start_new_session=True,
    )
print(raylet.pid, raylet.stdout.readline().strip(), flush=True)
raylet.wait()
sys.stdin.readline()
"""


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="the reaper reads /proc")
def test_the_reaper_kills_what_a_raylet_it_never_saw_orphaned() -> None:
    """Seen in CI under load: a raylet started after the reaper's last look dies with the sweep
    and leaves its agents to init, nobody's descendant at the final scan; the tag the backend
    puts in their environment (`backends.reaper_tag`) finds them."""
    from onlineq.experiments.sweeps import reaper

    sweep = subprocess.Popen(
        [sys.executable, "-c", _RAYLET_SWEEP], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
        text=True,
    )  # fmt: skip
    assert sweep.stdin is not None and sweep.stdout is not None
    # a look every second: the raylet lives a few ms, so the reaper sees neither (as a rule)
    run = f"import runpy, sys; runpy.run_path({reaper.__file__!r})['reap'](int(sys.argv[1]), 1)"
    watch = subprocess.Popen(
        [sys.executable, "-I", "-c", run, str(sweep.pid)], stdout=subprocess.PIPE, text=True
    )
    assert watch.stdout is not None and watch.stdout.readline().strip() == "ready"
    sleep = [sys.executable, "-c", "import time; time.sleep(600)"]
    decoys = [  # another sweep's tag, and none: left alone
        subprocess.Popen(sleep, env={**os.environ, reaper.TAG_ENV: f"{os.getpid()}-1"}),
        subprocess.Popen(sleep),
    ]
    raylet = worker = 0
    try:
        sweep.stdin.write("start\n")
        sweep.stdin.flush()
        raylet, worker = map(int, sweep.stdout.readline().split())
        assert _gone(raylet, 10)
        st = reaper._stat(worker)
        assert st is not None and st[0] != raylet  # alive, orphaned
        os.kill(sweep.pid, signal.SIGKILL)
        sweep.wait()
        assert _gone(worker, 10), f"the orphaned worker outlived the sweep: {_describe({worker})}"
        assert watch.wait(10) == 0
        assert not any(_gone(d.pid, 0.5) for d in decoys)
    finally:
        for proc in (sweep, watch, *decoys):
            if proc.poll() is None:
                proc.kill()
            proc.wait()
            for pipe in (proc.stdin, proc.stdout):
                if pipe is not None:
                    pipe.close()
        with contextlib.suppress(ProcessLookupError):
            if worker:
                os.kill(worker, signal.SIGKILL)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="the reaper reads /proc")
def test_a_sigkilled_ray_sweep_leaves_no_ray_process_behind(tmp_path: Path) -> None:
    """Before: ``ray::DashboardAgent`` and ``ray::RuntimeEnvAgent`` outlived it by ~2 min."""
    pytest.importorskip("ray")
    from onlineq.experiments.sweeps import reaper

    cfg = tmp_path / "sweep.json"
    slow = SweepConfig(base=tiny(trials=3000, max_steps=200), grid={"lam": [0.0, 0.5, 1.0]})
    cfg.write_text(json.dumps(slow.canonical()))
    store = tmp_path / "st"
    proc = subprocess.Popen(
        [sys.executable, "-c", SUBPROCESS_PRELUDE + "sys.exit(main(sys.argv[1:]))", "sweep",
         str(cfg), "--out", str(store), "--backend", "ray", "--workers", "1", "--no-progress"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )  # fmt: skip
    try:
        deadline = time.monotonic() + 120
        tree: set[tuple[int, int]] = set()
        while time.monotonic() < deadline and proc.poll() is None:
            table = reaper._table()
            tree = reaper.descendants({(proc.pid, table[proc.pid][1])}, table)
            if list(store.glob("runs/*/log.parquet")) or len(tree) >= 4:
                break
            time.sleep(0.1)
        assert proc.poll() is None, "the sweep ended before it could be killed"
        time.sleep(1.0)
        table = reaper._table()
        tree = reaper.descendants({(proc.pid, table[proc.pid][1])}, table)
        assert len(tree) >= 3, "no Ray processes found under the sweep"
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
        alive = {pid for pid, _ in tree if not _gone(pid, 15)}
        assert not alive, f"Ray processes outlived the killed sweep: {_describe(alive)}"
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
