"""Writing a run's files atomically: per-trial log (Parquet), summary (JSON), agent (.npz)."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq

__all__ = ["atomic_write_bytes", "log_table", "write_run"]


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Writes `data` to `path` via a temporary file, fsync and rename: never a partial file."""
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    with open(tmp, "wb") as f:
        f.write(data)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def log_table(res: Any) -> pa.Table:
    """The per-trial log of a TrainResult as an Arrow table."""
    return pa.table(
        {
            "payoff": res.payoff,
            "outcome": res.outcome,
            "steps": res.steps,
            "updates": res.updates,
            "temperature": res.temperature,
        }
    )


def write_run(out: Path, res: Any) -> None:
    """Writes agent.npz, log.parquet and summary.json (last) into `out`."""
    out.mkdir(parents=True, exist_ok=True)
    res.agent.save(out / "agent.npz")
    sink = pa.BufferOutputStream()
    pq.write_table(log_table(res), sink)
    atomic_write_bytes(out / "log.parquet", sink.getvalue().to_pybytes())
    summary = {"config": res.config.model_dump(mode="json"), **res.summary()}
    atomic_write_bytes(out / "summary.json", json.dumps(summary, indent=2).encode())
