"""The directory of one `onlineq train` run: what is written there (`write_run`) and how a run is
read back to be continued (`read_run`, for ``--resume``).

Files: ``log.parquet`` (the per-trial log, in the store's layout), ``agent.npz`` (the agent, with
the run's record: trials done, config, wall time), ``summary.json`` (the run's `RunSummary`, its
``config``, ``completed``, ``stopped_by`` and, at the end of a complete run, its
``frozen_test``), ``config.toml`` (the run's config: ``onlineq train --config
DIR/config.toml`` runs it again, bit for bit), ``metrics.csv`` (the live metrics stream,
`onlineq.metrics`) and, with ``--tensorboard``, ``tensorboard/``.

Each file is written atomically, the log first, then the agent, then the summary, then the
config. So a run
killed at any moment (between two checkpoints, or while one is written) leaves an agent file
and a log that holds at least the agent's trials: `read_run` takes the log's first
``trials`` rows, the ones the agent was trained on (the log is a prefix of the run's log,
whatever was written after), and checks that they add up to the agent's update count.

The run directory has a results store's guarantees (issue 33): nothing in it is read or written
through a link, a hard link, a FIFO or a device (`check_run_files`, before any work), and a
resume cross-checks the run: the agent's run record is strict (`RunRecord`), its config matches
its own SHA-256 (`CONFIG_DIGEST`) and ``summary.json``'s config (but ``trials``), so a hand edit
of the seed is refused in one line.
"""

from __future__ import annotations

import hashlib
import json
import os
import stat
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from onlineq.agent_file import validation_line
from onlineq.atomic import clean_leftovers
from onlineq.config import MAX_TRIALS, TrainConfig
from onlineq.experiments.sweeps.store.runfiles import diff
from onlineq.safe_read import kind

from .parser import CliError

if TYPE_CHECKING:
    from onlineq.training import TrainResult

__all__ = [
    "CONFIG",
    "CONFIG_DIGEST",
    "LOG_DIGEST",
    "RUN_FILES",
    "RunRecord",
    "check_run_files",
    "config_digest",
    "config_text",
    "existing_run",
    "log_digest",
    "read_run",
    "write_run",
    "write_summary",
]

AGENT = "agent.npz"
LOG = "log.parquet"
SUMMARY = "summary.json"
METRICS = "metrics.csv"
TENSORBOARD = "tensorboard"
CONFIG = "config.toml"
RUN_FILES = (AGENT, LOG, SUMMARY, METRICS, TENSORBOARD, CONFIG)
_LOG_NAMES = ("payoff", "outcome", "steps", "updates", "temperature")
"""What a run directory holds (`existing_run` looks for these)."""


CONFIG_DIGEST = "config_sha256"
"""Field of the agent's run record holding the SHA-256 of its config's canonical JSON: a hand
edit of the record's config (its seed) is refused on ``--resume`` (issue 33)."""
MAX_RECORD_WALL = 10**9
"""Largest wall time (seconds) a run record may give."""


class RunRecord(BaseModel):
    """The run record `write_run` saves in ``agent.npz`` (strict: ``"trials": "x"`` or
    ``2.5`` is refused, not converted; issue 33)."""

    model_config = ConfigDict(strict=True, extra="ignore")
    trials: int = Field(ge=0, le=MAX_TRIALS)
    config: dict[str, Any] | None = None
    wall_time: float = Field(0.0, ge=0, le=MAX_RECORD_WALL, allow_inf_nan=False)
    config_sha256: str | None = Field(None, pattern=r"^[0-9a-f]{64}$")
    log_sha256: str | None = Field(None, pattern=r"^[0-9a-f]{64}$")


def config_digest(config: Any) -> str:
    """SHA-256 of the canonical JSON of a run's config (sorted keys, no spaces)."""
    text = json.dumps(config, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


LOG_DIGEST = "log_sha256"
"""Field of the agent's run record holding `log_digest` of its config and the trials it was
trained on: a changed value in the log (a flipped bit in a payoff) is refused on ``--resume``,
not continued (found by the run directory fuzzer), and so is an edited config whose own checksum
was removed with ``summary.json``."""


def log_digest(config: Any, arrays: dict[str, Any], trials: int) -> str:
    """SHA-256 of a run's config (`config_digest`) and the first `trials` rows of its per-trial
    log's columns (`LOG_COLUMNS`, in their dtypes): the same for the log written with the agent
    and any longer log of the same run."""
    from onlineq.experiments.sweeps.store import LOG_COLUMNS

    h = hashlib.sha256(config_digest(config).encode("ascii"))
    for name, dtype in LOG_COLUMNS.items():
        h.update(np.ascontiguousarray(arrays[name][:trials], dtype=dtype).tobytes())
    return h.hexdigest()


def _not_own(path: Path, what: str, want: str = "a file") -> CliError:
    return CliError(
        f"{path}: is {what}, not {want} of the run; nothing of a run directory is read or "
        "written through a link (or another name of the same file): remove it"
    )


def check_run_files(out: Path) -> None:
    """Every run file in `out` is absent or a regular file with no other name (never a link, a
    hard link, a FIFO or a device), and ``tensorboard`` a real directory: `CliError` (one line)
    otherwise, before anything is read or written (issue 33: a link as metrics.csv was written
    through, a FIFO hung ``--resume``). The same rule as a results store's (`store.layout`)."""
    for name in RUN_FILES:
        path = out / name
        try:
            st = os.lstat(path)
        except FileNotFoundError:
            continue
        except OSError as e:
            raise CliError(f"{path}: cannot be used ({e.strerror or e})") from None
        if name == TENSORBOARD:
            if not stat.S_ISDIR(st.st_mode):
                raise _not_own(path, kind(st.st_mode), "a directory")
            continue
        if not stat.S_ISREG(st.st_mode):
            raise _not_own(path, kind(st.st_mode))
        if st.st_nlink > 1:
            raise _not_own(path, f"a file with {st.st_nlink} hard links")


def existing_run(out: Path) -> list[str]:
    """The run files already in `out` (none if it is not a directory)."""
    if not out.is_dir():
        return []
    return [name for name in RUN_FILES if os.path.lexists(out / name)]


def _record(res: TrainResult) -> dict[str, Any]:
    config = res.config.model_dump(mode="json")
    return {
        "trials": res.trials,
        "config": config,
        "wall_time": res.wall_time,
        CONFIG_DIGEST: config_digest(config),
        LOG_DIGEST: log_digest(config, {k: getattr(res, k) for k in _LOG_NAMES}, res.trials),
    }


def config_text(config: TrainConfig) -> str:
    """The run's ``config.toml``: its whole config, which ``onlineq train --config`` reads back
    as it is (`onlineq.config.config_toml`)."""
    from onlineq import __version__
    from onlineq.config import config_toml

    return config_toml(
        config,
        f"The config of an onlineq train run (onlineq {__version__}). Run it again, bit for "
        "bit:\n  onlineq train --config config.toml --out OTHER_DIR\n"
        "(options given with it override its settings).",
    )


def write_run(out: Path, res: TrainResult, frozen: dict[str, Any] | None = None) -> None:
    """Writes log.parquet, agent.npz (with the run's record), summary.json and config.toml into
    `out`, each atomically and in that order (see the module): the summary is the run's
    `RunSummary` (the store's fields) with its ``config``, ``completed`` and ``stopped_by`` (a
    partial run, stopped by Ctrl-C or a checkpoint, says ``"completed": false``) and `frozen`
    (the frozen test of the end of training, `onlineq.frozen`) as ``frozen_test``."""
    from onlineq.atomic import atomic_write_bytes
    from onlineq.experiments.sweeps.store import LOG_COLUMNS, write_log

    out.mkdir(parents=True, exist_ok=True)
    write_log(out / LOG, {k: getattr(res, k) for k in LOG_COLUMNS}, run_id=out.resolve().name)
    res.agent.save(out / AGENT, run=_record(res))
    write_summary(out, res, frozen)
    atomic_write_bytes(out / CONFIG, config_text(res.config).encode("utf-8"))


def write_summary(out: Path, res: TrainResult, frozen: dict[str, Any] | None = None) -> None:
    """Writes (atomically) the run's summary.json (see `write_run`): alone, after the frozen
    test of a run already written, which adds its ``frozen_test``."""
    from onlineq.atomic import atomic_write_bytes

    summary = {
        "config": res.config.model_dump(mode="json"),
        **res.summary().model_dump(),
        "completed": res.completed,
        "stopped_by": res.stopped_by,
    }
    if frozen is not None:
        summary["frozen_test"] = frozen
    atomic_write_bytes(out / SUMMARY, json.dumps(summary, indent=2).encode())


def _config(data: Any, where: str) -> TrainConfig:
    try:
        return TrainConfig.model_validate(data)
    except ValidationError as e:
        first = e.errors(include_url=False)[0]
        loc = ".".join(str(p) for p in first["loc"])
        raise CliError(f"{where}: not a valid run config ({loc}: {first['msg']})") from None


def _checked_record(raw: dict[str, Any] | None, where: str) -> dict[str, Any]:
    """The agent's run record, checked (`RunRecord`, its config against its checksum)."""
    if raw is None:
        return {}
    try:
        rec = RunRecord.model_validate(raw)
    except ValidationError as e:
        raise CliError(f"{where}: its run record is not valid ({validation_line(e)})") from None
    if rec.config_sha256 is not None and (
        rec.config is None or config_digest(rec.config) != rec.config_sha256
    ):
        raise CliError(
            f"{where}: its run record was edited (its config does not match its checksum); "
            "a run continues only with the config and seed it was trained with"
        )
    return {k: v for k, v in rec.model_dump().items() if k in raw}


def _cross_check(record: dict[str, Any], summary: Any, label: str) -> None:
    """The agent's config against summary.json's (both but ``trials``: a kill between the two
    writes leaves the summary one checkpoint behind): the same run, or `CliError`."""
    if not isinstance(summary, dict):
        return
    mine = {k: v for k, v in record.items() if k != "trials"}
    theirs = {k: v for k, v in summary.items() if k != "trials"}
    if mine != theirs:
        raise CliError(
            f"{label}: {AGENT} and {SUMMARY} are not of the same run "
            f"({diff(mine, theirs, 'config.', (AGENT, SUMMARY))}); was one edited?"
        )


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
    check_run_files(out)
    clean_leftovers(out)  # the temporary files of a checkpoint killed while it was written
    try:
        agent = Agent.load(out / AGENT)
        raw = read_run(out / AGENT)
        log = read_log(out / LOG)
    except (ValueError, OSError) as e:
        raise CliError(f"{label}: {e}") from None
    record = _checked_record(raw, f"{label}: {AGENT}")
    summary: dict[str, Any] = {}
    if os.path.lexists(out / SUMMARY):
        try:
            summary = read_json(out / SUMMARY, 1 << 20)
        except FileReadError as e:
            if "config" not in record:
                raise CliError(f"{label}: {SUMMARY} unreadable ({e.reason})") from None
    if "config" in record:
        _cross_check(record["config"], summary.get("config"), label)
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
    if LOG_DIGEST in record and (
        log_digest(record.get("config"), arrays, trials) != record[LOG_DIGEST]
    ):
        raise CliError(
            f"{label}: {LOG} does not hold the trials {AGENT} was trained on with its config "
            f"(the log's first {trials:,} rows or the run record were changed): damaged or edited"
        )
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
