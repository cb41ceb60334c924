"""Writing one training run's files (for `onlineq train`): the agent (.npz), the per-trial log
(Parquet) and a summary (JSON, written last), each atomically, in the results store's formats."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from .atomic import atomic_write_bytes
from .experiments.store import LOG_COLUMNS, write_log

__all__ = ["write_run"]


def write_run(out: Path, res: Any) -> None:
    """Writes agent.npz, log.parquet and summary.json (last) into `out`."""
    out.mkdir(parents=True, exist_ok=True)
    res.agent.save(out / "agent.npz")
    write_log(out / "log.parquet", {k: getattr(res, k) for k in LOG_COLUMNS})
    summary = {"config": res.config.model_dump(mode="json"), **res.summary()}
    atomic_write_bytes(out / "summary.json", json.dumps(summary, indent=2).encode())
