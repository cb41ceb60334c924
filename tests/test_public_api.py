"""The public API's seams are typed: no `Any` in the signatures of what `onlineq.__all__` exports
(functions, and the public methods and properties of its classes), nor in the stub of
`onlineq._core` (which `mypy.stubtest` checks against the extension in `scripts/test`)."""

from __future__ import annotations

import inspect
import re
import types
from collections.abc import Callable, Iterator
from pathlib import Path

import onlineq

_ANY = re.compile(r"\bAny\b")


def _callables(obj: object, name: str) -> Iterator[tuple[str, Callable[..., object]]]:
    """`obj` if it is a function; a class's own public methods, properties and constructor."""
    if inspect.isclass(obj):
        for key, member in vars(obj).items():
            if key.startswith("_") and key not in ("__init__", "__new__", "__call__"):
                continue
            if isinstance(member, property):
                member = member.fget
            if isinstance(member, (classmethod, staticmethod)):
                member = member.__func__
            if callable(member):
                yield f"{name}.{key}", member
        if "__init__" not in vars(obj):  # dataclasses and pydantic models make their own
            yield f"{name}()", obj
    elif callable(obj):
        yield name, obj


def any_in_signatures(names: dict[str, object]) -> list[str]:
    """`name: signature` of every exported callable whose signature mentions `Any`."""
    found = []
    for name, obj in names.items():
        if isinstance(obj, types.ModuleType):
            continue
        for label, fn in _callables(obj, name):
            try:
                sig = str(inspect.signature(fn))
            except (TypeError, ValueError):  # builtins without a signature
                continue
            if _ANY.search(sig):
                found.append(f"{label}{sig}")
    return found


def test_no_any_in_the_public_signatures() -> None:
    exported = {n: getattr(onlineq, n) for n in onlineq.__all__}
    assert any_in_signatures(exported) == []


def test_the_check_finds_a_planted_any() -> None:
    from typing import Any

    def planted(x: Any) -> int:
        return 0

    class Planted:
        @property
        def value(self) -> dict[str, Any]:
            return {}

    assert any_in_signatures({"planted": planted, "Planted": Planted}) == [
        "planted(x: 'Any') -> 'int'",
        "Planted.value(self) -> 'dict[str, Any]'",
    ]


def test_the_core_stub_has_no_any() -> None:
    stub = Path(onlineq.__file__).with_name("_core.pyi").read_text("utf-8")
    assert not _ANY.search(stub)
    assert "_TrainOutput" in stub and "def train(" in stub  # the file is the stub
