"""Validation errors of the configs in one line, in Python as on the command line.

A pydantic `ValidationError` prints several lines and a URL per error. The configs of
`onlineq.config` raise `ConfigError` instead: a `ValidationError` (so ``except ValidationError``
and ``.errors()`` work as before) whose text is one line naming, for each error, the field, what
is allowed (its range, its names) and the value given::

    TrainConfig: eta: must be a number (> 0) (got 'fast'); trials: must be an integer
    (>= 1, <= 10,000,000) (got '5000')

A name that is not one of a field's choices gets a "did you mean" (`suggest_choice`): an alias
first (`CHOICE_ALIASES`: ``"sarsa"`` is ``"mcql"``), else the closest name (difflib).
`error_text` is the text of one error, used here and by the command line
(`onlineq.cli.options.validation_message`, which names options instead of fields).
"""

from __future__ import annotations

import difflib
import types
import typing
from collections.abc import Iterable, Mapping, Sequence
from typing import Any, Literal, Union

import annotated_types
from pydantic import BaseModel, ValidationError
from pydantic.fields import FieldInfo

__all__ = [
    "CHOICE_ALIASES",
    "FIELD_ALIASES",
    "ConfigError",
    "OneLineErrors",
    "error_text",
    "field_at",
    "field_limits",
    "models_of",
    "suggest_choice",
    "suggest_field",
]

CHOICE_ALIASES: dict[str, dict[str, tuple[str, str]]] = {
    "rule": {
        "sarsa": ("mcql", "SARSA is the paper's MCQ-L, modified connectionist Q-learning"),
        "sarsa-lambda": ("mcql", "SARSA(λ) is the paper's MCQ-L"),
        "q": ("standard", "Q-learning is the paper's standard rule"),
        "q-learning": ("standard", "Q-learning is the paper's standard rule"),
        "qlearning": ("standard", "Q-learning is the paper's standard rule"),
        "watkins": ("standard", "Watkins' Q-learning is the paper's standard rule"),
        "peng": ("qlambda", "Peng's Q(λ) is the rule qlambda"),
        "expected-sarsa": ("expected", "Expected SARSA is the rule expected"),
        "expected_sarsa": ("expected", "Expected SARSA is the rule expected"),
    },
    "mode": {
        "offline": ("replay", "the off-line mode is replay: a trial's steps replayed at its end"),
    },
}
"""Per choice field, names people use -> (the name onlineq uses, why). Only suggested, never
accepted: a config holds one name for one thing."""

FIELD_ALIASES: dict[str, str] = {
    "lr": "eta",
    "learning_rate": "eta",
    "alpha": "eta",
    "step_size_eta": "eta",
    "lambda": "lam",
    "discount": "gamma",
    "episodes": "trials",
    "hidden": "n_hidden",
    "temperature": "t_start",
}
"""Setting names people use for a field (as in other libraries) -> the field; suggested for an
unknown setting (``lr`` -> ``eta``) and an unknown option (``--lr`` -> ``--eta``)."""


def suggest_field(name: str, fields: Sequence[str]) -> str | None:
    """The field an unknown setting `name` most likely means: an alias (`FIELD_ALIASES`), else
    the closest field name (difflib), else None."""
    key = name.lower().replace("-", "_")
    alias = FIELD_ALIASES.get(key)
    if alias is not None and alias in fields:
        return alias
    close = difflib.get_close_matches(key, list(fields), n=1, cutoff=0.6)
    return close[0] if close else None


def suggest_choice(field: str, value: object, choices: Sequence[str]) -> str:
    """``"; did you mean 'mcql'? (SARSA is ...)"`` for a `value` not in `choices` of `field`, or
    ``""`` when nothing is close."""
    if not isinstance(value, str):
        return ""
    low = value.lower()
    alias = CHOICE_ALIASES.get(field, {}).get(low)
    if alias is not None and alias[0] in choices:
        return f"; did you mean {alias[0]!r}? ({alias[1]})"
    close = difflib.get_close_matches(low, list(choices), n=1, cutoff=0.6)
    return f"; did you mean {close[0]!r}?" if close else ""


def _num(value: Any) -> str:
    return f"{value:,}" if isinstance(value, int) else f"{value:g}"


_OPS = (("gt", ">"), ("ge", ">="), ("lt", "<"), ("le", "<="))


def field_limits(field: FieldInfo) -> str:
    """The limits of a field as text (``">= 1, <= 10,000,000"``), or ``""``."""
    words = []
    for m in field.metadata:
        for attr, op in _OPS:
            if isinstance(m, getattr(annotated_types, attr.capitalize())):
                words.append(f"{op} {_num(getattr(m, attr))}")
    annotation = _strip(field.annotation)
    if typing.get_origin(annotation) in (Union, types.UnionType):
        for arg in typing.get_args(annotation):
            if typing.get_origin(arg) is typing.Annotated:
                for m in typing.get_args(arg)[1:]:
                    for sub in getattr(m, "metadata", ()):
                        for attr, op in _OPS:
                            if hasattr(sub, attr):
                                words.append(f"{op} {_num(getattr(sub, attr))}")
    return ", ".join(words)


def _strip(annotation: Any) -> Any:
    while typing.get_origin(annotation) is typing.Annotated:
        annotation = typing.get_args(annotation)[0]
    return annotation


def models_of(annotation: Any) -> list[type[BaseModel]]:
    """The models an annotation allows (``A | B | None`` -> [A, B])."""
    annotation = _strip(annotation)
    args = typing.get_args(annotation) if typing.get_origin(annotation) else (annotation,)
    if typing.get_origin(annotation) not in (Union, types.UnionType):
        args = (annotation,)
    return [a for a in args if isinstance(a, type) and issubclass(a, BaseModel)]


def field_at(model: type[BaseModel] | None, loc: Iterable[str | int]) -> FieldInfo | None:
    """The field of `model` at an error's location (``("world", "obstacles", "polygons",
    "count_min")``: a discriminated union's tag selects its member), or None."""
    field: FieldInfo | None = None
    current = [model] if model is not None else []
    for part in loc:
        if not current:
            return None
        chosen = [m for m in current if str(part) in m.model_fields]
        if not chosen:  # a union member's tag (the discriminator's value)
            tagged = [m for m in current if _tag(m) == str(part)]
            if not tagged:
                return None
            current = tagged
            continue
        field = chosen[0].model_fields[str(part)]
        current = models_of(field.annotation)
    return field


def _tag(model: type[BaseModel]) -> str | None:
    kind = model.model_fields.get("kind")
    if kind is None:
        return None
    args = typing.get_args(_strip(kind.annotation))
    return str(args[0]) if args else None


def _choices(field: FieldInfo | None) -> tuple[str, ...]:
    if field is None:
        return ()
    kind = _strip(field.annotation)
    if typing.get_origin(kind) is Literal:
        return tuple(str(a) for a in typing.get_args(kind))
    return ()


_MESSAGES = {
    "greater_than": "must be > {gt}",
    "greater_than_equal": "must be >= {ge}",
    "less_than": "must be < {lt}",
    "less_than_equal": "must be <= {le}",
    "extra_forbidden": "unknown setting",
    "missing": "required",
    "too_short": "must have at least {min_length} item(s)",
    "literal_error": "must be one of {expected}",
    "finite_number": "must be a finite number",
}

_TYPES = {
    "float_type": "must be a number",
    "float_parsing": "must be a number",
    "int_type": "must be an integer",
    "int_parsing": "must be an integer",
    "int_from_float": "must be an integer",
    "bool_type": "must be true or false",
    "bool_parsing": "must be true or false",
    "string_type": "must be a name (a string)",
    "list_type": "must be a list",
    "model_type": "must be a table of settings",
    "dict_type": "must be a table of settings",
}
"""Type errors: what the field is, then its limits (`field_limits`)."""


def _got(value: Any) -> str:
    if isinstance(value, str | int | float | bool) or value is None:
        return f" (got {value!r})" if isinstance(value, str) else f" (got {value})"
    return ""


def error_text(err: Mapping[str, Any], model: type[BaseModel] | None = None) -> str:
    """The text of one pydantic error (an item of ``ValidationError.errors()``), without its
    location: what is allowed and the value given; a "did you mean" for an unknown name.
    `model` (the validated model) gives the field's limits for a value of the wrong type."""
    kind = err["type"]
    ctx = {k: (f"{v:g}" if isinstance(v, float) else v) for k, v in err.get("ctx", {}).items()}
    field = field_at(model, err.get("loc", ()))
    if kind in _TYPES:
        limits = field_limits(field) if field is not None else ""
        msg = _TYPES[kind] + (f" ({limits})" if limits else "") + _got(err.get("input"))
    elif kind in _MESSAGES:
        msg = _MESSAGES[kind].format(**ctx)
        msg += _got(err.get("input")) if kind != "extra_forbidden" else _meant(err, model)
        if kind == "literal_error":
            loc = err.get("loc", ())
            name = str(loc[-1]) if loc else ""
            choices = _choices(field) or tuple(
                c.strip(" '") for c in str(ctx.get("expected", "")).replace(" or ", ",").split(",")
            )
            msg += suggest_choice(name, err.get("input"), choices)
    else:
        msg = str(err["msg"])
        msg = msg.removeprefix("Value error, ").removeprefix("Assertion failed, ")
        if kind not in ("value_error", "assertion_error"):
            msg = msg[:1].lower() + msg[1:] + _got(err.get("input"))
    return msg


def _meant(err: Mapping[str, Any], model: type[BaseModel] | None) -> str:
    """``" (did you mean 'eta'?)"`` for an unknown setting, or ``""``."""
    loc = tuple(err.get("loc", ()))
    if model is None or not loc:
        return ""
    if len(loc) == 1:
        parents: list[type[BaseModel]] = [model]
    else:
        parent = field_at(model, loc[:-1])
        parents = models_of(parent.annotation) if parent is not None else []
    fields = [f for m in parents for f in m.model_fields]
    meant = suggest_field(str(loc[-1]), fields)
    return f" (did you mean {meant!r}?)" if meant else ""


class ConfigError(ValidationError):
    """A config's `ValidationError` whose text is one line (see the module); ``.errors()`` is
    pydantic's list."""

    _model: type[BaseModel] | None = None

    def __str__(self) -> str:
        parts = []
        for err in self.errors(include_url=False):
            loc = ".".join(str(p) for p in err["loc"])
            text = error_text(err, self._model)
            parts.append(f"{loc}: {text}" if loc else text)
        return f"{self.title}: " + "; ".join(parts)

    def __repr__(self) -> str:
        return f"ConfigError({str(self)!r})"

    @classmethod
    def of(cls, error: ValidationError, model: type[BaseModel]) -> ConfigError:
        """`error` (raised validating `model`) as a `ConfigError`."""
        if isinstance(error, ConfigError):
            return error
        new = cls.from_exception_data(error.title, error.errors())  # type: ignore[arg-type]
        new._model = model
        return new


class OneLineErrors(BaseModel):
    """A base model whose validation raises `ConfigError` (one line) for pydantic's error."""

    def __init__(self, /, **data: Any) -> None:
        try:
            super().__init__(**data)
        except ConfigError:
            raise
        except ValidationError as e:
            raise ConfigError.of(e, type(self)) from None

    @classmethod
    def model_validate(cls, obj: Any, *args: Any, **kwargs: Any) -> Any:
        """pydantic's `model_validate`, raising `ConfigError`."""
        try:
            return super().model_validate(obj, *args, **kwargs)
        except ConfigError:
            raise
        except ValidationError as e:
            raise ConfigError.of(e, cls) from None
