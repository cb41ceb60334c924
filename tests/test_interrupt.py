"""Ctrl-C during training (issues 14 and 17): SIGINT sent to a process inside `onlineq.train`,
to `onlineq train` or to `onlineq reproduce` (its whole process group, as a terminal sends it)
ends the run cleanly: no traceback, no Rust panic text, one line saying what was kept, the work
done so far kept (marked incomplete) and continued by a resume.

Each test starts a child Python that trains a run far too long to finish, waits until the trial
loop is running (the child says so), sends SIGINT and reads what the child reports.
"""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pandas as pd
import pytest

pytestmark = pytest.mark.skipif(sys.platform == "win32", reason="SIGINT to a child is POSIX")

TRIALS = 5_000_000
"""A run of minutes: the child is always interrupted long before its end."""

_CHILD = """
import json, sys, onlineq
cfg = onlineq.TrainConfig(trials={trials}, seed=1)
def cb(batch):
    if batch.start == 0:
        print("running", flush=True)
if {with_callback}:
    res = onlineq.train(cfg, callback=cb, every=1000)
else:
    print("running", flush=True)  # the loop starts right after
    res = onlineq.train(cfg)
print(json.dumps({{
    "trials": res.trials, "completed": res.completed, "stopped_by": res.stopped_by,
    "consistent": res.agent.updates == res.total_updates == int(res.steps.sum())
        and len(res.outcome) == len(res.payoff) == res.trials,
}}), flush=True)
"""

_NO_PANIC = re.compile(r"panic|Traceback|PanicException|KeyboardInterrupt", re.IGNORECASE)


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONUNBUFFERED"] = "1"
    return env


@pytest.mark.parametrize("with_callback", [True, False], ids=["callback", "no-callback"])
def test_sigint_during_train_returns_the_partial_result(with_callback: bool) -> None:
    code = _CHILD.format(trials=TRIALS, with_callback=with_callback)
    cmd = [sys.executable, "-c", code]
    with subprocess.Popen(
        cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=_env()
    ) as child:
        try:
            assert child.stdout is not None
            assert child.stdout.readline().strip() == "running"
            if not with_callback:
                time.sleep(0.5)  # inside the Rust loop by now (no wall time is asserted)
            child.send_signal(signal.SIGINT)
            out, err = child.communicate(timeout=120)
        finally:
            child.kill()
    assert child.returncode == 0, err
    assert not _NO_PANIC.search(err), err
    report = json.loads(out.strip().splitlines()[-1])
    assert report["completed"] is False and report["stopped_by"] == "interrupt"
    assert 0 < report["trials"] < TRIALS and report["consistent"]


def _read_into(stream, buf: list[str]) -> None:
    for chunk in iter(lambda: stream.read(1), ""):
        buf.append(chunk)


def test_sigint_to_onlineq_train_writes_the_partial_run_and_one_line(tmp_path: Path) -> None:
    out = tmp_path / "run"
    err: list[str] = []
    cmd = [sys.executable, "-m", "onlineq", "train", "--trials", str(TRIALS), "--out", str(out)]
    with subprocess.Popen(
        cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=_env()
    ) as child:
        reader = threading.Thread(target=_read_into, args=(child.stderr, err), daemon=True)
        reader.start()
        try:
            deadline = time.monotonic() + 120
            while not re.search(rf"\b[1-9]\d*/{TRIALS}\b", "".join(err)):  # the bar moved
                assert child.poll() is None and time.monotonic() < deadline, "".join(err)
                time.sleep(0.05)
            child.send_signal(signal.SIGINT)
            child.wait(timeout=120)
        finally:
            child.kill()
        reader.join(timeout=10)
        assert child.stdout is not None
        stdout = child.stdout.read()
    text = "".join(err)
    assert child.returncode == 130, text
    assert not _NO_PANIC.search(text), text
    lines = [ln for ln in text.replace("\r", "\n").splitlines() if "interrupted" in ln]
    assert len(lines) == 1 and f"of {TRIALS:,} trials" in lines[0], text
    summary = json.loads((out / "summary.json").read_text())
    assert summary["completed"] is False and summary["stopped_by"] == "interrupt"
    log = pd.read_parquet(out / "log.parquet")
    assert 0 < len(log) == summary["trials"] < TRIALS
    assert summary["total_updates"] == int(log["updates"].sum())
    assert (out / "agent.npz").is_file() and stdout == ""
    # it continues: --resume to a few trials more equals an uninterrupted run of that length
    done = summary["trials"]
    more = [sys.executable, "-m", "onlineq", "train", "--quiet", "--trials", str(done + 40)]
    r = subprocess.run([*more, "--resume", str(out)], capture_output=True, text=True, env=_env())
    assert r.returncode == 0 and not _NO_PANIC.search(r.stderr), r.stderr
    whole = tmp_path / "whole"
    r = subprocess.run([*more, "--out", str(whole)], capture_output=True, text=True, env=_env())
    assert r.returncode == 0, r.stderr
    a, b = (pd.read_parquet(d / "log.parquet").drop(columns="run_id") for d in (out, whole))
    pd.testing.assert_frame_equal(a, b)
    assert json.loads((out / "summary.json").read_text())["completed"] is True


def _locks_free(store: Path) -> list[str]:
    """The lock files of `store` that some process still holds (none after a clean stop)."""
    import fcntl

    held = []
    for path in [store / ".lock", *sorted((store / "locks").glob("*.lock"))]:
        with open(path, "rb") as f:
            try:
                fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                held.append(path.name)
            else:
                fcntl.flock(f, fcntl.LOCK_UN)
    return held


def _group_ends(pgid: int, timeout: float = 60) -> bool:
    """Whether every process of group `pgid` is gone within `timeout` (multiprocessing's helper
    processes exit, and are reaped, shortly after the sweep that started them)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            os.killpg(pgid, 0)
        except ProcessLookupError:
            return True
        time.sleep(0.1)
    return False


@pytest.mark.parametrize(
    "how",
    ["sigint-group", "sigterm-parent"],
    ids=["ctrl-c", "kill"],  # a terminal's Ctrl-C; `kill PID` (a background job ignores SIGINT)
)
def test_sigint_to_onlineq_reproduce_stops_workers_quietly_and_a_rerun_resumes(
    tmp_path: Path, how: str
):
    out = tmp_path / "rep"
    cmd = [sys.executable, "-m", "onlineq", "reproduce", "--quick", "--experiment", "figure_4"]
    cmd += ["--seeds", "3", "--workers", "2", "--no-progress", "--out", str(out)]
    runs = out / "store" / "runs"
    with subprocess.Popen(
        cmd,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=_env(),
        start_new_session=True,  # its own process group: Ctrl-C goes to the sweep and workers
    ) as child:
        try:
            deadline = time.monotonic() + 300
            while not list(runs.glob("*/summary.json")):  # a run is complete
                assert child.poll() is None and time.monotonic() < deadline
                time.sleep(0.05)
            if how == "sigint-group":
                os.killpg(child.pid, signal.SIGINT)
            else:
                os.kill(child.pid, signal.SIGTERM)  # the parent alone
            stdout, stderr = child.communicate(timeout=120)
        finally:
            child.kill()
    assert child.returncode == 130, stderr
    assert not _NO_PANIC.search(stderr), stderr
    lines = [ln for ln in stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, stderr
    m = re.fullmatch(
        r"onlineq reproduce: interrupted; (\d+) of 81 runs complete, re-run to resume", lines[0]
    )
    assert m, stderr
    assert not (out / "report.md").exists() and "wrote" not in stdout
    assert _group_ends(child.pid), "a worker of the sweep is still running"
    store = out / "store"
    assert _locks_free(store) == []
    import onlineq.results

    df = onlineq.results.load(store)
    complete = int((df["state"] == "complete").sum())
    # nothing claimed that is not there; the sweep may not yet have heard of the run whose
    # summary the test saw (under load its result can still be in the pipe): N may be 0
    assert complete >= int(m[1]) and complete >= 1
    r = subprocess.run(cmd, capture_output=True, text=True, env=_env())
    assert r.returncode == 0, r.stderr
    assert (out / "report.md").is_file()
    df = onlineq.results.load(store)
    assert (df["state"] == "complete").all() and len(df) == 81
