"""Helpers of the experiments tests: tiny budgets, store comparisons, the CLI in a subprocess."""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

from onlineq.config import TrainConfig, WorldConfig
from onlineq.experiments.sweeps.store import Store, read_log

SUBPROCESS_PRELUDE = "import sys\nfrom onlineq.cli import main\n"


def tiny(trials: int = 40, max_steps: int = 30, **kw: Any) -> TrainConfig:
    """A tiny training budget: `trials` trials of at most `max_steps` steps."""
    return TrainConfig(
        trials=trials, t_trials=trials // 2, world=WorldConfig(max_steps=max_steps), **kw
    )


def weights(path: Path) -> dict[str, np.ndarray]:
    """The weights in an agent file, via `onlineq.Agent.load`."""
    import onlineq

    return dict(onlineq.Agent.load(path).weights)


VOLATILE = ("wall_time", "attempt", "files", "summary_sha256")
"""Summary fields that legitimately differ between two identical runs (timing, attempt id, the
agent file's checksum: .npz members carry a timestamp, and the summary's own checksum)."""


def store_contents(path: Path) -> dict[str, Any]:
    """Everything deterministic in a store: per run, log arrays + log bytes, weights, summary."""
    st = Store.open(path)
    out: dict[str, Any] = {}
    for spec in st.runs:
        d = st.run_dir(spec.run_id)
        summary = json.loads((d / "summary.json").read_text())
        out[spec.run_id] = {
            "log": read_log(d / "log.parquet"),
            "log_sha": summary["files"]["log.parquet"],
            "weights": weights(d / "agent.npz"),
            "summary": {k: v for k, v in summary.items() if k not in VOLATILE},
        }
    return out


def assert_same_store(a: Path, b: Path) -> None:
    """Two stores hold bit-identical results (logs byte for byte, weights exactly)."""
    ca, cb = store_contents(a), store_contents(b)
    assert list(ca) == list(cb)
    for rid in ca:
        x, y = ca[rid], cb[rid]
        assert x["log_sha"] == y["log_sha"], rid
        for col in x["log"]:
            np.testing.assert_array_equal(x["log"][col], y["log"][col], err_msg=f"{rid} {col}")
            assert x["log"][col].dtype == y["log"][col].dtype
        assert x["weights"].keys() == y["weights"].keys()
        for k in x["weights"]:
            assert np.array_equal(x["weights"][k], y["weights"][k], equal_nan=True), (rid, k)
        assert x["summary"] == y["summary"], rid


def run_cli(args: list[str], **kw: Any) -> Any:
    """Runs ``python -m``-style the experiments CLI in a subprocess (a Popen)."""
    import subprocess

    code = SUBPROCESS_PRELUDE + f"sys.exit(main({args!r}))\n"
    return subprocess.Popen([sys.executable, "-c", code], **kw)
