"""The argument parser every `onlineq` command uses: argparse without prefix matching, errors on
one line in CLI terms, "did you mean" for an unknown option, exit code 2.

Why argparse and a small generator rather than typer, tyro, cyclopts or pydantic-settings' CLI:
see docs/experiments.md, "The command line".
"""

from __future__ import annotations

import argparse
import difflib
import sys
from collections.abc import Callable, Sequence
from typing import Any, NoReturn

from onlineq.config import MAX_TRIALS

__all__ = [
    "CliError",
    "Formatter",
    "Parser",
    "add_backend_options",
    "add_world_option",
    "bounded_int",
    "check_tensorboard",
    "check_workers",
    "nonnegative",
    "parse",
    "positive_int",
    "seed_int",
    "suggest",
]


class CliError(ValueError):
    """Bad input found after parsing (a value out of range, an unreadable file): one line."""


class Formatter(argparse.ArgumentDefaultsHelpFormatter):
    """Help that gives every option's default (``(default: X)``)."""


class Parser(argparse.ArgumentParser):
    """An `argparse.ArgumentParser` that never accepts an option by prefix (``--tri`` is not
    ``--trials``) and reports a usage error as one line (``onlineq train: error: ...``)."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        kwargs.setdefault("allow_abbrev", False)
        kwargs.setdefault("formatter_class", Formatter)
        super().__init__(*args, **kwargs)

    def error(self, message: str) -> NoReturn:
        """Prints ``<prog>: error: <message>`` (argparse's "argument " prefix dropped), exits 2."""
        if message.startswith("argument "):
            message = message[len("argument ") :]
        print(f"{self.prog}: error: {message}", file=sys.stderr)
        raise SystemExit(2)


def positive_int(text: str) -> int:
    """An integer >= 1 (an argparse ``type``)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer >= 1 (got {text!r})") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1 (got {value})")
    return value


MAX_SEED = 2**64 - 1
"""Largest seed of a named random stream (the core's seeds are u64: `onlineq.training`)."""
MAX_EVERY = MAX_TRIALS
"""Largest ``--checkpoint-every`` (`onlineq.config.MAX_TRIALS`: no run is longer)."""
MAX_WORKERS = 1024
"""Most worker processes / Ray CPUs even with ``--force-workers``."""


def bounded_int(low: int, high: int, high_text: str | None = None) -> Callable[[str], int]:
    """An argparse ``type``: an integer in [`low`, `high`] (`high_text` names `high` in the
    message, e.g. ``"2**64 - 1"``); anything else is a one-line error naming the range."""
    top = high_text if high_text is not None else f"{high:,}"

    def convert(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"expected an integer from {low:,} to {top} (got {text[:40]!r})"
            ) from None
        if not low <= value <= high:
            shown = text if len(text) <= 30 else f"{text[:12]}...({len(text)} digits)"
            raise argparse.ArgumentTypeError(f"must be from {low:,} to {top} (got {shown})")
        return value

    convert.__name__ = "integer"
    return convert


seed_int = bounded_int(0, MAX_SEED, "2**64 - 1")
"""An argparse ``type``: a seed, an integer in [0, 2**64 - 1]."""


def name_seeds(text: str) -> tuple[str, int]:
    """``NAME=N``: an experiment's robots per cell (an argparse ``type``; the name is checked
    by the sweep's config)."""
    name, sep, count = text.partition("=")
    if not sep or not name:
        raise argparse.ArgumentTypeError(f"expected NAME=N, e.g. robustness=5 (got {text!r})")
    return name, positive_int(count)


def nonnegative(what: str = "number") -> Callable[[str], float]:
    """An argparse ``type``: a finite number >= 0; `what` names it in messages (``"number of
    seconds"``)."""

    def convert(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a {what} (got {text!r})") from None
        if not 0 <= value < float("inf"):
            raise argparse.ArgumentTypeError(f"must be a finite {what} >= 0 (got {text})")
        return value

    convert.__name__ = what
    return convert


def add_backend_options(p: argparse.ArgumentParser) -> None:
    """``--backend``, ``--workers``, ``--address``, ``--no-progress`` (`sweep`, `reproduce`)."""
    p.add_argument(
        "--backend",
        choices=["local", "ray"],
        default="local",
        help="where runs execute: local processes or Ray tasks",
    )
    p.add_argument(
        "--workers",
        type=bounded_int(1, MAX_WORKERS),
        default=None,
        help="worker processes / Ray CPUs (if omitted: all cores, os.cpu_count()); at most the "
        "cores unless --force-workers (or with --address, a cluster's)",
    )
    p.add_argument(
        "--force-workers",
        action="store_true",
        help=f"allow --workers above the cores (up to {MAX_WORKERS:,})",
    )
    p.add_argument(
        "--address",
        default=None,
        help="Ray cluster address (if omitted: start a private local Ray on "
        "127.0.0.1 without dashboard); the store must be on a shared filesystem",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar")


def check_workers(args: argparse.Namespace) -> None:
    """``--workers`` above the machine's cores is refused (one line, before any work) unless
    ``--force-workers`` or a Ray cluster (``--address``) is given (issue 33: ``--workers
    100000`` started a process per run, 1.8 GB for 12 runs)."""
    import os

    cores = os.cpu_count() or 1
    n = getattr(args, "workers", None)
    if n is None or n <= cores or args.force_workers or getattr(args, "address", None):
        return
    raise CliError(
        f"--workers: must be from 1 to {cores} (the cores of this machine; got {n}); give "
        "--force-workers to start more"
    )


def add_world_option(p: argparse.ArgumentParser, default: str | None = "paper") -> None:
    """``--world NAME``: a named world preset (`onlineq.config.world_from`)."""
    extra = "" if default is not None else " (if omitted: the config file's, else the default)"
    p.add_argument(
        "--world",
        default=default,
        metavar="NAME",
        help=f"a named world preset of onlineq.config.world_from (e.g. paper, circle){extra}",
    )


def add_agent_world_option(p: argparse.ArgumentParser) -> None:
    """``--world NAME`` of `evaluate` and `watch`: if omitted, the agent's own world."""
    p.add_argument(
        "--world",
        default=None,
        metavar="NAME",
        help="a named world preset of onlineq.config.world_from (e.g. paper, circle); if "
        "omitted: the world the agent was trained in (its run record), else paper",
    )


def check_tensorboard(enabled: bool) -> None:
    """``--tensorboard`` given without tensorboardX installed: `CliError` saying how to install
    it, before any work."""
    if enabled:
        from onlineq.metrics import TensorBoardMissingError, tensorboard_writer_class

        try:
            tensorboard_writer_class()
        except TensorBoardMissingError as e:
            raise CliError(f"--tensorboard: {e}") from None


RENAMED = {"lam": "lambda", "n_hidden": "hidden"}
"""Fields whose option has another name (`onlineq.cli.options.RENAMES`, which reads this)."""


def _options(parser: argparse.ArgumentParser) -> list[str]:
    return [s for a in parser._actions for s in a.option_strings if s.startswith("--")]


def suggest(unknown: str, parser: argparse.ArgumentParser) -> str:
    """``unknown option --tri (did you mean --trials?)``, or without the suggestion: a known
    alias first (``--lr`` is ``--eta``, `onlineq.config_errors.FIELD_ALIASES`), else the closest
    option, else an option it is a prefix of."""
    from onlineq.config_errors import FIELD_ALIASES

    name = unknown.split("=", 1)[0]
    known = _options(parser)
    alias = FIELD_ALIASES.get(name.lstrip("-").replace("-", "_"))
    if alias is not None:
        flags = [o for o in known if o.lstrip("-").replace("-", "_") == alias]
        flags += [o for o in known if o == "--" + RENAMED.get(alias, alias).replace("_", "-")]
        if flags:
            return f"unknown option {name} (did you mean {flags[-1]}?)"
    close = difflib.get_close_matches(name, known, n=1, cutoff=0.6)
    if not close:  # a prefix is not accepted, but it is a good hint
        close = [o for o in _options(parser) if o.startswith(name)][:1]
    hint = f" (did you mean {close[0]}?)" if close else ""
    return f"unknown option {name}{hint}"


def _subparser(parser: argparse.ArgumentParser, command: str | None) -> argparse.ArgumentParser:
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction) and command in action.choices:
            return action.choices[command]  # type: ignore[no-any-return]
    return parser


def parse(parser: argparse.ArgumentParser, argv: Sequence[str] | None) -> argparse.Namespace:
    """Parses `argv`; an unknown option or argument is a one-line error with a suggestion."""
    args, extra = parser.parse_known_args(argv)
    if extra:
        sub = _subparser(parser, getattr(args, "command", None))
        options = [e for e in extra if e.startswith("-")]
        if options:
            sub.error(suggest(options[0], sub))
        sub.error(f"unexpected argument {extra[0]!r}")
    return args
