"""Command-line options generated from the pydantic models: every scalar field of `TrainConfig`
and `WorldConfig` is an option of `onlineq train`, with the field's description, limits and
default in its help. A field added to a model appears as an option with no edit here.

- Names: ``--<field-with-dashes>``; `RENAMES` gives the user-facing names of a few fields
  (``--lambda`` for ``lam``, ``--hidden`` for ``n_hidden``; the field names stay as aliases). A
  world field whose name is taken (by a `TrainConfig` field or a fixed option) is
  ``--world-<field>``.
- Types: numbers, strings, flags (``--x`` / ``--no-x``), choices (`Literal`), optional values
  (``none`` for None) and lists of numbers (``--ray-angles-deg -30 0 30``). Nested models
  (`obstacles`, `coding`) are set in a config file (``--config run.toml``).
- A config file (TOML or JSON) gives a `TrainConfig` as a mapping (``world`` a preset name or a
  table); options given on the command line override it.
- `validation_message` turns a pydantic `ValidationError` into one line in CLI terms
  (``--lambda: must be <= 1 (got 1.5)``).
"""

from __future__ import annotations

import argparse
import re
import sys
import types
import typing
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal, Union

from pydantic import BaseModel, ValidationError

from onlineq.config_errors import error_text, field_limits, suggest_choice

from .parser import RENAMED, CliError

__all__ = [
    "RENAMES",
    "FieldOption",
    "add_model_options",
    "field_options",
    "load_config_file",
    "model_data",
    "validation_message",
]

RENAMES: dict[str, str] = RENAMED
"""Field -> option name where the field's own name is not the user-facing one."""

_PREFIX = "opt:"
"""Prefix of the argparse `dest` of every generated option (the field path follows)."""


@dataclass(frozen=True)
class FieldOption:
    """One generated option: the field's path in the model (``("world", "max_steps")``) and its
    option strings (the first is its name in messages)."""

    path: tuple[str, ...]
    flags: tuple[str, ...]

    @property
    def dest(self) -> str:
        """The argparse destination holding the value."""
        return _PREFIX + ".".join(self.path)


def _strip(annotation: Any) -> Any:
    while typing.get_origin(annotation) is typing.Annotated:
        annotation = typing.get_args(annotation)[0]
    return annotation


def _optional(annotation: Any) -> tuple[Any, bool]:
    """(the annotation without None, whether None is allowed)."""
    annotation = _strip(annotation)
    if typing.get_origin(annotation) in (Union, types.UnionType):
        args = [a for a in typing.get_args(annotation) if a is not type(None)]
        if len(args) == 1 and len(args) < len(typing.get_args(annotation)):
            return _strip(args[0]), True
    return annotation, False


def _scalar(kind: Any, text: str) -> Any:
    if kind is bool:
        low = text.lower()
        if low in ("true", "1", "yes"):
            return True
        if low in ("false", "0", "no"):
            return False
        raise argparse.ArgumentTypeError(f"expected true or false (got {text!r})")
    if kind is int:
        try:
            return int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer (got {text!r})") from None
    if kind is float:
        try:
            return float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a number (got {text!r})") from None
    return text


def _converter(kind: Any, nullable: bool) -> Any:
    def convert(text: str) -> Any:
        if nullable and text.lower() == "none":
            return None
        return _scalar(kind, text)

    convert.__name__ = getattr(kind, "__name__", "value")
    return convert


def _limits(field: Any) -> str:
    return field_limits(field)


def _default_text(value: Any) -> str:
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, list):
        return " ".join(f"{v:g}" if isinstance(v, float) else str(v) for v in value)
    if isinstance(value, float):
        return f"{value:g}"
    return "none" if value is None else str(value)


def _choice(name: str, choices: list[Any]) -> Any:
    """A choice option's converter: a name (case-insensitive) of `choices`, or an error with a
    "did you mean" (``--rule sarsa``: mcql, SARSA's name in the paper)."""

    def convert(text: str) -> Any:
        low = text.lower()
        if low in choices:
            return low
        known = ", ".join(str(c) for c in choices)
        hint = suggest_choice(name, text, [str(c) for c in choices])
        raise argparse.ArgumentTypeError(f"invalid choice {text!r} (choose from {known}){hint}")

    convert.__name__ = "choice"
    return convert


def _argument(name: str, field: Any) -> dict[str, Any] | None:
    """argparse keyword arguments for a field, or None for one set only in a config file."""
    kind, nullable = _optional(field.annotation)
    origin = typing.get_origin(kind)
    if isinstance(kind, type) and issubclass(kind, BaseModel):
        return None
    if origin is Literal:
        choices = list(typing.get_args(kind))
        return {"type": _choice(name, choices), "choices": choices}
    if origin is list:
        (item,) = typing.get_args(kind) or (str,)
        item = _strip(item)
        if item not in (int, float, str):
            return None
        return {"type": _converter(item, False), "nargs": "+", "metavar": item.__name__.upper()}
    if kind is bool and not nullable:
        return {"action": argparse.BooleanOptionalAction}
    if kind in (int, float, str):
        metavar = {int: "INT", float: "NUMBER", str: "TEXT"}[kind]
        return {"type": _converter(kind, nullable), "metavar": metavar}
    return None


def field_options(
    model: type[BaseModel], prefix: tuple[str, ...] = (), taken: Iterable[str] = ()
) -> list[tuple[FieldOption, Any, dict[str, Any]]]:
    """(option, field, argparse kwargs) for every field of `model` that a command line can set."""
    used = set(taken)
    out = []
    for name, field in model.model_fields.items():
        kwargs = _argument(name, field)
        if kwargs is None:
            continue
        base = RENAMES.get(name, name).replace("_", "-")
        if base in used and prefix:
            base = f"{prefix[-1]}-{base}"
        flags = [f"--{base}"]
        if name in RENAMES:
            flags.append(f"--{name.replace('_', '-')}")
        used.add(base)
        out.append((FieldOption((*prefix, name), tuple(flags)), field, kwargs))
    return out


def add_model_options(
    group: Any, model: type[BaseModel], prefix: tuple[str, ...] = (), taken: Iterable[str] = ()
) -> list[FieldOption]:
    """Adds the options of `model`'s fields to an argparse parser or group; returns them."""
    made = []
    for opt, field, kwargs in field_options(model, prefix, taken):
        default = field.get_default(call_default_factory=True)
        description = (field.description or opt.path[-1].replace("_", " ")).replace("%", "%%")
        limits = _limits(field)
        text = f"{description}{f' ({limits})' if limits else ''}"
        text += f" (default: {_default_text(default)})".replace("%", "%%")
        group.add_argument(
            *opt.flags, dest=opt.dest, default=argparse.SUPPRESS, help=text, **kwargs
        )
        made.append(opt)
    return made


def model_data(args: argparse.Namespace) -> dict[str, Any]:
    """The values of the generated options given on the command line, as a nested dict."""
    out: dict[str, Any] = {}
    for dest, value in vars(args).items():
        if not dest.startswith(_PREFIX):
            continue
        *path, leaf = dest[len(_PREFIX) :].split(".")
        target = out
        for p in path:
            target = target.setdefault(p, {})
        target[leaf] = value
    return out


MAX_CONFIG_BYTES = 16 << 20
"""Largest config file read (a sweep of many explicit cells is a few MiB at most)."""


def load_config_file(path: str | Path) -> dict[str, Any]:
    """A mapping from a TOML (``.toml``) or JSON file; `CliError` naming the file otherwise.

    Only a regular file is read (a FIFO or a device is refused, never waited on), of at most
    `MAX_CONFIG_BYTES`, nested at most `onlineq.safe_read.MAX_JSON_DEPTH` deep.
    """
    from onlineq.safe_read import FileReadError, check_depth, loads_json, read_bytes

    path = Path(path)
    try:
        raw = read_bytes(path, MAX_CONFIG_BYTES, follow=True)
        if path.suffix.lower() != ".toml":
            data = loads_json(raw, str(path))
        else:
            data = check_depth(_toml(path, raw), str(path))
    except FileReadError as e:
        raise CliError(str(e)) from None
    if not isinstance(data, dict):
        raise CliError(f"{path}: expected a table / object of settings at the top level")
    return data


def _toml(path: Path, raw: bytes) -> Any:
    if sys.version_info >= (3, 11):
        import tomllib
    else:  # pragma: no cover - Python 3.10
        import tomli as tomllib
    from onlineq.safe_read import MAX_JSON_DEPTH

    try:
        return tomllib.loads(raw.decode("utf-8"))
    except UnicodeDecodeError as e:
        raise CliError(f"{path}: not valid TOML ({e})") from None
    except tomllib.TOMLDecodeError as e:
        raise CliError(f"{path}: not valid TOML ({e})") from None
    except RecursionError:
        raise CliError(f"{path}: nested more than {MAX_JSON_DEPTH} levels deep") from None
    except ValueError:  # an integer of more than sys.get_int_max_str_digits() digits
        raise CliError(
            f"{path}: not valid TOML (an integer of more than {sys.get_int_max_str_digits():,} "
            "digits)"
        ) from None


def _rename_fields(text: str, names: dict[tuple[str, ...], str]) -> str:
    """Field names in a validator's message as their options (``n_hidden =`` -> ``--hidden =``)."""
    for path, option in names.items():
        leaf = path[-1]
        if "_" in leaf or leaf in RENAMES:
            text = re.sub(rf"(?<![\w.-]){re.escape(leaf)}\b", option, text)
    return text


def validation_message(
    error: ValidationError,
    names: dict[tuple[str, ...], str] | None = None,
    where: str = "",
    rename: dict[tuple[str, ...], str] | None = None,
) -> str:
    """One line for a pydantic error: ``--lambda: must be <= 1 (got 1.5)``.

    `names` maps field paths to option names (paths without one are dotted, ``world.obstacles``);
    `where` prefixes the dotted paths (e.g. a config file's name); `rename` (default: `names`)
    maps the fields that validators' messages name to their options.
    """
    names = names or {}
    model = getattr(error, "_model", None)  # a ConfigError knows its model (limits, names)
    parts = []
    for err in error.errors(include_url=False):
        loc = tuple(str(p) for p in err["loc"])
        if loc in names:
            label = names[loc]
        elif loc:
            label = f"{where}{'.'.join(loc)}"
        else:
            label = where.rstrip(": .")
        msg = error_text(err, model)
        msg = _rename_fields(msg, names if rename is None else rename)
        parts.append(f"{label}: {msg}" if label else msg)
    return "; ".join(parts)
