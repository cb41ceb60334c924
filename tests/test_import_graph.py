"""The import graph of `onlineq` is one-way, with no circle and no exception: the library
(core and config → learners, environments, run loops) below the lab (plots → sweep engine →
analysis → studies → report → reproduce → CLI); the library never imports the lab, and no study
imports another.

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
    # the library: the learners, the world, the environments and their run loops
    "onlineq._core": 0,
    "onlineq.config": 0,
    "onlineq.config_errors": 0,
    "onlineq.atomic": 0,
    "onlineq.interrupts": 0,
    "onlineq.paper_data": 0,
    "onlineq.safe_read": 0,
    "onlineq.reference": 0,
    "onlineq": 2,
    # the lab: the paper's figures, the sweep engine, the analysis, the studies, the report
    "onlineq.plots": 3,
    "onlineq.experiments.sweeps": 4,
    "onlineq.results": 4,
    "onlineq.experiments.analysis": 5,
    "onlineq.experiments.paper": 6,
    "onlineq.experiments.beyond": 6,
    "onlineq.experiments": 7,
    "onlineq.report": 8,
    "onlineq.reproduce": 9,
    "onlineq.bench": 10,
    "onlineq.cli": 10,
    "onlineq.__main__": 10,
}
"""Layer of each module (the longest matching prefix decides). The library: 0 the compiled core
(it imports nothing of onlineq), config (its models built from the core's tables; its one-line
errors, `config_errors`, import nothing of onlineq) and the NumPy
reference, 2 the package and every module of the library (`agent`,
`training`, `env`, `tasks`, `render`, ...). The lab above it: 3 plots, 4 the sweep engine (and
`results`, which reads its store), 5 the analysis, 6 the studies (paper, beyond), 7 the
experiments' face (the registry's one list), 8 the report, 9 `reproduce`, 10 the CLI and bench.
A module imports only its own layer or lower ones; there is no exception. (The deprecated old
names, `onlineq.experiments.moved` and the `__getattr__` forwards of ``reproduce`` and
``results``, are looked up by name with `importlib` on first use, not imported.)"""

LAB = (
    "onlineq.plots",
    "onlineq.experiments",
    "onlineq.results",
    "onlineq.report",
    "onlineq.reproduce",
    "onlineq.bench",
    "onlineq.cli",
    "onlineq.__main__",
)
"""The lab's modules (prefixes): what the library never imports."""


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


def _in(module: str, prefixes: tuple[str, ...]) -> bool:
    return any(module == p or module.startswith(p + ".") for p in prefixes)


def test_the_graph_is_read_from_the_sources() -> None:
    g = graph(module_level_only=False)
    assert "onlineq.experiments.sweeps.store" in g["onlineq.experiments.sweeps.runner"]
    assert "onlineq.experiments.sweeps.registry" in g["onlineq.experiments.sweeps.spec"]
    assert "onlineq.experiments.paper.grid_figures" in g["onlineq.experiments"]
    assert "onlineq.render" in g["onlineq.env"]  # an import inside a function is seen


@pytest.mark.parametrize("module_level_only", [True, False])
def test_no_import_circles(module_level_only: bool) -> None:
    g = graph(module_level_only)
    assert _cycle(g) is None, f"import circle: {' -> '.join(_cycle(g) or [])}"


def test_imports_go_one_way_only() -> None:
    wrong = [
        f"{a} (layer {layer(a)}) imports {b} (layer {layer(b)})"
        for a, targets in graph(module_level_only=False).items()
        for b in targets
        if layer(b) > layer(a)
    ]
    assert not wrong, "\n".join(wrong)


def test_the_library_does_not_import_the_lab() -> None:
    g = graph(module_level_only=False)
    library = [m for m in g if not _in(m, LAB)]
    assert {"onlineq.agent", "onlineq.training", "onlineq.env", "onlineq.tasks"} <= set(library)
    wrong = [f"{m} imports {t}" for m in library for t in sorted(g[m]) if _in(t, LAB)]
    assert not wrong, "\n".join(wrong)


def test_no_study_imports_another_study() -> None:
    studies = ("onlineq.experiments.paper", "onlineq.experiments.beyond")
    g = graph(module_level_only=False)
    assert any(m.startswith("onlineq.experiments.beyond.") for m in g)
    wrong = [
        f"{m} imports {t}"
        for m in g
        if _in(m, studies)
        for t in sorted(g[m])
        if _in(t, studies) and t != m
    ]
    assert not wrong, "\n".join(wrong)


def test_a_circle_would_be_found() -> None:
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) is not None
    assert _cycle({"a": {"b"}, "b": set()}) is None


def test_a_wrong_import_would_be_found() -> None:
    assert layer("onlineq.env") < layer("onlineq.plots")  # the library below the lab
    assert layer("onlineq.experiments.paper.figure_4") > layer("onlineq.experiments.analysis.x")
    assert _in("onlineq.experiments.beyond.robustness", ("onlineq.experiments",))
    assert not _in("onlineq.experimentsx", ("onlineq.experiments",))


def test_the_reference_never_imports_the_core() -> None:
    g = graph(module_level_only=False)
    for mod, targets in g.items():
        if mod.startswith("onlineq.reference"):
            assert not any(t.startswith("onlineq._core") or t == "onlineq" for t in targets), mod
