"""The `onlineq` command line: `rooms`, `train`, `evaluate`, `bench`, and the experiments
(`sweep`, `plot`, `report`, `reproduce`). `onlineq COMMAND --help` lists every option with its
default."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

__all__ = ["build_parser", "main"]

Formatter = argparse.ArgumentDefaultsHelpFormatter


def _rooms(args: argparse.Namespace) -> int:
    from .plots import rooms_figure

    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig = rooms_figure(n=args.n, seed=args.seed, world=args.world)
    fig.savefig(out)
    print(f"wrote {out} ({args.n} rooms of the {args.world} world, seed {args.seed})")
    return 0


def _train_config(args: argparse.Namespace) -> Any:
    from .config import TrainConfig, world_from

    world = world_from(args.world, args.max_steps)
    return TrainConfig(
        rule=args.rule,
        mode=args.mode,
        architecture=args.architecture,
        eta=args.eta,
        lam=args.lam,
        gamma=args.gamma,
        n_hidden=args.hidden,
        trials=args.trials,
        seed=args.seed,
        t_start=args.t_start,
        t_end=args.t_end,
        t_trials=args.t_trials,
        bootstrap_timeout=args.bootstrap_timeout,
        world=world,
    )


def _train(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from .training import train
    from .writing import write_run

    cfg = _train_config(args)
    out = Path(args.out)
    with tqdm(total=cfg.trials, unit="trial", disable=args.quiet, dynamic_ncols=True) as bar:

        def progress(done: int, total: int) -> None:
            bar.update(done - bar.n)

        res = train(cfg, progress=progress, every=max(1, min(1000, cfg.trials // 100)))
    write_run(out, res)
    last = min(10_000, res.trials)
    print(
        f"{cfg.mode} {cfg.rule} eta={cfg.eta} lambda={cfg.lam}: "
        f"mean payoff over the last {last} trials = {res.final_payoff(last):.4f}; "
        f"updates = {res.total_updates:,}; wall time = {res.wall_time:.1f} s"
    )
    if res.diverged_at is not None:
        print(f"diverged at trial {res.diverged_at}", file=sys.stderr)
    print(f"wrote {out}/agent.npz, {out}/log.parquet, {out}/summary.json")
    return 0


def _evaluate(args: argparse.Namespace) -> int:
    from .agent import Agent
    from .training import evaluate

    agent = Agent.load(args.agent)
    ev = evaluate(
        agent,
        rooms=args.rooms,
        max_steps=args.max_steps,
        temperature=args.temperature,
        world=args.world,
        seed=args.seed,
    )
    res = {
        "rooms": ev.rooms,
        "mean_payoff": ev.mean_payoff,
        "goal": ev.goal,
        "crash": ev.crash,
        "timeout": ev.timeout,
        "max_steps": ev.max_steps,
        "temperature": ev.temperature,
    }
    print(json.dumps(res, indent=2))
    return 0


def _bench(args: argparse.Namespace) -> int:
    from .bench import main as bench_main

    return bench_main(args)


def _add_train_options(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--rule",
        default="mcql",
        choices=["standard", "mcql", "qlambda"],
        help="update rule: standard (eq. 5), mcql (eq. 9), qlambda (eq. 12)",
    )
    p.add_argument(
        "--mode",
        default="online",
        choices=["online", "replay"],
        help="on-line (Fig. 1/2) or Lin's backward replay (eqs. 6-7)",
    )
    p.add_argument(
        "--architecture",
        default="separate",
        choices=["separate", "shared"],
        help="one network per action (the paper's) or one shared network",
    )
    p.add_argument("--eta", type=float, default=1.0, help="learning rate eta")
    p.add_argument("--lambda", dest="lam", type=float, default=0.5, help="TD parameter lambda")
    p.add_argument("--gamma", type=float, default=0.99, help="discount factor gamma")
    p.add_argument("--hidden", type=int, default=3, help="hidden units per network")
    p.add_argument("--trials", type=int, default=50_000, help="training trials (rooms)")
    p.add_argument("--seed", type=int, default=0, help="run seed")
    p.add_argument("--t-start", type=float, default=0.05, help="initial temperature T")
    p.add_argument("--t-end", type=float, default=0.01, help="final temperature T")
    p.add_argument("--t-trials", type=int, default=20_000, help="trials over which T falls")
    p.add_argument("--max-steps", type=int, default=None, help="timeout (default: world's 200)")
    p.add_argument(
        "--bootstrap-timeout", action="store_true", help="bootstrap from the last state on timeout"
    )
    p.add_argument("--world", default="paper", choices=["paper", "circle"], help="world")


def build_parser() -> argparse.ArgumentParser:
    """The full argument parser (also used by the docs and the tests)."""
    parser = argparse.ArgumentParser(
        prog="onlineq",
        description="On-line connectionist Q-learning (Rummery & Niranjan 1994).",
        formatter_class=Formatter,
    )
    from . import __version__

    parser.add_argument("--version", action="version", version=f"onlineq {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser(
        "rooms",
        help="draw random rooms with the robot's rays (no training)",
        formatter_class=Formatter,
    )
    p.add_argument("--n", type=int, default=6, help="number of rooms")
    p.add_argument("--seed", type=int, default=0, help="seed of the room sequence")
    p.add_argument("--world", default="paper", choices=["paper", "circle"], help="world")
    p.add_argument("--out", default="out/rooms.png", help="PNG file to write")
    p.set_defaults(func=_rooms)

    p = sub.add_parser(
        "train", help="train one robot with a progress bar", formatter_class=Formatter
    )
    _add_train_options(p)
    p.add_argument("--out", default="runs/train", help="directory for agent, log and summary")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_train)

    p = sub.add_parser(
        "evaluate", help="test a saved agent without learning", formatter_class=Formatter
    )
    p.add_argument("agent", help="agent file (agent.npz) written by train")
    p.add_argument("--rooms", type=int, default=1000, help="number of new rooms")
    p.add_argument("--max-steps", type=int, default=200, help="maximum trial length")
    p.add_argument("--temperature", type=float, default=0.0, help="T (0 = greedy)")
    p.add_argument("--world", default="paper", choices=["paper", "circle"], help="world")
    p.add_argument("--seed", type=int, default=0, help="seed of the test rooms")
    p.set_defaults(func=_evaluate)

    p = sub.add_parser(
        "bench",
        help="measure ns per step, update and run; speed-up over NumPy",
        formatter_class=Formatter,
    )
    p.add_argument("--repeat", type=int, default=5, help="measurements per figure")
    p.add_argument("--json", dest="json_out", default=None, help="also write the figures here")
    p.add_argument("--quick", action="store_true", help="smaller workloads")
    p.add_argument("--no-ray", action="store_true", help="skip the Ray vs local comparison")
    p.set_defaults(func=_bench)

    try:
        from .experiments.cli import register
    except ImportError:  # pragma: no cover - experiments not installed
        register = None
    if register is not None:
        register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the `onlineq` command."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args))
    except (ValueError, FileNotFoundError) as e:
        print(f"onlineq {args.command}: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
