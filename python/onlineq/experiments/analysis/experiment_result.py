"""What every experiment shares: its result, the files it writes, reading its runs from a store.

`ExperimentResult` is what an experiment's ``analyse(store, out)`` returns and the report shows;
`write_result` writes its ``<name>.json`` (the numbers) and ``<name>.md`` (the section).
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from onlineq.atomic import atomic_write_bytes
from onlineq.experiments.sweeps.spec import RunSpec
from onlineq.experiments.sweeps.store import Store, StoreError

__all__ = [
    "ExperimentResult",
    "MissingRunsError",
    "StoreLike",
    "claims",
    "final_value",
    "find_runs",
    "fmt",
    "jsonable",
    "load_agent",
    "md_table",
    "millions",
    "nanmean",
    "open_store",
    "section",
    "summaries",
    "write_result",
]

StoreLike = Store | str | os.PathLike[str]
"""A `Store`, or the directory of one."""


class MissingRunsError(StoreError):
    """An experiment's runs are not (all) in the store, or not complete."""


@dataclass
class ExperimentResult:
    """One experiment's outcome, as the report shows it."""

    name: str
    title: str
    setting: str
    ours: str
    """Markdown: our table or numbers."""
    paper: str
    """Markdown: what the paper reports."""
    verdict: str
    """One sentence, computed from the data: does the paper's finding hold here?"""
    holds: bool | None
    files: list[str] = field(default_factory=list)
    data: dict[str, Any] = field(default_factory=dict)


def open_store(store: StoreLike) -> Store:
    """`store` itself, or the store at that directory."""
    return store if isinstance(store, Store) else Store.open(store)


def find_runs(store: Store, cell: dict[str, Any]) -> list[RunSpec]:
    """Every replicate of `cell`; `MissingRunsError` if there is none or one is not complete."""
    runs = store.find(cell)
    if not runs:
        raise MissingRunsError(
            f"{store.path}: no run for cell {cell}; this store's sweep does not include the "
            "experiment (sweep it with the paper's experiments, e.g. `onlineq reproduce`)"
        )
    for r in runs:
        chk = store.check(r.run_id)
        if chk.state != "complete":
            raise MissingRunsError(
                f"run {r.run_id} is {chk.state} ({chk.reason}); re-run the sweep to complete it"
            )
    return runs


def summaries(store: Store, cell: dict[str, Any]) -> list[dict[str, Any]]:
    """The summaries of every replicate of `cell` (see `find_runs`)."""
    return [store.summary(r.run_id) for r in find_runs(store, cell)]


def final_value(s: dict[str, Any]) -> float:
    """A summary's final payoff (NaN for a diverged run)."""
    v = s["final_payoff"]
    return math.nan if v is None else float(v)


def nanmean(values: list[float]) -> float:
    """Mean of the finite values (NaN if there is none)."""
    arr = np.asarray(values, dtype=np.float64)
    arr = arr[np.isfinite(arr)]
    return float(arr.mean()) if len(arr) else math.nan


def section(result: ExperimentResult) -> str:
    """The result as a Markdown section: setting, ours, the paper's, the verdict."""
    return (
        f"## {result.title}\n\n**Setting.** {result.setting}\n\n**Ours.**\n\n{result.ours}\n\n"
        f"**Paper.**\n\n{result.paper}\n\n**Verdict.** {result.verdict}\n"
    )


def write_result(out: Path, name: str, result: ExperimentResult) -> ExperimentResult:
    """Writes ``<name>.json`` (the data) and ``<name>.md`` (the section); returns `result`."""
    out.mkdir(parents=True, exist_ok=True)
    atomic_write_bytes(
        out / f"{name}.json",
        (json.dumps(jsonable(result.data), indent=1, allow_nan=False) + "\n").encode(),
    )
    atomic_write_bytes(out / f"{name}.md", section(result).encode())
    result.files = [f for f in result.files if f] + [f"{name}.json", f"{name}.md"]
    return result


def jsonable(obj: Any) -> Any:
    """`obj` as JSON values: numpy scalars unwrapped, non-finite floats as None."""
    if isinstance(obj, dict):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def fmt(v: float | None, digits: int = 3) -> str:
    """`v` with `digits` decimals, or a dash when missing or not finite."""
    return "—" if v is None or not math.isfinite(v) else f"{v:.{digits}f}"


def millions(v: float | None) -> str:
    """`v` in millions with 2 decimals, or a dash."""
    return "—" if v is None else f"{v / 1e6:.2f}"


def md_table(header: list[str], rows: list[list[str]]) -> str:
    """A Markdown table."""
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


def claims(items: list[str]) -> str:
    """The paper's claims as a Markdown list."""
    return "\n".join(f"- {c}" for c in items)


def load_agent(st: Store, run_id: str) -> Any:
    """The trained agent of a run (`onlineq.Agent`)."""
    import onlineq

    return onlineq.Agent.load(st.agent_path(run_id))
