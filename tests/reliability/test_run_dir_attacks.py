"""Issue 33: the sixteen faults an outside attack found in the run directory, the agent file and
the command line, one test (or a few) per fault; each failed before the fix.

A finished 300-trial `onlineq train` run (`pristine`) is copied for each test that damages one.
Commands run in this process (`rundir_fuzz.run_cli`, under an alarm: a hang fails, it does not
block) unless a signal, a kill or a crash of the old code needs a child process.
"""

from __future__ import annotations

import io
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import weakref
import zipfile
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from exp_helpers import tiny
from rundir_fuzz import read_members, run_cli, snapshot, write_members

import onlineq
from onlineq.experiments.sweeps.runner import run_sweep
from onlineq.experiments.sweeps.spec import SweepConfig

pytestmark = pytest.mark.skipif(sys.platform == "win32", reason="links, FIFOs, signals: POSIX")

TIMEOUT = 60


def _one_line(res: dict[str, Any], command: str, *needles: str) -> str:
    """The one error line of a refused command (exit 2), checked to name each of `needles`."""
    assert not res["problem"], res["problem"]
    assert res["rc"] == 2, res
    lines = res["err"].strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"onlineq {command}: error: "), res["err"]
    for needle in needles:
        assert needle in lines[0], (needle, lines[0])
    return lines[0]


@pytest.fixture(scope="module")
def pristine(tmp_path_factory: pytest.TempPathFactory) -> Path:
    run = tmp_path_factory.mktemp("pristine") / "run"
    args = ["train", "--trials", "300", "--seed", "7", "--out", str(run), "--quiet"]
    assert run_cli(args, TIMEOUT)["rc"] == 0
    return run


@pytest.fixture
def run(pristine: Path, tmp_path: Path) -> Path:
    path = tmp_path / "r" / "run"
    shutil.copytree(pristine, path)
    return path


def _resume(run: Path, trials: int = 340, *extra: str) -> dict[str, Any]:
    return run_cli(["train", "--resume", str(run), "--trials", str(trials), "--quiet", *extra], 30)


def _child(args: list[str], **kw: Any) -> subprocess.Popen[str]:
    code = f"import sys\nfrom onlineq.cli import main\nsys.exit(main({args!r}))\n"
    env = {**os.environ, "PYTHONUNBUFFERED": "1", **kw.pop("env", {})}
    return subprocess.Popen(
        [sys.executable, "-c", code],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
        start_new_session=True,
        **kw,
    )


def _kill(p: subprocess.Popen[str]) -> None:
    if p.poll() is None:
        os.killpg(p.pid, signal.SIGKILL)
    p.communicate(timeout=10)  # reaps it and closes its pipes


# ---- 1. train --resume writes through links in the run directory ------------------------------


@pytest.mark.parametrize("kind", ["symlink", "hard link", "fifo"])
def test_1_resume_never_writes_through_a_link_or_waits_on_a_fifo_as_metrics_csv(
    run: Path, tmp_path: Path, kind: str
) -> None:
    victim = tmp_path / "victim.txt"
    victim.write_text("V\n")
    metrics = run / "metrics.csv"
    metrics.unlink()
    if kind == "symlink":
        metrics.symlink_to(victim)
    elif kind == "hard link":
        os.link(victim, metrics)
    else:
        os.mkfifo(metrics)
    before = snapshot(run.parent)
    line = _one_line(_resume(run), "train", "metrics.csv")
    assert {"symlink": "symbolic link", "hard link": "hard links", "fifo": "FIFO"}[kind] in line
    assert victim.read_text() == "V\n"
    assert snapshot(run.parent) == before  # nothing written, not even the log


def test_1_resume_with_tensorboard_never_sends_event_files_through_a_link(
    run: Path, tmp_path: Path
) -> None:
    tb = tmp_path / "tb"
    tb.mkdir()
    (run / "tensorboard").symlink_to(tb)
    _one_line(_resume(run, 340, "--tensorboard"), "train", "tensorboard", "symbolic link")
    assert list(tb.iterdir()) == []


def test_1_a_link_planted_in_a_new_run_directory_is_refused_too(tmp_path: Path) -> None:
    """A run directory holding only a link named like a run file: refused before a trial."""
    out = tmp_path / "new"
    out.mkdir()
    (out / "tensorboard").symlink_to(tmp_path)
    args = ["train", "--trials", "5", "--out", str(out), "--quiet", "--tensorboard"]
    _one_line(run_cli(args, TIMEOUT), "train", "tensorboard")
    assert sorted(p.name for p in out.iterdir()) == ["tensorboard"]


# ---- 2. evaluate ignores Ctrl-C and SIGTERM until its work is done ----------------------------


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT], ids=["SIGTERM", "SIGINT"])
def test_2_evaluate_stops_at_once_on_a_signal(pristine: Path, sig: int) -> None:
    """5,000,000 rooms take minutes; the signal ends the command at once (the bound of 5 s is
    loose: the old code took 12-14 s for 600,000 rooms), exit 130, one line."""
    p = _child(["evaluate", str(pristine / "agent.npz"), "--rooms", "5000000"])
    try:
        time.sleep(5.0)  # imports done (about 2 s), well inside the rooms' loop
        assert p.poll() is None
        t0 = time.monotonic()
        os.killpg(p.pid, sig)
        out, err = p.communicate(timeout=15)
        took = time.monotonic() - t0
    finally:
        _kill(p)
    assert p.returncode == 130, (p.returncode, err)
    assert took < 5.0, took
    assert err.strip().splitlines() == ["onlineq evaluate: interrupted; re-run to resume"], err
    assert out == ""


def test_2_watch_stops_at_once_on_sigterm_while_saving(pristine: Path, tmp_path: Path) -> None:
    save = tmp_path / "w" / "run.gif"
    args = ["watch", str(pristine / "agent.npz"), "--rooms", "50", "--save", str(save)]
    p = _child([*args, "--max-steps", "500"], cwd=tmp_path)
    try:
        time.sleep(5.0)  # imports done, the animation being saved
        os.killpg(p.pid, signal.SIGTERM)
        _, err = p.communicate(timeout=15)
    finally:
        _kill(p)
    assert p.returncode == 130, err
    assert err.strip().splitlines()[-1] == "onlineq watch: interrupted; re-run to resume"
    assert "Traceback" not in err
    assert not save.exists() and not (save.parent.exists() and any(save.parent.iterdir()))


# ---- 3. Ctrl-C during reproduce's report can be swallowed --------------------------------------


@pytest.fixture(scope="module")
def store(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("store") / "store"
    cfg = SweepConfig(base=tiny(trials=20), grid={"lam": [0.0, 1.0]})
    run_sweep(cfg, path, workers=1, progress=False)
    return path


@pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning")
def test_3_a_ctrl_c_swallowed_by_a_weakref_callback_still_stops_the_report(
    store: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The signal arrives while a weakref callback runs (Python prints "Exception ignored" and
    goes on, as it did in matplotlib's WeakKeyDictionary): the report is not written and the
    command exits 130 with its line, not 0."""
    import onlineq.report

    real = onlineq.report._grid_runs

    class Thing:
        pass

    def callback(_: Any) -> None:  # a signal handled here raises here, and is swallowed
        os.kill(os.getpid(), signal.SIGINT)
        for _ in range(10**6):
            pass

    def grid_runs(st: Any) -> str:
        thing = Thing()
        ref = weakref.ref(thing, callback)
        del thing  # the callback runs now
        assert ref() is None
        return str(real(st))

    swallowed: list[type] = []
    monkeypatch.setattr(sys, "unraisablehook", lambda u: swallowed.append(u.exc_type))
    monkeypatch.setattr(onlineq.report, "_grid_runs", grid_runs)
    res = run_cli(["report", str(store), "--out", str(tmp_path / "rep")], TIMEOUT)
    assert swallowed == [KeyboardInterrupt]  # Python's "Exception ignored in: <callback>"
    assert res["rc"] == 130, res
    assert res["err"].strip().splitlines()[-1] == "onlineq report: interrupted; re-run to resume"
    assert not (tmp_path / "rep" / "report.md").exists()


def test_3_a_signal_after_the_work_is_never_exit_minus_2(tmp_path: Path) -> None:
    """Run as the program (`main()` without argv), a SIGINT arriving after the command returned
    (while Python exits) is recorded, not raised: no death by SIGINT without a line."""
    code = (
        "import os, signal, sys, atexit\n"
        "from onlineq.cli import main\n"
        "atexit.register(lambda: (os.kill(os.getpid(), signal.SIGINT), sum(range(10**6))))\n"
        f"sys.argv = ['onlineq', 'rooms', '--n', '1', '--out', {str(tmp_path / 'r.png')!r}]\n"
        "sys.exit(main())\n"
    )
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert p.returncode == 0, (p.returncode, p.stderr)
    assert "KeyboardInterrupt" not in p.stderr


# ---- 4. tampered agent files give tracebacks ---------------------------------------------------


def _tamper(src: Path, dst: Path, edit: str) -> None:
    meta, params = read_members(src)
    text = json.dumps(meta)
    if edit.startswith("updates="):
        text = text.replace(f'"updates": {meta["updates"]}', f'"updates": {edit[8:]}')
    elif edit == "paren":
        params = params.replace(b"'shape': (", b"'shape': ((", 1)
    else:
        raise AssertionError(edit)
    write_members(dst, text, params)


EDITS = ["updates=-1", f"updates={2**70}", "updates=Infinity", "paren"]


@pytest.mark.parametrize("edit", EDITS)
def test_4_a_tampered_agent_file_is_one_value_error_line(
    run: Path, tmp_path: Path, edit: str
) -> None:
    bad = tmp_path / "bad.npz"
    _tamper(run / "agent.npz", bad, edit)
    with pytest.raises(ValueError, match="not a readable onlineq agent file") as e:
        onlineq.Agent.load(bad)
    assert "\n" not in str(e.value)
    field = "params" if edit == "paren" else "updates"
    _one_line(run_cli(["evaluate", str(bad), "--rooms", "3"], TIMEOUT), "evaluate", field)
    args = ["watch", str(bad), "--save", str(tmp_path / "x.gif")]
    _one_line(run_cli(args, TIMEOUT), "watch", field)
    _tamper(run / "agent.npz", run / "agent.npz", edit)
    _one_line(_resume(run), "train", field)


# ---- 5 and 15. integers of the command line and the API: bounded, one line ---------------------


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["evaluate", "{A}", "--rooms", "100000000000000000000"], "--rooms: must be from 1 to"),
        (["evaluate", "{A}", "--rooms", str(10**12)], "--rooms: must be from 1 to 10,000,000"),
        (["evaluate", "{A}", "--seed", "-1"], "--seed: must be from 0 to 2**64 - 1"),
        (["watch", "{A}", "--first", "100000000000000000000"], "--first: must be from 0"),
        (["rooms", "--seed=-1"], "--seed: must be from 0 to 2**64 - 1 (got -1)"),
        (["rooms", "--seed=18446744073709551616"], "--seed: must be from 0 to 2**64 - 1"),
        (["watch", "{A}", "--dpi", "100000"], "--dpi: must be from 10 to 300"),
        (["watch", "{A}", "--fps", str(10**30)], "--fps: must be from 1 to 1,000"),
        (["train", "--checkpoint-every", str(10**30)], "--checkpoint-every: must be from 1"),
        (["sweep", "--experiment", "figure_4", "--quick", "--workers", "100000"], "--workers:"),
    ],
)
def test_5_15_an_integer_option_out_of_range_is_one_line_before_any_work(
    pristine: Path, tmp_path: Path, args: list[str], needle: str
) -> None:
    """In a child: the old code crashed in C++ (``--dpi 100000``: std::bad_alloc)."""
    argv = [a.replace("{A}", str(pristine / "agent.npz")) for a in args]
    argv += ["--out", str(tmp_path / "o")] if argv[0] in ("rooms", "sweep", "train") else []
    argv += ["--save", str(tmp_path / "x.gif")] if argv[0] == "watch" else []
    p = _child(argv, cwd=tmp_path)
    try:
        out, err = p.communicate(timeout=120)
    finally:
        _kill(p)  # the old code ran evaluate --rooms 10**12 for ever
    assert p.returncode == 2, (p.returncode, err[-500:])
    lines = err.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0], err[-500:]
    assert out == "" and sorted(p.name for p in tmp_path.iterdir()) == []


def test_15_workers_above_the_cores_need_force_workers(tmp_path: Path) -> None:
    n = (os.cpu_count() or 1) + 1
    args = ["sweep", "--experiment", "figure_4", "--quick", "--workers", str(n)]
    res = run_cli([*args, "--out", str(tmp_path / "st")], TIMEOUT)
    _one_line(res, "sweep", f"--workers: must be from 1 to {n - 1}", "--force-workers")
    assert not (tmp_path / "st").exists()


def test_5_train_every_out_of_range_is_a_value_error() -> None:
    cfg = onlineq.TrainConfig(trials=5)
    for every in (10**30, 0, True):
        with pytest.raises(ValueError, match=r"every = .*must be an integer from 1 to"):
            onlineq.train(cfg, callback=lambda b: None, every=every)
    with pytest.raises(ValueError, match=r"rooms = .*must be an integer from 1 to 10,000,000"):
        onlineq.evaluate(onlineq.Agent(seed=0), rooms=10**12)
    with pytest.raises(ValueError, match=r"index = .*must be an integer in"):
        onlineq.trajectory(onlineq.Agent(seed=0), index=10**20)


# ---- 6. temporary files left after SIGKILL -----------------------------------------------------

_KILLED_WRITE = """
import os, signal, sys
from pathlib import Path
from onlineq.atomic import atomic_write
def die(tmp):
    tmp.write_bytes(b"half")
    os.kill(os.getpid(), signal.SIGKILL)
atomic_write(Path(sys.argv[1]), die, suffix=sys.argv[2])
"""


def _killed_write(path: Path, suffix: str) -> str:
    """Writes `path` atomically in a child SIGKILLed mid-write; returns the temporary file."""
    before = set(os.listdir(path.parent))
    p = subprocess.run([sys.executable, "-c", _KILLED_WRITE, str(path), suffix], timeout=60)
    assert p.returncode == -signal.SIGKILL
    (left,) = set(os.listdir(path.parent)) - before
    return left


def test_6_a_report_killed_while_writing_a_figure_leaves_nothing_after_the_next_report(
    store: Path, tmp_path: Path
) -> None:
    out = tmp_path / "rep"
    out.mkdir()
    left = _killed_write(out / "figure_4.png", ".png")
    assert left.startswith(".figure_4.png.")
    assert run_cli(["report", str(store), "--out", str(out)], TIMEOUT)["rc"] == 0
    assert not [p.name for p in out.iterdir() if p.name.startswith(".")]


def test_6_a_checkpoint_killed_while_writing_leaves_nothing_after_the_resume(run: Path) -> None:
    _killed_write(run / "log.parquet", ".tmp")
    assert _resume(run)["rc"] == 0
    assert sorted(p.name for p in run.iterdir()) == [
        "agent.npz",
        "config.toml",
        "log.parquet",
        "metrics.csv",
        "summary.json",
    ]


def test_6_a_sigkilled_sweep_leaves_no_multiprocessing_directory_after_the_next(
    tmp_path: Path, request: pytest.FixtureRequest
) -> None:
    """The sweep's pool makes its ``pymp-*`` directory (with the fork server's socket) under
    ``<tmp>/onlineq-<pid>``; the next sweep removes a killed one's."""
    system = Path(tempfile.mkdtemp(prefix="oq-", dir="/tmp"))  # short: a socket's path
    request.addfinalizer(lambda: shutil.rmtree(system, ignore_errors=True))
    cfg = tmp_path / "sweep.json"
    sweep = SweepConfig(base=tiny(trials=100_000, max_steps=200), grid={"lam": [0.0, 1.0]})
    cfg.write_text(json.dumps(sweep.canonical()))
    args = ["sweep", str(cfg), "--out", str(tmp_path / "st"), "--no-progress", "--workers", "2"]
    p = _child(args, env={"TMPDIR": str(system)})
    try:
        deadline = time.monotonic() + 60
        while not list(system.rglob("pymp-*")) and time.monotonic() < deadline:
            assert p.poll() is None, p.communicate()
            time.sleep(0.1)
        assert list(system.rglob("pymp-*")), "the sweep's pool never started"
    finally:
        _kill(p)
    assert list(system.rglob("pymp-*"))  # the kill left it
    small = tmp_path / "small.json"
    small.write_text(json.dumps(SweepConfig(base=tiny(trials=5), grid={"lam": [0.5]}).canonical()))
    args2 = ["sweep", str(small), "--out", str(tmp_path / "st2"), "--no-progress"]
    q = _child([*args2, "--workers", "2"], env={"TMPDIR": str(system)})
    try:
        _, err = q.communicate(timeout=120)
    finally:
        _kill(q)
    assert q.returncode == 0, err
    assert list(system.rglob("pymp-*")) == []


# ---- 7. configs are coerced although the docs say strict ---------------------------------------


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("seeds", "2"),
        ("seeds", True),
        ("seeds", 2.0),
        ("seeds", "  3 "),
        ("quick", 1.0),
        ("experiment_seeds", {"figure_4": "2"}),
    ],
)
def test_7_a_sweep_config_is_strict(tmp_path: Path, field: str, value: Any) -> None:
    cfg = {"experiments": ["figure_4"], "quick": True, field: value}
    path = tmp_path / "c.json"
    path.write_text(json.dumps(cfg))
    res = run_cli(["sweep", str(path), "--out", str(tmp_path / "st"), "--no-progress"], TIMEOUT)
    _one_line(res, "sweep", f"c.json: {field}", "must be")  # "must be an integer (got '2')"
    assert not (tmp_path / "st").exists()


# ---- 8. a sweep name with a newline injects Markdown -------------------------------------------


def test_8_a_sweep_name_of_more_than_one_line_of_safe_characters_is_refused(
    tmp_path: Path,
) -> None:
    for name in ["x\n# INJECTED HEADING\n<script>alert(1)</script>", "x`y", "<b>", " lead"]:
        with pytest.raises(ValueError, match="not allowed: a sweep name is one line"):
            SweepConfig(name=name, base=tiny(trials=5), grid={"lam": [0.5]})
    path = tmp_path / "c.json"
    path.write_text(json.dumps({"name": "x\n# INJECTED", "grid": {"lam": [0.5]}}))
    res = run_cli(["sweep", str(path), "--out", str(tmp_path / "st"), "--no-progress"], TIMEOUT)
    _one_line(res, "sweep", "name:", "'\\n' not allowed")
    SweepConfig(name="paper-quick v0.1 (eta=2, lam/2)", base=tiny(trials=5), grid={"lam": [0.5]})


# 9. an edited manifest with "runs": []: test_store_attacks.py,
#    test_an_edited_manifest_is_refused_by_load_report_and_sweep_alike[no runs]


# ---- 10. reproduce --group nope ----------------------------------------------------------------


def test_10_an_unknown_group_is_exit_2_before_any_run(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import onlineq.reproduce

    def never(*a: Any, **k: Any) -> Any:
        raise AssertionError("a sweep ran")

    monkeypatch.setattr(onlineq.reproduce, "run_sweep", never)
    res = run_cli(["reproduce", "--quick", "--group", "nope", "--out", str(tmp_path / "q")], 30)
    _one_line(res, "reproduce", "--group: unknown group 'nope'", "paper")
    assert not (tmp_path / "q").exists()


# ---- 11. invalid UTF-8 in --out ----------------------------------------------------------------


@pytest.mark.parametrize("command", ["train", "sweep", "rooms"])
def test_11_a_path_that_is_not_utf8_is_refused_before_anything_is_created(
    tmp_path: Path, command: str
) -> None:
    bad = os.fsdecode(os.fsencode(str(tmp_path)) + b"/bad\xff\xfe")
    args = {
        "train": ["train", "--trials", "5", "--quiet", "--out", bad],
        "sweep": ["sweep", "--experiment", "figure_4", "--quick", "--out", bad],
        "rooms": ["rooms", "--n", "1", "--out", bad + "/r.png"],
    }[command]
    _one_line(run_cli(args, TIMEOUT), command, "--out", "not valid UTF-8")
    assert os.listdir(tmp_path) == []


# ---- 12. env.step(True) is accepted ------------------------------------------------------------


def test_12_the_env_refuses_a_bool_action_and_names_0_to_5() -> None:
    import gymnasium as gym

    import onlineq.env  # noqa: F401 - registers the env

    env = gym.make("onlineq/RobotNav-v0").unwrapped
    env.reset(seed=0)
    before = env._core.pose
    for bad in (True, False, np.bool_(True), 6, -1, 2.5):
        with pytest.raises(ValueError, match=r"must be an integer in 0\.\.5"):
            env.step(bad)
    assert env._core.pose == before  # the robot never moved


# ---- 13. --tensorboard writes nothing when STORE/tensorboard is a link -------------------------


def test_13_a_store_whose_tensorboard_is_a_link_is_refused(tmp_path: Path) -> None:
    cfg = tmp_path / "sweep.json"
    cfg.write_text(json.dumps(SweepConfig(base=tiny(trials=5), grid={"lam": [0.5]}).canonical()))
    st = tmp_path / "st"
    args = ["sweep", str(cfg), "--out", str(st), "--no-progress", "--workers", "1"]
    assert run_cli(args, TIMEOUT)["rc"] == 0
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (st / "tensorboard").symlink_to(elsewhere)
    shutil.rmtree(st / "runs")
    res = run_cli([*args, "--tensorboard"], TIMEOUT)
    _one_line(res, "sweep", "tensorboard", "symbolic link")
    assert list(elsewhere.iterdir()) == [] and not (st / "runs").exists()


# ---- 14. errors not in the promised form -------------------------------------------------------


def _no_space(monkeypatch: pytest.MonkeyPatch, pyarrow_style: bool) -> None:
    """Every Parquet write fails as on a full disk (pyarrow's message, or an OSError 28)."""
    import errno

    import pyarrow.parquet as pq

    def full(table: Any, where: Any, **kw: Any) -> None:
        Path(where).write_bytes(b"PAR1 partial")
        if pyarrow_style:
            raise OSError("Error writing bytes to file. Detail: [errno 28] No space left on device")
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(pq, "write_table", full)


@pytest.mark.parametrize("pyarrow_style", [True, False], ids=["pyarrow", "oserror"])
def test_14_a_full_disk_is_one_line_naming_the_file_and_leaves_nothing(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, pyarrow_style: bool
) -> None:
    _no_space(monkeypatch, pyarrow_style)
    out = tmp_path / "new" / "deep" / "run"
    res = run_cli(["train", "--trials", "5", "--quiet", "--out", str(out)], TIMEOUT)
    _one_line(res, "train", f"{out}/log.parquet: cannot write (No space left on device)")
    assert os.listdir(tmp_path) == []  # no directory, no partial or temporary file


def test_14_a_full_disk_during_a_sweep_leaves_no_empty_store(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import errno

    def full(src: Any, dst: Any) -> None:  # every atomic write fails as on a full disk
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    cfg = tmp_path / "sweep.json"
    cfg.write_text(json.dumps(SweepConfig(base=tiny(trials=5), grid={"lam": [0.5]}).canonical()))
    st = tmp_path / "a" / "st"
    monkeypatch.setattr(os, "replace", full)
    res = run_cli(["sweep", str(cfg), "--out", str(st), "--no-progress"], TIMEOUT)
    monkeypatch.undo()
    _one_line(res, "sweep", "manifest.json: cannot write (No space left on device)")
    assert sorted(os.listdir(tmp_path)) == ["sweep.json"]


@pytest.mark.parametrize("suffix", [".json", ".toml"])
def test_14_an_integer_of_more_than_4300_digits_in_a_config_names_the_file(
    tmp_path: Path, suffix: str
) -> None:
    path = tmp_path / f"c{suffix}"
    digits = "1" * 5000
    path.write_text(f'{{"trials": {digits}}}' if suffix == ".json" else f"trials = {digits}\n")
    line = _one_line(run_cli(["train", "--config", str(path), "--quiet"], TIMEOUT), "train")
    assert str(path) in line and "more than 4,300 digits" in line
    assert "set_int_max_str_digits" not in line


def test_14_a_run_record_with_a_text_trials_is_one_line(run: Path) -> None:
    meta, params = read_members(run / "agent.npz")
    meta["run"]["trials"] = "x"
    write_members(run / "agent.npz", json.dumps(meta), params)
    _one_line(_resume(run), "train", "agent.npz", "trials", "valid integer")


def test_14_watch_save_into_proc_is_refused_before_playing(pristine: Path) -> None:
    res = run_cli(["watch", str(pristine / "agent.npz"), "--save", "/proc/x.gif"], TIMEOUT)
    _one_line(res, "watch", "--save /proc/x.gif", "cannot write in /proc")


# ---- 16. a hand-edited agent's run record changes the seed silently ----------------------------


@pytest.mark.parametrize("checksum", ["kept", "removed"])
def test_16_a_hand_edited_seed_in_the_run_record_is_refused(run: Path, checksum: str) -> None:
    """With the record's checksum (written since issue 33) the edit is caught by it; without
    (an older record, or a careful editor), by summary.json's config."""
    meta, params = read_members(run / "agent.npz")
    meta["run"]["config"]["seed"] = 999
    if checksum == "removed":
        meta["run"].pop("config_sha256", None)
    write_members(run / "agent.npz", json.dumps(meta), params)
    before = snapshot(run)
    res = _resume(run)
    if checksum == "kept":
        _one_line(res, "train", "agent.npz", "edited", "checksum")
    else:
        _one_line(res, "train", "config.seed: agent.npz 999, summary.json 7")
    assert snapshot(run) == before


def test_16_an_unedited_run_resumes_to_the_uninterrupted_run(run: Path, tmp_path: Path) -> None:
    assert _resume(run)["rc"] == 0
    ref = tmp_path / "ref"
    args = ["train", "--trials", "340", "--seed", "7", "--out", str(ref), "--quiet"]
    assert run_cli(args, TIMEOUT)["rc"] == 0
    a, b = onlineq.Agent.load(run / "agent.npz"), onlineq.Agent.load(ref / "agent.npz")
    assert a.updates == b.updates and np.array_equal(a._core.params(), b._core.params())


def test_the_agent_files_members_are_checked_before_use(tmp_path: Path, run: Path) -> None:
    """An agent file with a third member (a pickle) is refused without reading it."""
    meta, params = read_members(run / "agent.npz")
    path = tmp_path / "a.npz"
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("meta.npy", _npy(json.dumps(meta)))
        z.writestr("params.npy", params)
        z.writestr("evil.pkl", b"\x80\x04K\x01.")
    with pytest.raises(ValueError, match="members"):
        onlineq.Agent.load(path)


def _npy(text: str) -> bytes:
    b = io.BytesIO()
    np.save(b, np.array(text))
    return b.getvalue()


def test_16_a_changed_value_in_the_log_is_refused_not_continued(run: Path) -> None:
    """Found by the run directory fuzzer: a flipped bit in a payoff of log.parquet was resumed
    into a run whose log is not the run's. The agent's record holds a checksum of the rows it
    was trained on."""
    from onlineq.experiments.sweeps.store import read_log, write_log

    log = {k: v.copy() for k, v in read_log(run / "log.parquet").items()}
    log["payoff"][17] = np.nextafter(log["payoff"][17], 2.0)
    write_log(run / "log.parquet", log, run_id="run")
    before = snapshot(run)
    _one_line(_resume(run), "train", "log.parquet does not hold the trials agent.npz")
    assert snapshot(run) == before


def test_4_an_agent_file_format_of_another_type_is_refused(run: Path, tmp_path: Path) -> None:
    """Found by the fuzzer: ``"format": 2.0`` was read as format 2."""
    meta, params = read_members(run / "agent.npz")
    for bad in (2.0, "2", True):
        meta["format"] = bad
        write_members(tmp_path / "a.npz", json.dumps(meta), params)
        with pytest.raises(ValueError, match="agent file format"):
            onlineq.Agent.load(tmp_path / "a.npz")
