"""Ctrl-C during training (issue 17, and the train side of issue 14): SIGINT sent to a process
inside `onlineq.train` — or to `onlineq train` — ends the run cleanly with its partial result:
no traceback, no Rust panic text, the trials run so far kept and marked incomplete.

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
