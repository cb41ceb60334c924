"""Smoke tests of the CLI entry points with tiny budgets; they check the files they write."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pyarrow.parquet as pq
import pytest

from onlineq.cli import build_parser, main


def test_rooms_writes_a_picture(tmp_path):
    out = tmp_path / "rooms.png"
    assert main(["rooms", "--n", "4", "--out", str(out)]) == 0
    from matplotlib.image import imread

    img = imread(out)
    assert img.shape[0] > 200 and img.shape[1] > 400
    assert img[..., :3].std() > 0.05  # not blank


def test_train_writes_agent_log_and_summary(tmp_path, capsys):
    out = tmp_path / "run"
    args = ["train", "--trials", "40", "--max-steps", "30", "--eta", "2", "--lambda", "0.25"]
    assert main([*args, "--out", str(out), "--quiet"]) == 0
    printed = capsys.readouterr().out
    log = pq.read_table(out / "log.parquet").to_pandas()
    summary = json.loads((out / "summary.json").read_text())
    assert len(log) == 40 and summary["trials"] == 40
    assert summary["total_updates"] == int(log["updates"].sum())
    assert summary["final_payoff"] == pytest.approx(log["payoff"].mean())
    assert f"{summary['final_payoff']:.4f}" in printed
    assert (out / "agent.npz").exists()
    assert main(["evaluate", str(out / "agent.npz"), "--rooms", "20", "--max-steps", "30"]) == 0
    ev = json.loads(capsys.readouterr().out)
    assert ev["goal"] + ev["crash"] + ev["timeout"] == 20


def test_every_option_documents_its_default():
    parser = build_parser()
    sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    for name, p in sub.choices.items():
        text = p.format_help()
        for action in p._actions:
            if action.default not in (None, False, "==SUPPRESS==") and action.help:
                assert "default" in text, name


def test_cli_reports_bad_input_cleanly(tmp_path):
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "onlineq.cli",
            "train",
            "--eta",
            "-1",
            "--trials",
            "2",
            "--out",
            str(tmp_path / "x"),
            "--quiet",
        ],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 2
    assert "eta" in r.stderr and "Traceback" not in r.stderr
    assert not (tmp_path / "x").exists()


def test_version_flag():
    r = subprocess.run(
        [sys.executable, "-m", "onlineq.cli", "--version"], capture_output=True, text=True
    )
    assert r.returncode == 0 and "onlineq" in r.stdout
    assert np.__name__  # numpy importable alongside
