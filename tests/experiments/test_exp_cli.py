"""The experiments' CLI: help with defaults, sweep / plot / report, bad input refused early."""

from __future__ import annotations

import argparse
import json
import re
from pathlib import Path

import pytest
from exp_helpers import tiny

from onlineq.cli import build_parser, main
from onlineq.experiments.sweeps.spec import SweepConfig

COMMANDS = ("sweep", "plot", "report", "reproduce")


def _subparsers() -> dict[str, argparse.ArgumentParser]:
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return {k: v for k, v in sub.choices.items() if k in COMMANDS}


def test_every_option_states_its_default() -> None:
    subs = _subparsers()
    assert set(subs) == set(COMMANDS)
    for name, p in subs.items():
        text = p.format_help()
        for action in p._actions:
            if action.option_strings and action.dest != "help" and not action.required:
                # ArgumentDefaultsHelpFormatter appends "(default: X)" to every option's help
                entries = re.split(r"\n  (?=-)", text.split("options:")[1])
                line = next(e for e in entries if e.lstrip().startswith(action.option_strings[0]))
                assert "default" in " ".join(line.split()), (name, action.dest)
        assert p.get_default("func") is not None
    help_text = subs["reproduce"].format_help()
    for opt in ("--quick", "--seeds", "--out", "--backend", "--address", "--workers"):
        assert opt in help_text
    assert "(default: local)" in help_text and "(default: 1)" in help_text


def test_sweep_plot_report_on_a_grid(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    cfg = SweepConfig(base=tiny(), grid={"rule": ["mcql", "standard"]})
    path = tmp_path / "sweep.json"
    path.write_text(json.dumps(cfg.canonical()))
    store = tmp_path / "store"
    assert main(["sweep", str(path), "--out", str(store), "--workers", "2", "--no-progress"]) == 0
    assert "2 runs, 0 already complete, 2 run now" in capsys.readouterr().out
    assert main(["sweep", str(path), "--out", str(store), "--no-progress"]) == 0
    assert "2 already complete, 0 run now" in capsys.readouterr().out
    assert main(["report", str(store), "--out", str(tmp_path / "rep")]) == 0
    md = (tmp_path / "rep" / "report.md").read_text()
    assert "| mcql-s0 | ok |" in md and "| standard-s0 | ok |" in md
    assert (tmp_path / "rep" / "report.html").read_text().startswith("<!DOCTYPE html>")
    # plotting a paper experiment from a grid store says what is missing
    assert main(["plot", str(store), "--only", "figure_8"]) == 2
    assert "no run for cell" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("config", "needle"),
    [
        ({"experiments": ["figure_9"]}, "unknown experiment 'figure_9'"),
        ({"base": {"trials": 20}, "grid": {}}, "grid: empty"),
        ({"base": {"trials": -1}, "grid": {"eta": [1.0]}}, "trials"),
        ({"grid": {"etta": [1.0]}}, "grid.etta: unknown field"),
    ],
)
def test_bad_sweeps_fail_before_anything_is_written(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], config: dict, needle: str
) -> None:
    path = tmp_path / "sweep.json"
    path.write_text(json.dumps(config))
    out = tmp_path / "store"
    assert main(["sweep", str(path), "--out", str(out), "--no-progress"]) == 2
    assert needle in capsys.readouterr().err
    assert not out.exists()


def test_unknown_experiment_flag_and_another_sweeps_store(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "store"
    assert main(["sweep", "--experiment", "figure_99", "--out", str(out)]) == 2
    assert "figure_99" in capsys.readouterr().err and not out.exists()
    cfg = tmp_path / "a.json"
    cfg.write_text(json.dumps(SweepConfig(base=tiny(), grid={"lam": [0.0]}).canonical()))
    assert main(["sweep", str(cfg), "--out", str(out), "--no-progress"]) == 0
    capsys.readouterr()
    listing = sorted(p.name for p in out.rglob("*"))
    other = tmp_path / "b.json"
    other.write_text(json.dumps(SweepConfig(base=tiny(), grid={"lam": [1.0]}).canonical()))
    assert main(["sweep", str(other), "--out", str(out), "--no-progress"]) == 2
    assert "different sweep" in capsys.readouterr().err
    assert sorted(p.name for p in out.rglob("*")) == listing
    with pytest.raises(SystemExit):
        build_parser().parse_args(["reproduce", "--workers", "0"])
