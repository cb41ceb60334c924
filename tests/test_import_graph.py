"""The import graph of `onlineq` is one-way: config → core → training → store → experiments →
report → CLI, with no circle.

The graph is built with `ast` from the source files: every ``import onlineq...`` / ``from .x
import y`` of a module, at module level and inside functions (imports under ``if TYPE_CHECKING:``
are not run, so they are left out). Importing a submodule also runs its packages' ``__init__``;
those implicit edges are Python's, not the code's, and are not counted.
"""

from __future__ import annotations

import ast
import graphlib
from pathlib import Path

import pytest

import onlineq

ROOT = Path(onlineq.__file__).parent

LAYERS: dict[str, int] = {
    "onlineq.config": 0,
    "onlineq.atomic": 0,
    "onlineq.paper_data": 0,
    "onlineq.reference": 0,
    "onlineq._core": 1,
    "onlineq": 2,
    "onlineq.agent": 2,
    "onlineq.training": 2,
    "onlineq.env": 2,
    "onlineq.plots": 2,
    "onlineq.experiments.registry": 3,
    "onlineq.experiments.stats": 3,
    "onlineq.experiments.sweep": 3,
    "onlineq.experiments.store": 3,
    "onlineq.experiments.run": 3,
    "onlineq.experiments.backends": 3,
    "onlineq.experiments.reaper": 3,
    "onlineq.experiments.runner": 3,
    "onlineq.results": 3,
    "onlineq.experiments": 4,
    "onlineq.report": 5,
    "onlineq.bench": 6,
    "onlineq.cli": 6,
    "onlineq.__main__": 6,
}
"""Layer of each module (the longest matching prefix decides): 0 config, 1 core, 2 training,
3 store (the sweep, the store, running runs), 4 experiments, 5 report, 6 CLI."""

ALLOWED_UPWARD = {("onlineq.experiments", "onlineq.report"), ("onlineq", "onlineq.results")}
"""The upward edges, each a lazy forward (PEP 562 ``__getattr__``): ``onlineq.experiments.
reproduce`` to `onlineq.report.reproduce`, kept for the historical public name, and
``onlineq.results`` after ``import onlineq`` (issue 14)."""


def _module(path: Path) -> str:
    parts = ["onlineq", *path.relative_to(ROOT).with_suffix("").parts]
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _type_checking(node: ast.If) -> bool:
    test = node.test
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def _imports(path: Path, module: str) -> list[tuple[str, bool]]:
    """(imported onlineq module, at module level) for every import run by `path`."""
    tree = ast.parse(path.read_text("utf-8"))
    package = module if path.name == "__init__.py" else module.rsplit(".", 1)[0]
    found: list[tuple[str, bool]] = []

    def visit(node: ast.AST, top: bool) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.If) and _type_checking(child):
                for sub in child.orelse:
                    visit(sub, top)
                continue
            if isinstance(child, ast.Import):
                found.extend((a.name, top) for a in child.names if a.name.startswith("onlineq"))
            elif isinstance(child, ast.ImportFrom):
                base = child.module or ""
                if child.level:
                    anchor = package.split(".")[: len(package.split(".")) - child.level + 1]
                    base = ".".join([*anchor, base] if base else anchor)
                if not base.startswith("onlineq"):
                    continue
                for alias in child.names:  # `from . import x` imports the submodule x
                    sub = f"{base}.{alias.name}"
                    found.append((sub if _is_module(sub) else base, top))
            inner = top and not isinstance(
                child, ast.FunctionDef | ast.AsyncFunctionDef | ast.Lambda
            )
            visit(child, inner)

    visit(tree, True)
    return found


def _is_module(name: str) -> bool:
    rel = Path(*name.split(".")[1:])
    if (ROOT / rel / "__init__.py").is_file():
        return True
    parent = (ROOT / rel).parent  # a source file, or a compiled extension (`_core`) with its stub
    return (
        any(parent.glob(f"{rel.name}.py"))
        or any(parent.glob(f"{rel.name}.*.so"))
        or any(parent.glob(f"{rel.name}.pyi"))
    )


def graph(module_level_only: bool) -> dict[str, set[str]]:
    """module -> the onlineq modules it imports."""
    out: dict[str, set[str]] = {}
    for path in sorted(ROOT.rglob("*.py")):
        mod = _module(path)
        out[mod] = {
            m for m, top in _imports(path, mod) if m != mod and (top or not module_level_only)
        }
    return out


def layer(module: str) -> int:
    """The layer of `module` (its longest prefix in `LAYERS`)."""
    parts = module.split(".")
    for n in range(len(parts), 0, -1):
        if ".".join(parts[:n]) in LAYERS:
            return LAYERS[".".join(parts[:n])]
    raise AssertionError(f"{module}: no layer; add it to LAYERS")


def _cycle(g: dict[str, set[str]]) -> list[str] | None:
    try:
        list(graphlib.TopologicalSorter(g).static_order())
    except graphlib.CycleError as e:
        return list(e.args[1])
    return None


def test_the_graph_is_read_from_the_sources() -> None:
    g = graph(module_level_only=False)
    assert "onlineq.experiments.store" in g["onlineq.experiments.runner"]
    assert "onlineq.experiments.registry" in g["onlineq.experiments.sweep"]
    assert "onlineq.report" in g["onlineq.experiments"]  # the lazy forward is seen
    assert "onlineq.experiments.figure_4" in g["onlineq.experiments"]


@pytest.mark.parametrize("module_level_only", [True, False])
def test_no_import_circles(module_level_only: bool) -> None:
    g = graph(module_level_only)
    for a, b in ALLOWED_UPWARD:
        g[a].discard(b)
    assert _cycle(g) is None, f"import circle: {' -> '.join(_cycle(g) or [])}"


def test_imports_go_one_way_only() -> None:
    wrong = [
        f"{a} (layer {layer(a)}) imports {b} (layer {layer(b)})"
        for a, targets in graph(module_level_only=False).items()
        for b in targets
        if layer(b) > layer(a) and (a, b) not in ALLOWED_UPWARD
    ]
    assert not wrong, "\n".join(wrong)


def test_a_circle_would_be_found() -> None:
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) is not None
    assert _cycle({"a": {"b"}, "b": set()}) is None


def test_the_reference_never_imports_the_core() -> None:
    g = graph(module_level_only=False)
    for mod, targets in g.items():
        if mod.startswith("onlineq.reference"):
            assert not any(t.startswith("onlineq._core") or t == "onlineq" for t in targets), mod
