"""`onlineq rooms`, `train` and `evaluate`: one robot at a time.

`train`'s options are generated from `TrainConfig` and `WorldConfig` (`options`): every scalar
field is an option, so a new field is an option with no edit here. ``--config run.toml`` (or
``.json``) gives a whole config; options on the command line override it.

# References
Rummery & Niranjan (1994), §5.1-§5.4 (the robot world, training, testing on new rooms).
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import re
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

from pydantic import ValidationError

from onlineq.config import TrainConfig, WorldConfig
from onlineq.frozen import FROZEN_TEST_ROOMS
from onlineq.training import MAX_EVAL_ROOMS

if TYPE_CHECKING:
    from onlineq.training import TrainResult

from .options import (
    FieldOption,
    add_model_options,
    load_config_file,
    model_data,
    validation_message,
)
from .parser import (
    MAX_EVERY,
    CliError,
    add_agent_world_option,
    add_world_option,
    bounded_int,
    check_tensorboard,
    nonnegative,
    positive_int,
    seed_int,
)
from .paths import check_out_dir, check_out_file, check_text, removed_if_failed

__all__ = ["auto_out", "register", "train_config"]

RUNS = Path("runs")
"""Where `train` puts an auto-named run directory (`auto_out`) when no ``--out`` is given."""
MAX_ROOMS_DRAWN = 100
"""Most rooms `rooms` draws in one picture (3 columns of 320 px each: a 3,400-px high image)."""

_FIXED = (
    "config",
    "world",
    "out",
    "no-progress",
    "quiet",
    "force",
    "resume",
    "checkpoint-every",
    "tensorboard",
    "test-rooms",
)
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
        hint = re.search(r"; did you mean .+$", str(e))
        raise CliError(
            f"--world: unknown world preset {name!r}; known: {known[1]}{hint[0] if hint else ''}"
        ) from None


def _rooms(args: argparse.Namespace) -> int:
    from onlineq.atomic import atomic_write
    from onlineq.render import rooms_figure

    if not 1 <= args.n <= MAX_ROOMS_DRAWN:
        raise CliError(f"--n: must be between 1 and {MAX_ROOMS_DRAWN} (got {args.n})")
    world = _world(args.world)
    out = check_out_file(args.out, "--out")
    with removed_if_failed(out.parent):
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
        data = _run_config(load_config_file(args.config))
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


def _run_config(data: dict[str, Any]) -> dict[str, Any]:
    """A config file's settings; of a run's ``summary.json`` (its ``config`` beside the run's
    measures and ``completed``), that run's config, so ``--config runs/a/summary.json`` runs it
    again as ``--config runs/a/config.toml`` does."""
    cfg = data.get("config")
    if isinstance(cfg, dict) and "completed" in data and "final_payoff" in data:
        return dict(cfg)
    return data


def _given(args: argparse.Namespace) -> set[str]:
    return {k[len("opt:") :] for k in vars(args) if k.startswith("opt:")}


def _resume_config(args: argparse.Namespace, resume: TrainResult) -> TrainConfig:
    """The config of ``--resume``: the run's own, with ``--trials`` if given; any other config
    option is refused (it would not continue the same run)."""
    given = sorted(_given(args) - {"trials"})
    if given or args.config is not None or args.world is not None:
        flags = {o.dest[len("opt:") :]: o.flags[0] for o in args.options}
        named = [flags.get(g, g) for g in given]
        named += [f for f, v in (("--config", args.config), ("--world", args.world)) if v]
        raise CliError(
            f"--resume: continues the run with its own config; only --trials may be given "
            f"(got {', '.join(named)})"
        )
    trials = model_data(args).get("trials", resume.config.trials)
    if trials == resume.trials:
        raise CliError(
            f"--resume: the run in {args.resume} is complete ({trials:,} trials); give a larger "
            "--trials to extend it"
        )
    if trials < resume.trials:
        raise CliError(
            f"--trials: the run in {args.resume} has {resume.trials:,} trials already (got "
            f"{trials:,})"
        )
    try:
        return resume.config.model_copy(update={"trials": trials})
    except ValidationError as e:  # pragma: no cover - trials was validated as an option
        raise CliError(validation_message(e)) from None


def _prepare(args: argparse.Namespace) -> tuple[TrainConfig, Path, TrainResult | None]:
    """(config, run directory, run to continue): every check before a trial runs."""
    from .rundir import check_run_files, existing_run, read_run

    if args.resume is not None:
        if args.out is not None or args.force:
            raise CliError("--resume DIR: continues the run in DIR; give neither --out nor --force")
        out = check_out_dir(args.resume, "--resume")
        resume = read_run(out)
        return _resume_config(args, resume), out, resume
    cfg = train_config(args, args.options)
    out = check_out_dir(args.out if args.out is not None else auto_out(cfg), "--out")
    if not args.force:
        check_run_files(out)  # with --force they are removed (the entries, never a target)
    found = existing_run(out)
    if found and not args.force:
        raise CliError(
            f"--out {out}: holds a run already ({', '.join(found)}); continue it with --resume "
            f"{out}, replace it with --force, or give another --out"
        )
    return cfg, out, None


def auto_out(cfg: TrainConfig, now: datetime.datetime | None = None) -> Path:
    """The run directory of a `train` given no ``--out``: ``runs/<rule>_<mode>__<seed>__<time>``
    (cleanrl's ``env__exp__seed__time``; the time local, ``YYYYmmdd-HHMMSS``), with ``-2``,
    ``-3``, ... added if that name is taken (two runs started in the same second)."""
    stamp = (now or datetime.datetime.now()).strftime("%Y%m%d-%H%M%S")
    base = RUNS / f"{cfg.rule}_{cfg.mode}__{cfg.seed}__{stamp}"
    out, k = base, 1
    while os.path.lexists(out):
        k += 1
        out = base.with_name(f"{base.name}-{k}")
    return out


def _tensorboard_on(args: argparse.Namespace, out: Path, resume: TrainResult | None) -> bool:
    """``--tensorboard``, or a resumed run that wrote event files already (its stream goes on)."""
    from onlineq.metrics import event_files

    from .rundir import TENSORBOARD

    return bool(args.tensorboard or (resume is not None and event_files(out / TENSORBOARD)))


def _writers(
    args: argparse.Namespace, cfg: TrainConfig, out: Path, resume: TrainResult | None, every: int
) -> list[Any]:
    """The live metrics of the run: metrics.csv, and event files with ``--tensorboard`` (or
    where the resumed run has them: the stream continues in one file, `TensorBoard`)."""
    from onlineq.metrics import MetricsCsv, TensorBoard

    from .rundir import METRICS, TENSORBOARD, config_text

    writers: list[Any] = [MetricsCsv(out / METRICS, resume=resume)]
    if _tensorboard_on(args, out, resume):
        writers.append(
            TensorBoard(
                out / TENSORBOARD,
                config=cfg.model_dump(mode="json"),
                config_text=config_text(cfg),
                resume=resume,
                every=every,
            )
        )
    return writers


def _clear(out: Path) -> None:
    """Removes the run files of a run replaced with ``--force`` (nothing else in `out`)."""
    import shutil

    from .rundir import RUN_FILES

    for name in RUN_FILES:
        p = out / name
        if p.is_dir() and not p.is_symlink():
            shutil.rmtree(p)
        elif os.path.lexists(p):
            p.unlink()


def _train(args: argparse.Namespace) -> int:
    cfg, out, resume = _prepare(args)
    check_tensorboard(_tensorboard_on(args, out, resume))  # installed, or one line first
    with removed_if_failed(out):
        try:
            return _train_in(args, cfg, out, resume)
        except OSError:  # a full disk: a new run leaves no part of itself (the store's rule)
            if resume is None:
                _clear(out)
            raise


def _train_in(
    args: argparse.Namespace, cfg: TrainConfig, out: Path, resume: TrainResult | None
) -> int:
    from tqdm import tqdm

    from onlineq.atomic import clean_leftovers
    from onlineq.metrics import chain, close_all
    from onlineq.training import TrialBatch, train

    from .rundir import write_run

    if resume is None and args.force:
        _clear(out)
    out.mkdir(parents=True, exist_ok=True)
    clean_leftovers(out)  # of a checkpoint killed while it was written (issue 33)
    done = 0 if resume is None else resume.trials
    every = max(1, min(1000, cfg.trials // 100))
    writers = _writers(args, cfg, out, resume, every)
    try:
        with tqdm(
            total=cfg.trials, initial=done, unit="trial", disable=args.quiet, dynamic_ncols=True
        ) as bar:

            def advance(batch: TrialBatch) -> None:
                bar.update(len(batch))

            res = train(
                cfg,
                callback=chain([advance, *writers]),
                every=every,
                resume=resume,
                checkpoint=(lambda r: write_run(out, r)) if args.checkpoint_every else None,
                checkpoint_every=args.checkpoint_every,
            )
    finally:
        close_all(writers)
    write_run(out, res)
    if not res.completed:
        print(
            f"interrupted after {res.trials:,} of {cfg.trials:,} trials; wrote the partial run "
            f"to {out} (summary.json: completed = false); continue it with onlineq train "
            f"--resume {out}",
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
    _frozen(args, out, res)
    print(
        f"wrote {out}/agent.npz, {out}/log.parquet, {out}/summary.json, {out}/config.toml, "
        f"{out}/metrics.csv"
    )
    return 0


def _frozen(args: argparse.Namespace, out: Path, res: TrainResult) -> None:
    """The frozen test that ends a complete run (`onlineq.frozen`): printed beside the training
    payoff (its warning, if they disagree, to stderr) and added to summary.json."""
    from onlineq.frozen import frozen_test
    from onlineq.interrupts import call_interruptibly

    from .rundir import write_summary

    if args.test_rooms == 0:
        return
    test = call_interruptibly(frozen_test, res, args.test_rooms)
    first, *warning = test.lines()
    print(first)
    for line in warning:
        print(line, file=sys.stderr)
    write_summary(out, res, test.to_json())


def agent_world(agent: Any, name: str | None) -> tuple[WorldConfig, str]:
    """(the world `evaluate` / `watch` test `agent` in, why): ``--world NAME`` if given
    ("given"), else the agent's own, the world it was trained in ("agent", `Agent.world`), else
    the paper's ("default": an agent file with no run record)."""
    if name is not None:
        return _world(name), "given"
    if agent.world is not None:
        return agent.world, "agent"
    return _world(None), "default"


def _evaluate(args: argparse.Namespace) -> int:
    from onlineq.config import preset_name
    from onlineq.interrupts import call_interruptibly
    from onlineq.training import MAX_EVAL_ROOMS, as_agent, evaluate

    if args.rooms > MAX_EVAL_ROOMS:  # pragma: no cover - bounded by the option's type
        raise CliError(f"--rooms: must be from 1 to {MAX_EVAL_ROOMS:,} (got {args.rooms})")
    agent = as_agent(check_text(args.agent, "agent"))
    world, source = agent_world(agent, args.world)
    test = {
        "rooms": args.rooms,
        "max_steps": args.max_steps,
        "temperature": args.temperature,
        "world": world,
        "seed": args.seed,
    }
    # in a worker thread: the core's loop over the rooms checks no signal (issue 33)
    ev = call_interruptibly(evaluate, agent, **test)
    res = {
        "rooms": ev.rooms,
        "mean_payoff": ev.mean_payoff,
        "goal": ev.goal,
        "crash": ev.crash,
        "timeout": ev.timeout,
        "max_steps": ev.max_steps,
        "temperature": ev.temperature,
        "world": preset_name(world) or "custom",
        "world_source": source,
        "world_config": world.model_dump(mode="json"),
    }
    if args.anatomy:
        from onlineq.anatomy import anatomy, format_anatomy

        a = call_interruptibly(anatomy, agent, **test)  # the same rooms, tested the same way
        res["anatomy"] = a.counts
        print(format_anatomy(a), file=sys.stderr)
    print(json.dumps(res, indent=2))
    return 0


def register(sub: Any) -> None:
    """Adds `rooms`, `train` and `evaluate` to the subcommands."""
    p = sub.add_parser("rooms", help="draw random rooms with the robot's rays (no training)")
    p.add_argument("--n", type=int, default=6, help=f"number of rooms (1 to {MAX_ROOMS_DRAWN})")
    p.add_argument(
        "--seed", type=seed_int, default=0, help="seed of the room sequence (0 to 2**64 - 1)"
    )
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
    p.add_argument(
        "--out",
        default=None,
        help="directory for agent, log, summary, config.toml and metrics.csv (if omitted: a new "
        "runs/<rule>_<mode>__<seed>__<YYYYmmdd-HHMMSS>); one holding a run is refused unless "
        "--force",
    )
    p.add_argument(
        "--no-progress",
        "--quiet",
        dest="quiet",
        action="store_true",
        help="no progress bar (as sweep and reproduce)",
    )
    p.add_argument(
        "--force", action="store_true", help="replace the run in --out (its run files only)"
    )
    p.add_argument(
        "--resume",
        default=None,
        metavar="DIR",
        help="continue the run in DIR (stopped by Ctrl-C or a kill, or complete: then give a "
        "larger --trials) from its agent and log, bit-identical to an uninterrupted run; only "
        "--trials may be given with it",
    )
    p.add_argument(
        "--checkpoint-every",
        type=bounded_int(1, MAX_EVERY),
        default=None,
        metavar="N",
        help="write the run (log, agent, summary; atomically) every N trials, so a kill loses "
        "at most N trials (if omitted: only at the end or on Ctrl-C)",
    )
    p.add_argument(
        "--tensorboard",
        action="store_true",
        help="also write TensorBoard event files to <out>/tensorboard, at step = environment "
        "steps, with the config as hparams and text; a --resume continues them "
        "(pip install 'onlineq[tensorboard]')",
    )
    p.add_argument(
        "--test-rooms",
        type=bounded_int(0, MAX_EVAL_ROOMS),
        default=FROZEN_TEST_ROOMS,
        metavar="N",
        help=f"end a complete run with a frozen test (no learning; greedy and at the final T) in "
        f"N new rooms of its world, printed beside the training payoff and kept in summary.json "
        f"(0 to {MAX_EVAL_ROOMS:,}; 0: none; if omitted: {FROZEN_TEST_ROOMS})",
    )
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
    p.add_argument(
        "--rooms",
        type=bounded_int(1, MAX_EVAL_ROOMS),
        default=1000,
        help=f"number of new rooms (1 to {MAX_EVAL_ROOMS:,})",
    )
    p.add_argument(
        "--max-steps",
        type=positive_int,
        default=None,
        help="maximum trial length (if omitted: the world's time-out)",
    )
    p.add_argument(
        "--temperature", type=nonnegative(), default=0.0, help="Boltzmann T (0 = greedy)"
    )
    add_agent_world_option(p)
    p.add_argument(
        "--seed", type=seed_int, default=0, help="seed of the test rooms (0 to 2**64 - 1)"
    )
    p.add_argument(
        "--anatomy",
        action="store_true",
        help="also classify every failure (onlineq.anatomy, docs/world.md: head-on, unseen "
        "outside the rays' arc or between two rays, loops): its counts join the JSON on "
        "stdout, its Markdown table goes to stderr",
    )
    p.set_defaults(func=_evaluate)
