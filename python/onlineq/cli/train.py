"""`onlineq rooms`, `train` and `evaluate`: one robot at a time.

`train`'s options are generated from `TrainConfig` and `WorldConfig` (`options`): every scalar
field is an option, so a new field is an option with no edit here. ``--config run.toml`` (or
``.json``) gives a whole config; options on the command line override it.

# References
Rummery & Niranjan (1994), §5.1-§5.4 (the robot world, training, testing on new rooms).
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

from pydantic import ValidationError

from onlineq.config import TrainConfig, WorldConfig

if TYPE_CHECKING:
    from onlineq.training import TrainResult

from .options import (
    FieldOption,
    add_model_options,
    load_config_file,
    model_data,
    validation_message,
)
from .parser import CliError, add_world_option

__all__ = ["register", "train_config"]

MAX_ROOMS_DRAWN = 100
"""Most rooms `rooms` draws in one picture (3 columns of 320 px each: a 3,400-px high image)."""

_FIXED = ("config", "world", "out", "quiet")
"""`train` options that are not config fields."""


def _world(name: str | None) -> WorldConfig:
    from onlineq.config import world_from

    try:
        return world_from(name)
    except ValueError as e:
        # world_from's message also offers a dict or a WorldConfig: not on a command line
        known = re.search(r"expected (.+?), a dict", str(e))
        if known is None:
            raise CliError(f"--world: {e}") from None
        raise CliError(f"--world: unknown world preset {name!r}; known: {known[1]}") from None


def _rooms(args: argparse.Namespace) -> int:
    from onlineq.atomic import atomic_write
    from onlineq.plots import rooms_figure

    if not 1 <= args.n <= MAX_ROOMS_DRAWN:
        raise CliError(f"--n: must be between 1 and {MAX_ROOMS_DRAWN} (got {args.n})")
    world = _world(args.world)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig = rooms_figure(n=args.n, seed=args.seed, world=world)
    atomic_write(out, lambda path: fig.savefig(path, format="png"), suffix=".png")
    print(f"wrote {out} ({args.n} rooms of the {args.world} world, seed {args.seed})")
    return 0


def train_config(args: argparse.Namespace, options: list[FieldOption]) -> TrainConfig:
    """The `TrainConfig` of a `train` command line: the config file (if any), then the world
    preset (``--world``), then the options given; `CliError` (one line) if it is not valid."""
    data: dict[str, Any] = {}
    where = ""
    if args.config is not None:
        data = load_config_file(args.config)
        where = f"{args.config}: "
    world = data.pop("world", None)
    if args.world is not None or world is None or isinstance(world, str):
        world = _world(args.world if args.world is not None else world).model_dump(mode="json")
    given = model_data(args)
    if not isinstance(world, dict):
        raise CliError(f"{where}world: expected a preset name or a table of world settings")
    world = {**world, **given.pop("world", {})}
    data = {**data, **given, "world": world}
    names: dict[tuple[str, ...], str] = {("world",): ""} if not where else {}
    names.update({o.path: o.flags[0] for o in options if o.dest[len("opt:") :] in _given(args)})
    try:
        return TrainConfig.model_validate(data)
    except ValidationError as e:
        rename = {o.path: o.flags[0] for o in options}
        raise CliError(validation_message(e, names, where, rename)) from None


def _given(args: argparse.Namespace) -> set[str]:
    return {k[len("opt:") :] for k in vars(args) if k.startswith("opt:")}


def write_run(out: Path, res: TrainResult) -> None:
    """Writes agent.npz, log.parquet and summary.json (last, atomically) into `out`, in the
    results store's formats: the summary is the run's `RunSummary` (the store's fields) with
    its ``config``, ``completed`` and ``stopped_by`` (a partial run, stopped by Ctrl-C, says
    ``"completed": false``)."""
    from onlineq.atomic import atomic_write_bytes
    from onlineq.experiments.store import LOG_COLUMNS, write_log

    out.mkdir(parents=True, exist_ok=True)
    res.agent.save(out / "agent.npz")
    write_log(out / "log.parquet", {k: getattr(res, k) for k in LOG_COLUMNS})
    summary = {
        "config": res.config.model_dump(mode="json"),
        **res.summary().model_dump(),
        "completed": res.completed,
        "stopped_by": res.stopped_by,
    }
    atomic_write_bytes(out / "summary.json", json.dumps(summary, indent=2).encode())


def _train(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from onlineq.training import TrialBatch, train

    cfg = train_config(args, args.options)
    out = Path(args.out)
    with tqdm(total=cfg.trials, unit="trial", disable=args.quiet, dynamic_ncols=True) as bar:

        def advance(batch: TrialBatch) -> None:
            bar.update(len(batch))

        res = train(cfg, callback=advance, every=max(1, min(1000, cfg.trials // 100)))
    write_run(out, res)
    if not res.completed:
        print(
            f"interrupted after {res.trials:,} of {cfg.trials:,} trials; wrote the partial run "
            f"to {out} (summary.json: completed = false)",
            file=sys.stderr,
        )
        return 130
    s = res.summary()
    payoff = "n/a (diverged)" if s.final_payoff is None else f"{s.final_payoff:.4f}"
    print(
        f"{cfg.mode} {cfg.rule} eta={cfg.eta} lambda={cfg.lam}: "
        f"mean payoff over the final {s.final_window:,} trials = {payoff}; "
        f"updates = {res.total_updates:,}; wall time = {res.wall_time:.1f} s"
    )
    if res.diverged_at is not None:
        print(f"diverged at trial {res.diverged_at}", file=sys.stderr)
    print(f"wrote {out}/agent.npz, {out}/log.parquet, {out}/summary.json")
    return 0


def _evaluate(args: argparse.Namespace) -> int:
    from onlineq.agent import Agent
    from onlineq.training import evaluate

    world = _world(args.world)
    agent = Agent.load(args.agent)
    ev = evaluate(
        agent,
        rooms=args.rooms,
        max_steps=args.max_steps,
        temperature=args.temperature,
        world=world,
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


def register(sub: Any) -> None:
    """Adds `rooms`, `train` and `evaluate` to the subcommands."""
    p = sub.add_parser("rooms", help="draw random rooms with the robot's rays (no training)")
    p.add_argument("--n", type=int, default=6, help=f"number of rooms (1 to {MAX_ROOMS_DRAWN})")
    p.add_argument("--seed", type=int, default=0, help="seed of the room sequence")
    add_world_option(p)
    p.add_argument("--out", default="out/rooms.png", help="PNG file to write")
    p.set_defaults(func=_rooms)

    p = sub.add_parser(
        "train",
        help="train one robot with a progress bar",
        description="Trains one robot. Every setting of TrainConfig and WorldConfig is an "
        "option; --config FILE (TOML or JSON) gives them all, and options override the file.",
    )
    p.add_argument(
        "--config",
        default=None,
        metavar="FILE",
        help="a TrainConfig as TOML (.toml) or JSON; options given here override it",
    )
    add_world_option(p, default=None)
    p.add_argument("--out", default="runs/train", help="directory for agent, log and summary")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    train_opts = add_model_options(
        p.add_argument_group("training (TrainConfig)"), TrainConfig, taken=_FIXED
    )
    taken = [*_FIXED, *(f.lstrip("-") for o in train_opts for f in o.flags)]
    world_opts = add_model_options(
        p.add_argument_group(
            "world (WorldConfig; defaults are the paper world's, --world sets a preset's)"
        ),
        WorldConfig,
        prefix=("world",),
        taken=taken,
    )
    p.set_defaults(func=_train, options=[*train_opts, *world_opts])

    p = sub.add_parser("evaluate", help="test a saved agent without learning")
    p.add_argument("agent", help="agent file (agent.npz) written by train")
    p.add_argument("--rooms", type=int, default=1000, help="number of new rooms")
    p.add_argument("--max-steps", type=int, default=200, help="maximum trial length")
    p.add_argument("--temperature", type=float, default=0.0, help="T (0 = greedy)")
    add_world_option(p)
    p.add_argument("--seed", type=int, default=0, help="seed of the test rooms")
    p.set_defaults(func=_evaluate)
