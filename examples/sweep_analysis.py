"""A sweep of your own and its analysis, once with pandas and once with polars.

The sweep is a `SweepConfig` (docs/experiments.md, "Sweeps of your own"): here on-line MCQ-L over
a small (η, λ) grid with a few robots per cell, the same as

    onlineq sweep gamma.toml --out DIR    # with the grid below in TOML or JSON

run through `onlineq.experiments.sweeps.runner.run_sweep` into a results store (re-running resumes: a
complete run is never recomputed). Then:

- **pandas**: `onlineq.results.load(store)` (one row per run: its config and `RunSummary`, every
  file checked against its checksum) pivoted into mean final payoff and success rate per cell;
- **polars**: the per-trial logs of the complete runs (`log.parquet`, one per run) scanned
  lazily, joined to the cells, and reduced to a learning curve per cell: the mean payoff of each
  tenth of the trials.

    python examples/sweep_analysis.py --out out/eta-lam              # 2 x 2 cells, 3 seeds
    python examples/sweep_analysis.py --out out/eta-lam --trials 20000 --seeds 5

Needs polars (``pip install 'onlineq[examples]'``); pandas comes with onlineq. Without polars it
says so in one line (exit code 2) before any sweep is run.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

import pandas as pd

import onlineq.results
from onlineq.experiments.sweeps.runner import run_sweep
from onlineq.experiments.sweeps.store import LOG, Store
from onlineq.experiments.sweeps.spec import SweepConfig

GRID: dict[str, list[Any]] = {"eta": [1.0, 2.0], "lam": [0.25, 0.75]}
"""The cells: on-line MCQ-L at these η and λ (a corner of Fig. 4's grid)."""
CELL = list(GRID)


def sweep_config(trials: int, seeds: int) -> SweepConfig:
    """The sweep: `GRID` over on-line MCQ-L runs of `trials` trials, `seeds` robots per cell."""
    base = {"rule": "mcql", "mode": "online", "trials": trials}
    return SweepConfig(name="eta-lam", base=base, grid=GRID, seeds=seeds)


def with_pandas(store: Path) -> pd.DataFrame:
    """Per cell: runs, mean and spread of the final payoff, and the share of successful robots
    (final payoff > 0.95, §5.3)."""
    df = onlineq.results.load(store)
    done = df[df.state == "complete"]
    return (
        done.groupby(CELL)
        .agg(
            runs=("run_id", "size"),
            final_payoff=("final_payoff", "mean"),
            final_payoff_sd=("final_payoff", "std"),
            success_rate=("successful", "mean"),
        )
        .reset_index()
    )


def with_polars(store: Path, blocks: int = 10) -> Any:
    """Per cell and tenth of the run (`block` 0..`blocks`-1): the mean payoff and steps over its
    trials and robots, from the per-trial logs, as a polars DataFrame."""
    import polars as pl

    summaries = pl.from_pandas(onlineq.results.load(store)[["run_id", "state", *CELL]])
    complete = summaries.filter(pl.col("state") == "complete")
    st = Store.open(store)
    logs = pl.concat(
        [
            pl.scan_parquet(st.run_dir(run_id) / LOG)
            .select("payoff", "steps")
            .with_row_index("trial")
            .with_columns(
                run_id=pl.lit(run_id),
                block=(pl.col("trial") * blocks // pl.len()).cast(pl.Int64),
            )
            for run_id in complete["run_id"]
        ]
    )
    return (
        logs.join(complete.lazy(), on="run_id")
        .group_by([*CELL, "block"])
        .agg(payoff=pl.col("payoff").mean(), steps=pl.col("steps").mean())
        .sort([*CELL, "block"])
        .collect()
    )


def polars_missing() -> str | None:
    """Why the polars half cannot run here (None if it can)."""
    try:
        import polars  # noqa: F401
    except ImportError as e:
        return f"polars is not installed ({e}); install it: pip install 'onlineq[examples]'"
    return None


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--out", type=Path, required=True, help="the results store (made or resumed)")
    p.add_argument("--trials", type=int, default=5000)
    p.add_argument("--seeds", type=int, default=3)
    p.add_argument("--workers", type=int, default=None, help="worker processes (default: all)")
    args = p.parse_args(argv)
    missing = polars_missing()  # checked before the sweep: minutes of work are not thrown away
    if missing is not None:
        print(f"sweep_analysis.py: {missing}", file=sys.stderr)
        return 2
    report = run_sweep(sweep_config(args.trials, args.seeds), args.out, workers=args.workers)
    print("\n".join(report.lines()))
    print("\npandas: final payoff per cell")
    print(with_pandas(args.out).to_string(index=False, float_format="{:.3f}".format))
    import polars as pl

    curves = with_polars(args.out)
    print("\npolars: mean payoff per tenth of the trials (a learning curve per cell)")
    wide = curves.pivot(on="block", index=CELL, values="payoff").with_columns(
        pl.exclude(CELL).round(3)
    )
    with pl.Config(tbl_rows=-1, tbl_cols=-1, tbl_hide_dataframe_shape=True):
        print(wide)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
