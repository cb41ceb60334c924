"""The docs' code references stay valid: every `` `path::Item::fn` `` reference in docs/*.md and the
README names a file that exists and items that are defined in it; in the pages that use only
repository paths (docs/algorithms.md, docs/api.md, the README) every file path exists too (other
pages also write crate-relative paths such as ``tests/world_props.rs``).

A reference is a backticked repository path of a Rust or Python file, optionally followed by
``::`` and item names: ``crates/onlineq-core/src/learn/online.rs::Fig1::step`` is the function
`step` inside an ``impl Fig1`` (or ``impl Trait for Fig1``) block of online.rs;
``python/onlineq/config.py::check_learner_options`` a ``def`` or ``class`` at any level. The items
are found with regular expressions over the source text (a definition line), not by compiling it.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = sorted([*ROOT.glob("docs/*.md"), ROOT / "README.md"])
REPO_PATHS = {"algorithms.md", "api.md", "README.md"}
"""Pages whose every file path is a repository path (the others also write crate-relative ones)."""

REFERENCE = re.compile(
    r"`((?:crates|python|tests|examples|scripts)/[\w./-]+\.(?:rs|py))((?:::\w+)*)`"
)
"""A backticked path of a .rs/.py file, and its ``::item`` chain (possibly empty)."""

_RUST_ITEM = (
    r"^\s*(?:pub(?:\([\w:]+\))?\s+)?(?:const\s+|unsafe\s+|async\s+)*"
    r"(?:fn|struct|enum|trait|const|static|type|mod|macro_rules!)\s+{name}\b"
)
_PY_ITEM = r"^\s*(?:async\s+)?(?:def|class)\s+{name}\b|^{name}\s*[:=]"


def references(text: str) -> list[tuple[str, list[str]]]:
    """(path, [item, ...]) of every reference in `text`."""
    return [(m[1], [p for p in m[2].split("::") if p]) for m in REFERENCE.finditer(text)]


def _impl_blocks(src: str, type_name: str) -> list[str]:
    """The bodies of the ``impl`` blocks of `type_name` (each up to the next top-level item)."""
    starts = [
        m.start()
        for m in re.finditer(rf"^impl\b[^\n{{]*\b{type_name}\b[^\n{{]*\{{", src, re.MULTILINE)
    ]
    tops = [m.start() for m in re.finditer(r"^\S", src, re.MULTILINE)]
    blocks = []
    for s in starts:
        end = next((t for t in tops if t > s), len(src))
        blocks.append(src[s:end])
    return blocks


def missing(path: str, items: list[str], root: Path = ROOT) -> str | None:
    """Why the reference is broken, or None if the file and every item exist."""
    file = root / path
    if not file.is_file():
        return f"{path}: no such file"
    if not items:
        return None
    src = file.read_text("utf-8")
    if path.endswith(".py"):
        for name in items:
            if not re.search(_PY_ITEM.format(name=name), src, re.MULTILINE):
                return f"{path}: no def/class {name}"
        return None
    *types, name = items
    if not types:
        ok = re.search(_RUST_ITEM.format(name=name), src, re.MULTILINE)
        return None if ok else f"{path}: no item {name}"
    owner = types[-1]
    defined = re.search(_RUST_ITEM.format(name=owner), src, re.MULTILINE)
    blocks = _impl_blocks(src, owner)
    if not defined and not blocks:
        return f"{path}: no type {owner}"
    body = "\n".join(blocks) if blocks else src
    if re.search(_RUST_ITEM.format(name=name), body, re.MULTILINE):
        return None
    if not blocks and re.search(rf"^\s*(?:pub\s+)?{name}\s*[:,({{]", src, re.MULTILINE):
        return None  # an enum variant or a field
    return f"{path}: {owner} has no {name}"


@pytest.mark.parametrize("doc", DOCS, ids=lambda p: p.name)
def test_every_code_reference_names_an_existing_file_and_item(doc: Path) -> None:
    broken = [
        f"{doc.name}: `{path}{''.join('::' + i for i in items)}`: {why}"
        for path, items in references(doc.read_text("utf-8"))
        if (items or doc.name in REPO_PATHS) and (why := missing(path, items)) is not None
    ]
    assert not broken, "\n".join(broken)


def test_algorithms_md_gives_function_references() -> None:
    refs = references((ROOT / "docs" / "algorithms.md").read_text("utf-8"))
    with_items = {f"{p}::{'::'.join(i)}" for p, i in refs if i}
    assert len(with_items) >= 40
    for ref in (
        "crates/onlineq-core/src/learn/online.rs::Fig1::step",
        "crates/onlineq-core/src/learn/online.rs::Fig2::update",
        "crates/onlineq-core/src/learn/replay.rs::Replay::end",
        "crates/onlineq-core/src/learn/agent.rs::Agent::select",
    ):
        assert ref in with_items
    assert "file:line" not in (ROOT / "docs" / "algorithms.md").read_text("utf-8")


def test_the_check_catches_broken_references(tmp_path: Path) -> None:
    rs = tmp_path / "crates" / "x.rs"
    rs.parent.mkdir()
    rs.write_text(
        "pub struct Fig1 {\n    e: Vec<f64>,\n}\n\n"
        "impl Fig1 {\n    pub(crate) fn step(&self) {}\n}\n\n"
        "fn free() {}\n\nimpl Other {\n    fn lonely() {}\n}\n"
    )
    py = tmp_path / "python" / "m.py"
    py.parent.mkdir()
    py.write_text("class A:\n    def method(self):\n        pass\n\n\ndef f():\n    pass\n")
    ok = [
        ("crates/x.rs", ["Fig1", "step"]),
        ("crates/x.rs", ["free"]),
        ("crates/x.rs", []),
        ("python/m.py", ["f"]),
        ("python/m.py", ["A", "method"]),
    ]
    for path, items in ok:
        assert missing(path, items, tmp_path) is None, (path, items)
    bad = [
        ("crates/y.rs", []),
        ("crates/x.rs", ["Fig1", "lonely"]),  # a method of another impl
        ("crates/x.rs", ["Fig2", "step"]),
        ("crates/x.rs", ["gone"]),
        ("python/m.py", ["g"]),
    ]
    for path, items in bad:
        assert missing(path, items, tmp_path) is not None, (path, items)
    assert references("see `crates/x.rs::Fig1::step` and `python/m.py`") == [
        ("crates/x.rs", ["Fig1", "step"]),
        ("python/m.py", []),
    ]
