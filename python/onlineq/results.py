"""Loading a results store into pandas: `load(dir)` and, on request, the per-trial logs.

Examples:
    >>> import onlineq
    >>> df = onlineq.results.load("out/reproduce/store")                    # doctest: +SKIP
    >>> df, logs = onlineq.results.load("out/reproduce/store", logs=True)   # doctest: +SKIP
    >>> logs["online-mcql-eta2-lam0.25-s0"].payoff.rolling(500).mean()      # doctest: +SKIP

    Every run's log in one frame, joined with its summary on ``run_id``:

    >>> files = onlineq.results.log_files("out/reproduce/store")           # doctest: +SKIP
    >>> trials = pd.read_parquet(files)                # or pl.read_parquet(files)  # doctest: +SKIP
    >>> trials.merge(df, on="run_id")                                      # doctest: +SKIP

`logs(dir)` gives that frame for a store of either format (a format 1 store's logs lack the
``run_id`` and ``trial`` columns on disk; `logs` adds them).

Every file is verified against the checksums in its run's summary before use. A run that is not
complete (missing, partial or corrupt) is never silently used: it keeps its row, with its
``state`` and ``reason`` and no results, and it is listed in ``df.attrs["incomplete"]``.
"""

from __future__ import annotations

import os
from typing import Any, Literal, overload

import numpy as np
import pandas as pd

from onlineq.experiments.sweeps.store import (
    LOG,
    LOG_COLUMNS,
    OUTCOME_LABELS,
    RunCheck,
    Store,
    StoreError,
)
from onlineq.summary import RunSummary

__all__ = ["load", "log_files", "logs"]

_SUMMARY_COLUMNS: tuple[str, ...] = (*RunSummary.model_fields, "attempt")
"""The summary columns: the fields of `RunSummary` (the one definition of a run's measures), then
the store's ``attempt`` id."""


def _flat(d: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in d.items():
        if isinstance(v, dict):
            out.update(_flat(v, f"{prefix}{k}."))
        elif not isinstance(v, list):
            out[f"{prefix}{k}"] = v
    return out


@overload
def load(store_dir: str | os.PathLike[str], logs: Literal[False] = ...) -> pd.DataFrame: ...


@overload
def load(
    store_dir: str | os.PathLike[str], logs: Literal[True]
) -> tuple[pd.DataFrame, dict[str, pd.DataFrame]]: ...


def load(
    store_dir: str | os.PathLike[str], logs: bool = False
) -> pd.DataFrame | tuple[pd.DataFrame, dict[str, pd.DataFrame]]:
    """The summaries of a store as a DataFrame: one row per run of the manifest, in run order.

    Columns: ``run_id``, ``replicate``, ``seed``, ``state`` (complete / partial / corrupt /
    missing), ``reason``, the fields of `onlineq.summary.RunSummary` (``final_window``,
    ``final_payoff`` over that window, ``successful``, ``total_updates``, ...; empty for
    incomplete runs) and ``attempt``, and the run's config flattened
    (``rule``, ``mode``, ``eta``, ``lam``, ``gamma``, ..., ``world.max_steps``, ...).

    With ``logs=True`` returns ``(summaries, logs)``, where `logs` maps each complete run's id to
    its per-trial DataFrame (columns payoff, outcome (`onlineq.Outcome` codes), steps, updates,
    temperature; index = trial).

    Raises `onlineq.experiments.sweeps.store.NotAStoreError` if `store_dir` is not a store (or its
    manifest is damaged), `StoreVersionError` if it was written in an incompatible format, and
    `StoreError` if its own directories or files are links or special files. A run whose
    files are damaged, special files or links, or whose summary is not of the manifest's run is
    ``corrupt``, never used.
    """
    st = Store.open(store_dir)
    rows = []
    incomplete = []
    per_run: dict[str, pd.DataFrame] = {}
    for spec in st.runs:
        chk = st.check(spec.run_id, refresh=True)
        if chk.state == "complete" and logs:
            try:
                per_run[spec.run_id] = _frame(st.log(spec.run_id))
            except StoreError as e:  # changed since it was checked
                chk = RunCheck(spec.run_id, "corrupt", str(e))
        row: dict[str, Any] = {
            "run_id": spec.run_id,
            "replicate": spec.replicate,
            "seed": spec.seed,
            "state": chk.state,
            "reason": chk.reason,
        }
        s = chk.summary or {}
        for col in _SUMMARY_COLUMNS:
            row[col] = s.get(col)
        row.update(_flat(spec.config.model_dump(mode="json")))
        row["seed"] = spec.seed
        rows.append(row)
        if chk.state != "complete":
            incomplete.append(spec.run_id)
    df = pd.DataFrame(rows)
    df.attrs["incomplete"] = incomplete
    df.attrs["store"] = str(st.path)
    return (df, per_run) if logs else df


def _frame(log: dict[str, Any]) -> pd.DataFrame:
    df = pd.DataFrame(log)
    df.index.name = "trial"
    return df


def log_files(store_dir: str | os.PathLike[str]) -> list[str]:
    """The log files (``runs/<run_id>/log.parquet``) of a store's complete runs, in run order,
    each verified against its summary's checksum: ``pd.read_parquet(log_files(store))`` (or
    ``pl.read_parquet``) reads them in one call. In a format 2 store each log carries its
    ``run_id`` and ``trial``; for a format 1 store use `logs`."""
    st = Store.open(store_dir)
    return [str(st.run_dir(r.run_id) / LOG) for r in st.complete()]


def logs(store_dir: str | os.PathLike[str]) -> pd.DataFrame:
    """Every complete run's per-trial log in one DataFrame, in run order: ``run_id`` and
    ``trial`` (categorical and int64), then payoff, ``outcome`` (a categorical of the
    `onlineq.Outcome` labels: goal, crash, timeout), steps, updates, temperature. The same frame
    for a store of format 1 or 2; each log verified against its checksum (`StoreError` if one
    changed since)."""
    st = Store.open(store_dir)
    ids = [r.run_id for r in st.complete()]
    parts = {run_id: st.log(run_id) for run_id in ids}
    sizes = [len(log["payoff"]) for log in parts.values()]
    columns = {
        k: np.concatenate([log[k] for log in parts.values()]) if parts else np.zeros(0, t)
        for k, t in LOG_COLUMNS.items()
    }
    run_codes = np.repeat(np.arange(len(ids)), sizes)
    trial = np.concatenate([np.arange(n, dtype=np.int64) for n in sizes]) if sizes else []
    return pd.DataFrame(
        {
            "run_id": pd.Categorical.from_codes(run_codes, categories=ids),
            "trial": np.asarray(trial, dtype=np.int64),
            **columns,
            "outcome": pd.Categorical.from_codes(
                columns["outcome"].astype(np.int64), categories=list(OUTCOME_LABELS)
            ),
        }
    )
