"""`onlineq sweep`, `plot`, `report` and `reproduce`: sweeps into a results store, and the
registered experiments (`onlineq.experiments.sweeps.registry`) on it.

Every list of experiments here (help texts, ``--experiment``, ``--only``, the groups of
`reproduce`) is read from the registry, never written out.

# References
Rummery & Niranjan (1994), §5.3-§6, Figs. 4-8, Tables 1-3.
"""

from __future__ import annotations

import argparse
import contextlib
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from onlineq import interrupts
from onlineq.atomic import clean_leftovers
from onlineq.experiments import REGISTRY
from onlineq.experiments.sweeps.registry import GROUPS

from .options import load_config_file, validation_message
from .parser import (
    CliError,
    add_backend_options,
    add_world_option,
    check_tensorboard,
    check_workers,
    name_seeds,
    nonnegative,
    positive_int,
)
from .paths import check_out_dir, check_text, removed_if_failed

__all__ = ["register"]

_ADDED_GROUPS = {"beyond": "beyond", "baselines": "baselines"}
"""`reproduce` flags that add a whole group: flag -> group."""


_SEEDS_FOR_HELP = (
    "robots per cell for this experiment's cells instead of --seeds (repeatable), e.g. "
    "--seeds 10 --seeds-for robustness=5; a cell several experiments need gets the most asked"
)


def add_seeds_options(p: argparse.ArgumentParser, seeds_help: str) -> None:
    """--seeds and --seeds-for NAME=N (`SweepConfig.seeds`, `.experiment_seeds`)."""
    p.add_argument("--seeds", type=positive_int, default=1, help=seeds_help)
    p.add_argument(
        "--seeds-for",
        type=name_seeds,
        action="append",
        default=None,
        metavar="NAME=N",
        help=_SEEDS_FOR_HELP,
    )


_EXTEND_HELP = (
    "grow an existing store of another sweep to this one when this one only adds runs (more "
    "seeds, more cells or experiments): its runs are kept, the new ones run"
)


def _names() -> str:
    return ", ".join(REGISTRY)


def _sweep_config(args: argparse.Namespace) -> Any:
    from onlineq.experiments import SweepConfig

    if args.config is not None:
        if (
            args.experiment
            or args.quick
            or args.seeds != 1
            or args.seeds_for
            or args.world is not None
        ):
            raise CliError(
                "config: give a config file or --experiment/--quick/--seeds/--seeds-for/--world,"
                " not both"
            )
        data = load_config_file(args.config)
        try:
            return SweepConfig.model_validate(data)
        except ValidationError as e:
            raise CliError(validation_message(e, where=f"{args.config}: ")) from None
    if not args.experiment:
        raise CliError(
            "config: give a SweepConfig file (TOML or JSON) or at least one --experiment"
        )
    try:
        return SweepConfig(
            experiments=args.experiment,
            quick=args.quick,
            seeds=args.seeds,
            experiment_seeds=dict(args.seeds_for or ()),
            world=args.world,
        )
    except ValidationError as e:
        raise CliError(validation_message(e)) from None


def _sweep(args: argparse.Namespace) -> int:
    from onlineq.experiments import run_sweep

    config = _sweep_config(args)
    out = check_out_dir(args.out, "--out")
    check_workers(args)
    check_tensorboard(args.tensorboard)
    with removed_if_failed(out):
        report = run_sweep(
            config,
            out,
            backend=args.backend,
            workers=args.workers,
            address=args.address,
            progress=not args.no_progress,
            lock_timeout=args.lock_timeout,
            extend=args.extend,
            tensorboard=args.tensorboard,
        )
    print("\n".join(report.lines()))
    return 0


REPORT_DIR = "report"
"""Where `plot` and `report` write without ``--out``: ``<store>/report``."""


def _store_and_out(args: argparse.Namespace) -> tuple[Any, Path]:
    """The opened store and the checked output directory (``<store>/report`` by default: never
    beside the store, where another store's report would be overwritten)."""
    from onlineq.experiments.sweeps.store import Store

    store = Store.open(check_text(args.store, "store"))
    out = Path(args.out) if args.out is not None else Path(args.store) / REPORT_DIR
    return store, check_out_dir(out, "--out")


@contextlib.contextmanager
def _report_phase(out: Path) -> Iterator[None]:
    """Writing figures and reports into `out`: the temporary files of a report killed before
    are removed first, a Ctrl-C stops it at its next file (`onlineq.interrupts.checkpoints`),
    and a failure leaves no empty directory it created."""
    clean_leftovers(out)
    with removed_if_failed(out), interrupts.checkpoints():
        yield


def _plot(args: argparse.Namespace) -> int:
    from onlineq.experiments import run_experiments

    store, out = _store_and_out(args)
    if not store.config.experiments and not args.only:
        raise CliError(
            f"{args.store}: a sweep of a grid or cells, no registered experiment to plot; "
            f"onlineq report {args.store} writes the table of its runs"
        )
    with _report_phase(out):
        results = run_experiments(store, out, args.only)
    for r in results:
        print(f"{r.name}: {', '.join(r.files)}\n  {r.verdict}")
    if not results:
        raise CliError(f"{args.store}: no experiment of this store to plot; nothing written")
    return 0


def _report(args: argparse.Namespace) -> int:
    from onlineq.report import write_report

    store, out = _store_and_out(args)
    with _report_phase(out):
        path = write_report(store.path, out)
    print(f"wrote {path} and {path.with_suffix('.html')}")
    return 0


def _selection(args: argparse.Namespace) -> tuple[list[str], list[str], list[str]]:
    """(groups, experiments, what was added to the default) of a `reproduce` command line."""
    groups = [] if args.experiment else ["paper"]
    added = [g for flag, g in _ADDED_GROUPS.items() if getattr(args, flag)]
    added += [g for g in args.group or () if g not in added]
    groups += [g for g in added if g not in groups]
    named = list(args.experiment or ())
    return groups, named, [*added, *named]


def _reproduce(args: argparse.Namespace) -> int:
    from onlineq.reproduce import default_out

    groups, named, extra = _selection(args)
    known = [*GROUPS, *sorted({e.group for e in REGISTRY.values()} - set(GROUPS))]
    for g in args.group or ():
        if g not in known:
            raise CliError(f"--group: unknown group {g!r}; known: {', '.join(known)}")
    out = args.out if args.out is not None else default_out(args.quick, args.world, extra)
    out = check_out_dir(out, "--out")
    check_workers(args)
    check_tensorboard(args.tensorboard)
    with removed_if_failed(out):
        path = _reproduce_in(args, out, groups, named)
    if path is not None:
        print(f"wrote {path} and {path.with_suffix('.html')}")
    return 0


def _reproduce_in(
    args: argparse.Namespace, out: Path, groups: list[str], named: list[str]
) -> Path | None:
    from onlineq.reproduce import reproduce

    return reproduce(
        out,
        quick=args.quick,
        seeds=args.seeds,
        experiment_seeds=dict(args.seeds_for or ()),
        backend=args.backend,
        workers=args.workers,
        address=args.address,
        progress=not args.no_progress,
        world=args.world,
        groups=groups,
        experiments=named,
        extend=args.extend,
        tensorboard=args.tensorboard,
    )


def register(sub: Any) -> None:
    """Adds `sweep`, `plot`, `report` and `reproduce` to the subcommands."""
    names = _names()
    p = sub.add_parser(
        "sweep",
        help="run a sweep (a grid, cells, or registered experiments) into a results store",
        description="Runs every run of a sweep not yet complete in the store at --out. A "
        "re-run resumes: complete runs are kept, partial or corrupt ones redone.",
    )
    p.add_argument(
        "config",
        nargs="?",
        default=None,
        help="TOML (.toml) or JSON file of a SweepConfig ({'base': {...}, 'grid': {...}, "
        "'seeds': N}, {'cells': [...]} or {'experiments': [...]}); omit to use --experiment",
    )
    p.add_argument(
        "--experiment",
        action="append",
        default=None,
        metavar="NAME",
        help=f"a registered experiment (repeatable): {names}, or all (the paper's)",
    )
    p.add_argument("--quick", action="store_true", help="the experiments' reduced runs")
    add_seeds_options(p, "robots per cell")
    add_world_option(p, default=None)
    p.add_argument("--out", required=True, help="store directory (required)")
    add_backend_options(p)
    p.add_argument(
        "--tensorboard",
        action="store_true",
        help="also write each run's TensorBoard event files to <store>/tensorboard/<run_id> "
        "while it trains (pip install 'onlineq[tensorboard]')",
    )
    p.add_argument(
        "--lock-timeout",
        type=nonnegative("number of seconds"),
        default=None,
        metavar="SECONDS",
        help="give up a run whose lock another live process holds after this long (the run is "
        "reported failed); if omitted: wait for it, saying who holds it",
    )
    p.add_argument("--extend", action="store_true", help=_EXTEND_HELP)
    p.set_defaults(func=_sweep)

    p = sub.add_parser("plot", help="write the figures and tables of a store (PNG, JSON, markdown)")
    p.add_argument("store", help="results store directory")
    p.add_argument(
        "--out", default=None, help=f"output directory (if omitted: <store>/{REPORT_DIR})"
    )
    p.add_argument(
        "--only",
        action="append",
        default=None,
        metavar="NAME",
        help=f"only this experiment (repeatable): {names} "
        "(if omitted: every one the store has runs for)",
    )
    p.set_defaults(func=_plot)

    p = sub.add_parser(
        "report", help="write report.md and a self-contained report.html from a store"
    )
    p.add_argument("store", help="results store directory")
    p.add_argument(
        "--out", default=None, help=f"output directory (if omitted: <store>/{REPORT_DIR})"
    )
    p.set_defaults(func=_report)

    paper = ", ".join(n for n, e in REGISTRY.items() if e.group == "paper")
    p = sub.add_parser(
        "reproduce",
        help="run the paper's experiments (and any others selected) and write the report",
        description="Runs the selected experiments of the registry as one sweep (store in "
        "<out>/store), then the report (<out>/report.md, report.html), one section per "
        f"experiment. By default the paper's: {paper}. Re-running resumes.",
    )
    p.add_argument(
        "--quick",
        action="store_true",
        help="reduced: each experiment's quick runs (the paper's: 3x3 (eta, lambda) sub-grid), "
        "300 trials, 100 test rooms",
    )
    add_seeds_options(p, "robots per cell (1 like the paper; more gives intervals)")
    add_world_option(p, default=None)
    p.add_argument("--beyond", action="store_true", help="also the experiments of group 'beyond'")
    p.add_argument(
        "--baselines", action="store_true", help="also the experiments of group 'baselines'"
    )
    p.add_argument(
        "--group",
        action="append",
        default=None,
        metavar="GROUP",
        help=f"also every experiment of this group (repeatable), e.g. {', '.join(GROUPS)}",
    )
    p.add_argument(
        "--experiment",
        action="append",
        default=None,
        metavar="NAME",
        help=f"this experiment (repeatable): {names}; with --experiment the paper's are run "
        "only if named (or --group paper)",
    )
    p.add_argument(
        "--out",
        default=None,
        help="output directory (if omitted: out/reproduce, -quick with --quick, -<world> with "
        "--world, -<group or name> per addition to the paper's experiments)",
    )
    add_backend_options(p)
    p.add_argument("--extend", action="store_true", help=_EXTEND_HELP)
    p.add_argument(
        "--tensorboard",
        action="store_true",
        help="also write each run's TensorBoard event files to <store>/tensorboard/<run_id> "
        "while it trains (pip install 'onlineq[tensorboard]')",
    )
    p.set_defaults(func=_reproduce)
