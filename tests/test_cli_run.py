"""`onlineq train`'s run directory (issue 14): ``--resume`` continues a run bit-identically,
``--checkpoint-every`` leaves a resumable run after a kill, a second train is refused without
``--force``, ``metrics.csv`` equals the log, ``--tensorboard`` writes event files; `evaluate
--anatomy`; the shell completion script."""

from __future__ import annotations

import json
import os
import signal
import struct
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import onlineq
from onlineq.cli import build_parser, main

SMALL = ["--max-steps", "40", "--t-trials", "60", "--seed", "5", "--quiet"]
"""A tiny run's options (a few hundred steps per trial at most)."""


def _train(out: Path, *args: str) -> int:
    return main(["train", *SMALL, "--out", str(out), *args])


def _log(out: Path) -> pd.DataFrame:
    """The run's log without its ``run_id`` (which is the directory's name)."""
    return pd.read_parquet(out / "log.parquet").drop(columns="run_id")


def _same_run(a: Path, b: Path) -> None:
    """Two run directories hold the same run: log, agent (weights, update count), metrics.csv
    and every summary field but the wall time."""
    pd.testing.assert_frame_equal(_log(a), _log(b))
    wa, wb = onlineq.Agent.load(a / "agent.npz"), onlineq.Agent.load(b / "agent.npz")
    assert wa.updates == wb.updates
    for k, v in wa.weights.items():
        np.testing.assert_array_equal(v, wb.weights[k])
    assert (a / "metrics.csv").read_text() == (b / "metrics.csv").read_text()
    sa, sb = (json.loads((d / "summary.json").read_text()) for d in (a, b))
    for s in (sa, sb):
        s.pop("wall_time")
    assert sa == sb


def test_resume_continues_a_run_bit_identically(tmp_path):
    whole, part = tmp_path / "whole", tmp_path / "part"
    assert _train(whole, "--trials", "90") == 0
    assert _train(part, "--trials", "35", "--checkpoint-every", "10") == 0
    assert json.loads((part / "summary.json").read_text())["trials"] == 35
    assert main(["train", "--resume", str(part), "--trials", "90", "--quiet"]) == 0
    _same_run(whole, part)
    # a complete run can be extended again, and only --trials may be given
    assert main(["train", "--resume", str(part), "--trials", "120", "--quiet"]) == 0
    assert len(_log(part)) == 120


def _wait_for(path: Path, child: subprocess.Popen, timeout: float = 120) -> None:
    deadline = time.monotonic() + timeout
    while not path.exists():
        assert child.poll() is None and time.monotonic() < deadline, child.stderr
        time.sleep(0.05)


def test_a_killed_run_resumes_from_its_last_checkpoint(tmp_path):
    """SIGKILL (no handler runs) after the first checkpoint: the run directory holds a run of a
    multiple of N trials, and --resume makes it the run an uninterrupted train would write."""
    out = tmp_path / "killed"
    cmd = [sys.executable, "-m", "onlineq", "train", *SMALL, "--trials", "5000000"]
    cmd += ["--checkpoint-every", "200", "--out", str(out)]
    with subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE) as child:
        try:
            _wait_for(out / "summary.json", child)
            child.send_signal(signal.SIGKILL)
            child.wait(timeout=60)
        finally:
            child.kill()
    # the agent's run record says how far the run got (the summary, written last, may lag)
    from onlineq.agent import read_run

    done = read_run(out / "agent.npz")["trials"]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["completed"] is False and summary["trials"] in (done, done - 200)
    assert done > 0 and done % 200 == 0
    target = done + 30
    assert main(["train", "--resume", str(out), "--trials", str(target), "--quiet"]) == 0
    assert _train(tmp_path / "whole", "--trials", str(target)) == 0
    _same_run(tmp_path / "whole", out)


def _listing(d: Path) -> dict[str, bytes]:
    return {str(p.relative_to(d)): p.read_bytes() for p in sorted(d.rglob("*")) if p.is_file()}


def test_a_second_train_into_a_run_is_refused_unless_forced(tmp_path, capsys):
    out = tmp_path / "run"
    assert _train(out, "--trials", "20") == 0
    (out / "notes.txt").write_text("mine")
    before = _listing(out)
    capsys.readouterr()
    assert _train(out, "--trials", "30") == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "holds a run already" in err and "--force" in err
    assert _listing(out) == before
    assert _train(out, "--trials", "30", "--force") == 0
    assert len(_log(out)) == 30 and (out / "notes.txt").read_text() == "mine"


@pytest.mark.parametrize(
    ("setup", "args", "words"),
    [
        (None, ["--resume", "{d}/none"], "not a directory"),
        ("empty", ["--resume", "{d}/run"], "no agent.npz"),
        ("run", ["--resume", "{d}/run", "--eta", "2"], "only --trials may be given (got --eta)"),
        ("run", ["--resume", "{d}/run", "--trials", "5"], "has 20 trials already (got 5)"),
        ("run", ["--resume", "{d}/run"], "is complete (20 trials); give a larger --trials"),
        ("run", ["--resume", "{d}/run", "--out", "{d}/x"], "give neither --out nor --force"),
        ("mixed", ["--resume", "{d}/run"], "are not of the same run"),
    ],
)
def test_a_bad_resume_is_one_line_and_changes_nothing(tmp_path, capsys, setup, args, words):
    run = tmp_path / "run"
    if setup == "empty":
        run.mkdir()
    elif setup in ("run", "mixed"):
        assert _train(run, "--trials", "20") == 0
    if setup == "mixed":  # the agent of another run beside this log
        assert _train(tmp_path / "other", "--trials", "20", "--seed", "6") == 0
        (run / "agent.npz").write_bytes((tmp_path / "other" / "agent.npz").read_bytes())
    before = _listing(tmp_path)
    capsys.readouterr()
    assert main(["train", "--quiet", *(a.format(d=tmp_path) for a in args)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("onlineq train: error: ") and err.count("\n") == 1, err
    assert words in err, err
    assert _listing(tmp_path) == before


def test_metrics_csv_equals_the_log(tmp_path):
    out = tmp_path / "run"
    assert _train(out, "--trials", "50") == 0
    metrics = pd.read_csv(out / "metrics.csv")
    log = _log(out)
    assert list(metrics.columns) == [
        "trial",
        "payoff",
        "outcome",
        "steps",
        "updates",
        "temperature",
    ]
    assert metrics["trial"].tolist() == list(range(50))
    np.testing.assert_array_equal(metrics["payoff"], log["payoff"])  # exact: repr round-trips
    assert metrics["outcome"].tolist() == log["outcome"].astype(str).tolist()
    np.testing.assert_array_equal(metrics["steps"], log["steps"])
    np.testing.assert_array_equal(metrics["temperature"], log["temperature"])
    assert set(metrics["outcome"]) <= {"goal", "crash", "timeout"}


def _scalars(logdir: Path) -> dict[str, list[tuple[int, float]]]:
    """The scalars of the TensorBoard event files under `logdir` (TFRecord framing: length,
    its CRC, the `Event` proto, its CRC), read with tensorboardX's own protos."""
    from tensorboardX.proto import event_pb2

    out: dict[str, list[tuple[int, float]]] = {}
    for path in sorted(logdir.rglob("events.out.tfevents.*")):
        data = path.read_bytes()
        pos = 0
        while pos < len(data):
            (n,) = struct.unpack("<Q", data[pos : pos + 8])
            event = event_pb2.Event.FromString(data[pos + 12 : pos + 12 + n])
            pos += 12 + n + 4
            for v in event.summary.value:
                out.setdefault(v.tag, []).append((event.step, v.simple_value))
    return out


def test_tensorboard_event_files_hold_the_training_curves(tmp_path):
    pytest.importorskip("tensorboardX")
    out = tmp_path / "run"
    assert _train(out, "--trials", "300", "--tensorboard") == 0
    scalars = _scalars(out / "tensorboard")
    assert {"payoff/mean", "outcome/goal", "outcome/crash", "outcome/timeout"} <= set(scalars)
    assert {"steps/mean", "updates/mean", "exploration/temperature"} <= set(scalars)
    payoff = scalars["payoff/mean"]
    steps = [s for s, _ in payoff]
    log = _log(out)
    # the x-axis is environment steps (issue 32): the last point is at the run's every step
    assert steps == sorted(steps) and steps[-1] == int(log["steps"].sum()) and len(steps) > 1
    trials = [int(v) for _, v in scalars["time/trials"]]
    assert trials[-1] == 300
    # each point is its batch's mean, at the steps of the trials so far
    first = trials[0]
    assert steps[0] == int(log["steps"][:first].sum())
    assert payoff[0][1] == pytest.approx(log["payoff"][:first].mean(), rel=1e-6)
    shares = [scalars[f"outcome/{o}"][-1][1] for o in ("goal", "crash", "timeout")]
    assert sum(shares) == pytest.approx(1.0)


def test_tensorboard_without_tensorboardx_is_one_line_before_any_work(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "tensorboardX", None)  # import fails
    out = tmp_path / "run"
    r = main(["train", *SMALL, "--trials", "10", "--out", str(out), "--tensorboard"])
    assert r == 2 and not out.exists()


def test_evaluate_with_anatomy_classifies_the_same_rooms(tmp_path, capsys):
    out = tmp_path / "run"
    assert _train(out, "--trials", "60") == 0
    capsys.readouterr()
    args = ["evaluate", str(out / "agent.npz"), "--rooms", "40", "--max-steps", "40"]
    assert main(args) == 0
    plain = json.loads(capsys.readouterr().out)
    assert main([*args, "--anatomy"]) == 0
    captured = capsys.readouterr()
    ev = json.loads(captured.out)
    counts = ev.pop("anatomy")
    assert ev == plain
    assert [counts[k] for k in ("goal", "crash", "timeout")] == [
        ev["goal"],
        ev["crash"],
        ev["timeout"],
    ]
    kinds = ("head_on", "outside_arc", "between_rays", "loop", "no_loop")
    assert counts["goal"] + sum(counts[k] for k in kinds) == 40
    assert captured.err.startswith("Failure anatomy of 40 rooms (40 steps")
    assert "| time-out in a loop" in captured.err


@pytest.mark.parametrize(
    ("args", "line"),
    [
        (["--rooms", "0"], "--rooms: must be from 1 to 10,000,000 (got 0)"),
        (["--max-steps", "0"], "--max-steps: must be >= 1 (got 0)"),
        (["--temperature", "-1"], "--temperature: must be a finite number >= 0 (got -1)"),
    ],
)
def test_evaluate_checks_its_options_in_cli_terms(tmp_path, capsys, args, line):
    out = tmp_path / "run"
    assert _train(out, "--trials", "5") == 0
    capsys.readouterr()
    with pytest.raises(SystemExit) as e:
        main(["evaluate", str(out / "agent.npz"), *args, "--anatomy"])
    assert e.value.code == 2
    assert capsys.readouterr().err == f"onlineq evaluate: error: {line}\n"


def test_the_bash_completion_script_knows_every_command_and_option(tmp_path):
    r = subprocess.run(
        [sys.executable, "-m", "onlineq", "--print-completion", "bash"],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    script = tmp_path / "onlineq.bash"
    script.write_text(r.stdout)
    assert subprocess.run(["bash", "-n", str(script)]).returncode == 0
    sub = next(a for a in build_parser()._actions if a.__class__.__name__ == "_SubParsersAction")
    for name, p in sub.choices.items():
        assert name in r.stdout
        for action in p._actions:
            for flag in action.option_strings:
                if flag.startswith("--"):
                    assert flag in r.stdout, (name, flag)


def test_completion_for_an_unknown_shell_is_a_usage_error():
    r = subprocess.run(
        [sys.executable, "-m", "onlineq", "--print-completion", "nushell"],
        capture_output=True,
        text=True,
        env={**os.environ, "COLUMNS": "200"},
    )
    assert r.returncode == 2 and "Traceback" not in r.stderr and r.stderr.count("\n") == 1


def test_a_sweep_with_tensorboard_writes_each_runs_curves_and_keeps_runs_clean(tmp_path):
    pytest.importorskip("tensorboardX")
    cfg = tmp_path / "s.json"
    base = {"trials": 150, "t_trials": 60, "world": {"max_steps": 30}}
    cfg.write_text(json.dumps({"base": base, "grid": {"lam": [0.0, 1.0]}}))
    out = tmp_path / "store"
    args = ["sweep", str(cfg), "--out", str(out), "--workers", "1", "--no-progress"]
    assert main([*args, "--tensorboard"]) == 0
    import onlineq.results

    df = onlineq.results.load(out)
    for run_id in df["run_id"]:
        scalars = _scalars(out / "tensorboard" / run_id)
        assert scalars["time/trials"][-1][1] == 150, run_id
        assert "_hparams_/session_start_info" in scalars and "config/text_summary" in scalars
        log = pd.read_parquet(out / "runs" / run_id / "log.parquet")
        assert scalars["payoff/mean"][-1][0] == int(log["steps"].sum()), run_id  # env steps
        # the live stream is gone once the run is committed: its log holds the same rows
        assert sorted(p.name for p in (out / "runs" / run_id).iterdir()) == [
            "agent.npz",
            "log.parquet",
            "summary.json",
        ]
    assert (df["state"] == "complete").all()


def test_onlineq_results_is_there_after_import_onlineq():
    code = "import onlineq, sys; print(onlineq.results.load.__module__, 'gymnasium' in sys.modules)"
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.stdout.split() == ["onlineq.results", "True"], r.stderr
    code = "import onlineq, gymnasium as gym; print(gym.make('onlineq/RobotNav-v0').spec.id)"
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.stdout.strip() == "onlineq/RobotNav-v0", r.stderr
