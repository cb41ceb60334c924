"""The directory of one `onlineq train` run: what is written there (`write_run`) and how a run is
read back to be continued (`read_run`, for ``--resume``).

Files: ``log.parquet`` (the per-trial log, in the store's layout), ``agent.npz`` (the agent, with
the run's record: trials done, config, wall time), ``summary.json`` (the run's `RunSummary`, its
``config``, ``completed`` and ``stopped_by``), ``metrics.csv`` (the live metrics stream,
`onlineq.metrics`) and, with ``--tensorboard``, ``tensorboard/``.

Each file is written atomically, the log first, then the agent, then the summary. So a run
killed at any moment (between two checkpoints, or while one is written) leaves an agent file
and a log that holds at least the agent's trials: `read_run` takes the log's first
``trials`` rows, the ones the agent was trained on (the log is a prefix of the run's log,
whatever was written after), and checks that they add up to the agent's update count.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import TYPE_CHECKING, Any

from pydantic import ValidationError

from onlineq.config import TrainConfig

from .parser import CliError

if TYPE_CHECKING:
    from onlineq.training import TrainResult

__all__ = ["RUN_FILES", "existing_run", "read_run", "write_run"]

AGENT = "agent.npz"
LOG = "log.parquet"
SUMMARY = "summary.json"
METRICS = "metrics.csv"
TENSORBOARD = "tensorboard"
RUN_FILES = (AGENT, LOG, SUMMARY, METRICS, TENSORBOARD)
"""What a run directory holds (`existing_run` looks for these)."""


def existing_run(out: Path) -> list[str]:
    """The run files already in `out` (none if it is not a directory)."""
    if not out.is_dir():
        return []
    return [name for name in RUN_FILES if os.path.lexists(out / name)]


def _record(res: TrainResult) -> dict[str, Any]:
    return {
        "trials": res.trials,
        "config": res.config.model_dump(mode="json"),
        "wall_time": res.wall_time,
    }


def write_run(out: Path, res: TrainResult) -> None:
    """Writes log.parquet, agent.npz (with the run's record) and summary.json into `out`, each
    atomically and in that order (see the module): the summary is the run's `RunSummary` (the
    store's fields) with its ``config``, ``completed`` and ``stopped_by`` (a partial run,
    stopped by Ctrl-C or a checkpoint, says ``"completed": false``)."""
    from onlineq.atomic import atomic_write_bytes
    from onlineq.experiments.sweeps.store import LOG_COLUMNS, write_log

    out.mkdir(parents=True, exist_ok=True)
    write_log(out / LOG, {k: getattr(res, k) for k in LOG_COLUMNS}, run_id=out.resolve().name)
    res.agent.save(out / AGENT, run=_record(res))
    summary = {
        "config": res.config.model_dump(mode="json"),
        **res.summary().model_dump(),
        "completed": res.completed,
        "stopped_by": res.stopped_by,
    }
    atomic_write_bytes(out / SUMMARY, json.dumps(summary, indent=2).encode())


def _config(data: Any, where: str) -> TrainConfig:
    try:
        return TrainConfig.model_validate(data)
    except ValidationError as e:
        first = e.errors(include_url=False)[0]
        loc = ".".join(str(p) for p in first["loc"])
        raise CliError(f"{where}: not a valid run config ({loc}: {first['msg']})") from None


def read_run(out: Path) -> TrainResult:
    """The run in directory `out` (written by `write_run`, or by an onlineq before 1.1 whose
    agent file has no run record: then its summary gives the config and the log the trials), as
    the `TrainResult` to continue (``onlineq.train(resume=...)``); `CliError` naming what is
    missing or inconsistent."""
    from onlineq.agent import Agent, read_run
    from onlineq.experiments.sweeps.store import read_log
    from onlineq.safe_read import FileReadError, read_json
    from onlineq.training import TrainResult

    label = f"--resume {out}"
    if not out.is_dir():
        raise CliError(f"{label}: not a directory")
    if not (out / AGENT).is_file():
        raise CliError(f"{label}: no {AGENT} (not a run directory of onlineq train?)")
    try:
        agent = Agent.load(out / AGENT)
        record = read_run(out / AGENT) or {}
        log = read_log(out / LOG)
    except (ValueError, OSError) as e:
        raise CliError(f"{label}: {e}") from None
    summary: dict[str, Any] = {}
    if os.path.lexists(out / SUMMARY):
        try:
            summary = read_json(out / SUMMARY, 1 << 20)
        except FileReadError as e:
            if "config" not in record:
                raise CliError(f"{label}: {SUMMARY} unreadable ({e.reason})") from None
    if "config" in record:
        cfg = _config(record["config"], f"{label}: {AGENT}")
    elif "config" in summary:
        cfg = _config(summary["config"], f"{label}: {SUMMARY}")
    else:
        raise CliError(f"{label}: neither {AGENT} nor {SUMMARY} gives the run's config")
    n = len(log["payoff"])
    trials = int(record.get("trials", n))
    if trials > n:
        raise CliError(f"{label}: {LOG} holds {n} trials, the agent was trained on {trials}")
    arrays = {k: v[:trials] for k, v in log.items()}
    updates = int(arrays["updates"].sum(dtype="int64"))
    if updates != agent.updates:
        raise CliError(
            f"{label}: the agent has {agent.updates} updates, its log's {trials} trials "
            f"{updates}: {AGENT} and {LOG} are not of the same run"
        )
    diverged = summary.get("diverged_at")
    wall = float(record.get("wall_time", summary.get("wall_time", 0.0)) or 0.0)
    return TrainResult(
        config=cfg,
        **arrays,
        agent=agent,
        wall_time=wall,
        diverged_at=int(diverged) if isinstance(diverged, int) and trials == n else None,
        completed=trials == cfg.trials,
        stopped_by=None if trials == cfg.trials else "interrupt",
    )
