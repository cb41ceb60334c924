"""The `onlineq` command line: a module per command group.

- `train`: `rooms`, `train`, `evaluate` (train's options generated from `TrainConfig` and
  `WorldConfig`, see `options`);
- `experiments`: `sweep`, `plot`, `report`, `reproduce` (experiments from the registry);
- `bench`: `bench`.

`parser` holds the argparse subclass every command uses: no option by prefix, one-line errors,
"did you mean". `onlineq COMMAND --help` lists every option with its default. Bad input exits
with code 2 and one line on stderr, before anything is written.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence

from pydantic import ValidationError

from . import bench, experiments, train, watch
from .options import validation_message
from .parser import CliError, Formatter, Parser, parse

__all__ = ["build_parser", "main"]

COMMAND_GROUPS = (train, experiments, bench, watch)
"""The command modules, each with ``register(subparsers)``, in the order of the help."""


def build_parser() -> Parser:
    """The full argument parser (also used by the docs and the tests)."""
    from onlineq import __version__

    parser = Parser(
        prog="onlineq",
        description="On-line connectionist Q-learning (Rummery & Niranjan 1994).",
        formatter_class=Formatter,
    )
    parser.add_argument("--version", action="version", version=f"onlineq {__version__}")
    sub = parser.add_subparsers(
        dest="command", required=True, metavar="COMMAND", parser_class=Parser
    )
    for group in COMMAND_GROUPS:
        group.register(sub)
    return parser


def _one_line(message: str) -> str:
    """A message on one line (an error's text may quote a multi-line value)."""
    return " ".join(message.split()) if "\n" in message else message


def _fail(command: str, message: str, code: int = 2) -> int:
    print(f"onlineq {command}: error: {message}", file=sys.stderr)
    return code


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the `onlineq` command: 0 on success, 2 on bad input, 1 if runs failed."""
    from onlineq.experiments.runner import SweepError
    from onlineq.experiments.store import StoreError

    args = parse(build_parser(), argv)
    try:
        return int(args.func(args))
    except SweepError as e:
        return _fail(args.command, str(e), 1)
    except ValidationError as e:
        return _fail(args.command, validation_message(e))
    except (CliError, ValueError, StoreError) as e:
        return _fail(args.command, _one_line(str(e)))
    except OSError as e:  # an unusable path: one line, like any bad input
        where = f"{e.filename}: " if e.filename else ""
        return _fail(args.command, f"{where}{e.strerror or e}")
