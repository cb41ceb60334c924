"""The experiments' subcommands of the `onlineq` CLI: `sweep`, `plot`, `report`, `reproduce`.

`register(subparsers)` adds them to the main parser (`onlineq.cli`); each sets
``func=handler`` with ``handler(args) -> int`` (0 on success, 2 on bad input, 1 if runs failed).
``python -m onlineq.experiments`` runs these subcommands on their own.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from pydantic import ValidationError

__all__ = ["build_parser", "main", "register"]

Formatter = argparse.ArgumentDefaultsHelpFormatter


def _positive(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: expected an integer >= 1") from None
    if v < 1:
        raise argparse.ArgumentTypeError(f"{text}: must be >= 1")
    return v


def _add_backend(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--backend",
        choices=["local", "ray"],
        default="local",
        help="where runs execute: local processes or Ray tasks",
    )
    p.add_argument(
        "--workers",
        type=_positive,
        default=None,
        help="worker processes / Ray CPUs (if omitted: all cores, os.cpu_count())",
    )
    p.add_argument(
        "--address",
        default=None,
        help="Ray cluster address (if omitted: start a private local Ray on "
        "127.0.0.1 without dashboard); the store must be on a shared filesystem",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar")


def register(subparsers: Any) -> None:
    """Adds `sweep`, `plot`, `report` and `reproduce` to an argparse subparsers object."""
    from .sweep import EXPERIMENTS

    names = ", ".join(EXPERIMENTS)
    p = subparsers.add_parser(
        "sweep",
        help="run a sweep (a grid, or the paper's experiments) into a results store",
        formatter_class=Formatter,
        description="Runs every run of a sweep not yet complete in the store at --out. A "
        "re-run resumes: complete runs are kept, partial or corrupt ones redone.",
    )
    p.add_argument(
        "config",
        nargs="?",
        default=None,
        help="JSON file of a SweepConfig ({'base': {...}, 'grid': {...}, 'seeds': N} "
        "or {'experiments': [...]}); omit to use --experiment",
    )
    p.add_argument(
        "--experiment",
        action="append",
        default=None,
        metavar="NAME",
        help=f"a paper experiment (repeatable): {names}, or all",
    )
    p.add_argument("--quick", action="store_true", help="the reduced paper experiments")
    p.add_argument("--seeds", type=_positive, default=1, help="robots per cell")
    p.add_argument("--out", required=True, help="store directory (required)")
    _add_backend(p)
    p.set_defaults(func=_sweep)

    p = subparsers.add_parser(
        "plot",
        help="write the figures and tables of a store (PNG, JSON, markdown)",
        formatter_class=Formatter,
    )
    p.add_argument("store", help="results store directory")
    p.add_argument("--out", default=None, help="output directory (if omitted: <store>/..)")
    p.add_argument(
        "--only",
        action="append",
        default=None,
        metavar="NAME",
        help=f"only this experiment (repeatable): {names}, statistics "
        "(if omitted: every one the store has runs for)",
    )
    p.set_defaults(func=_plot)

    p = subparsers.add_parser(
        "report",
        help="write report.md and a self-contained report.html from a store",
        formatter_class=Formatter,
    )
    p.add_argument("store", help="results store directory")
    p.add_argument("--out", default=None, help="output directory (if omitted: <store>/..)")
    p.set_defaults(func=_report)

    p = subparsers.add_parser(
        "reproduce",
        help="run every experiment of the paper and write the report",
        formatter_class=Formatter,
        description="Figs. 4-8 and Tables 1-3 of Rummery & Niranjan (1994) as one sweep "
        "(store in <out>/store), then the report (<out>/report.md, report.html). "
        "Re-running resumes.",
    )
    p.add_argument(
        "--quick",
        action="store_true",
        help="reduced: 3x3 (eta, lambda) sub-grid, 300 trials, 100 test rooms",
    )
    p.add_argument(
        "--seeds",
        type=_positive,
        default=1,
        help="robots per cell (1 like the paper; more gives intervals)",
    )
    p.add_argument(
        "--out",
        default=None,
        help="output directory (if omitted: out/reproduce, or out/reproduce-quick with --quick)",
    )
    _add_backend(p)
    p.set_defaults(func=_reproduce)


def _errors() -> tuple[type[BaseException], ...]:
    from .store import StoreError

    return (ValueError, ValidationError, StoreError, FileNotFoundError)


def _fail(cmd: str, e: BaseException) -> int:
    from .runner import SweepError

    print(f"onlineq {cmd}: error: {e}", file=sys.stderr)
    return 1 if isinstance(e, SweepError) else 2


def _sweep_config(args: argparse.Namespace) -> Any:
    from .sweep import SweepConfig

    if args.config is not None:
        if args.experiment or args.quick or args.seeds != 1:
            raise ValueError("config: give a config file or --experiment/--quick/--seeds, not both")
        path = Path(args.config)
        try:
            data = json.loads(path.read_text("utf-8"))
        except json.JSONDecodeError as e:
            raise ValueError(f"{path}: not valid JSON ({e})") from None
        return SweepConfig.model_validate(data)
    if not args.experiment:
        raise ValueError("config: give a SweepConfig JSON file or at least one --experiment")
    return SweepConfig(experiments=args.experiment, quick=args.quick, seeds=args.seeds)


def _sweep(args: argparse.Namespace) -> int:
    from .runner import run_sweep

    try:
        cfg = _sweep_config(args)
        report = run_sweep(
            cfg,
            args.out,
            backend=args.backend,
            workers=args.workers,
            address=args.address,
            progress=not args.no_progress,
        )
    except _errors() as e:
        return _fail("sweep", e)
    print("\n".join(report.lines()))
    return 0


def _out(args: argparse.Namespace) -> Path:
    return Path(args.out) if args.out is not None else Path(args.store).resolve().parent


def _plot(args: argparse.Namespace) -> int:
    from .paper import run_experiments

    try:
        results = run_experiments(args.store, _out(args), args.only)
    except _errors() as e:
        return _fail("plot", e)
    for r in results:
        print(f"{r.name}: {', '.join(r.files)}\n  {r.verdict}")
    return 0


def _report(args: argparse.Namespace) -> int:
    from onlineq.report import write_report

    try:
        path = write_report(args.store, _out(args))
    except _errors() as e:
        return _fail("report", e)
    print(f"wrote {path} and {path.with_suffix('.html')}")
    return 0


def _reproduce(args: argparse.Namespace) -> int:
    from .paper import reproduce

    out = args.out or ("out/reproduce-quick" if args.quick else "out/reproduce")
    try:
        path = reproduce(
            out,
            quick=args.quick,
            seeds=args.seeds,
            backend=args.backend,
            workers=args.workers,
            address=args.address,
            progress=not args.no_progress,
        )
    except _errors() as e:
        return _fail("reproduce", e)
    print(f"wrote {path} and {path.with_suffix('.html')}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    """A stand-alone parser with just these subcommands (``python -m onlineq.experiments``)."""
    parser = argparse.ArgumentParser(
        prog="python -m onlineq.experiments", formatter_class=Formatter
    )
    register(parser.add_subparsers(dest="command", required=True, metavar="COMMAND"))
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``python -m onlineq.experiments``."""
    args = build_parser().parse_args(argv)
    return int(args.func(args))
