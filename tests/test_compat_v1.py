"""What users already have keeps working (issue 14): a store of format 1 and `onlineq train`
run directories written before the agent file's run record and the log's ``run_id``/``trial``
(tests/data/compat_v1, written by main at 3da2c51) load, report, and resume.

The training itself is unchanged, so a format 1 run continued today is bit-identical to the
same run trained from scratch today."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pandas as pd
import pytest

import onlineq
from onlineq.cli import main

DATA = Path(__file__).parent / "data" / "compat_v1"


@pytest.fixture
def old(tmp_path: Path) -> Path:
    """A writable copy of the format 1 files."""
    shutil.copytree(DATA, tmp_path / "v1")
    return tmp_path / "v1"


def test_a_format_1_store_loads_with_the_joinable_log_frame(old):
    df = onlineq.results.load(old / "store_v1")
    assert len(df) == 4 and (df["state"] == "complete").all()
    logs = onlineq.results.logs(old / "store_v1")
    assert len(logs) == 4 * 60
    assert list(logs["run_id"].cat.categories) == df["run_id"].tolist()
    assert (
        logs.groupby("run_id", observed=True)["trial"].agg(list).map(list).tolist()
        == [list(range(60))] * 4
    )
    assert set(logs["outcome"].cat.categories) >= {"goal", "crash", "timeout"}
    # joined on run_id with the summaries: every trial row gets its run's config
    joined = logs.merge(df, on="run_id")
    assert len(joined) == len(logs) and set(joined["mode"]) == {"online", "replay"}


def test_a_format_1_store_reports_and_a_rerun_keeps_it_as_it_is(old, capsys):
    store = old / "store_v1"
    before = {p: p.read_bytes() for p in (store / "runs").rglob("*") if p.is_file()}
    # the store's own sweep, in full (the file it was made from leaves the world to the
    # defaults of its day; today's defaults are another world, and the store says so)
    cfg = old / "stored.sweep.json"
    cfg.write_text(json.dumps(json.loads((store / "manifest.json").read_text())["sweep"]))
    assert main(["sweep", str(cfg), "--out", str(store), "--workers", "1", "--no-progress"]) == 0
    assert "4 already complete, 0 run now" in capsys.readouterr().out
    assert json.loads((store / "manifest.json").read_text())["format_version"] == 1
    after = {p: p.read_bytes() for p in (store / "runs").rglob("*") if p.is_file()}
    assert after == before
    assert main(["report", str(store)]) == 0
    assert (store / "report" / "report.md").is_file()


def _log(d: Path) -> pd.DataFrame:
    log = pd.read_parquet(d / "log.parquet")
    return log.drop(columns=[c for c in ("run_id", "trial") if c in log])


def test_a_partial_format_1_train_run_resumes_to_the_run_trained_today(old):
    partial = old / "train_v1_partial"
    assert json.loads((partial / "summary.json").read_text())["completed"] is False
    assert main(["train", "--resume", str(partial), "--quiet"]) == 0
    # the same config (its world in full, as the 0.1 summary records it) trained today
    cfg = old / "run.json"
    cfg.write_text(json.dumps(json.loads((partial / "summary.json").read_text())["config"]))
    assert main(["train", "--config", str(cfg), "--out", str(old / "today"), "--quiet"]) == 0
    pd.testing.assert_frame_equal(_log(partial), _log(old / "today"))
    # and both equal the complete run that version wrote
    old_log = _log(old / "train_v1")
    old_log["outcome"] = pd.Categorical.from_codes(
        old_log["outcome"].astype(int), categories=["running", "goal", "crash", "timeout"]
    )
    pd.testing.assert_frame_equal(_log(partial), old_log, check_categorical=False)
    summary = json.loads((partial / "summary.json").read_text())
    assert summary["completed"] is True and summary["trials"] == 100


def test_a_complete_format_1_train_run_extends_and_its_agent_evaluates(old, capsys):
    run = old / "train_v1"
    assert main(["train", "--resume", str(run), "--trials", "130", "--quiet"]) == 0
    assert len(_log(run)) == 130
    assert onlineq.Agent.load(run / "agent.npz").updates == int(_log(run)["updates"].sum())
    capsys.readouterr()
    assert main(["evaluate", str(DATA / "train_v1" / "agent.npz"), "--rooms", "5"]) == 0
    ev = json.loads(capsys.readouterr().out)
    assert ev["goal"] + ev["crash"] + ev["timeout"] == 5
