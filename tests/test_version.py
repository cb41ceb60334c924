"""One version story: the workspace's Cargo.toml sets the version (maturin gives it to the
package), and `onlineq --version`, `onlineq.__version__`, the extension's ``__version__``, the
docs' "This is onlineq X.Y" and the deprecations' "goes in onlineq X.Y" all agree with it."""

from __future__ import annotations

import re
import sys
from pathlib import Path

import pytest

import onlineq
from onlineq import _core
from onlineq.cli import main

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

ROOT = Path(__file__).resolve().parents[1]
VERSION = tomllib.loads((ROOT / "Cargo.toml").read_text())["workspace"]["package"]["version"]
MAJOR, MINOR = (int(x) for x in VERSION.split(".")[:2])


def test_the_package_the_extension_and_the_cli_say_the_workspace_version(capsys):
    assert onlineq.__version__ == _core.__version__ == VERSION
    with pytest.raises(SystemExit) as e:
        main(["--version"])
    assert e.value.code == 0 and capsys.readouterr().out.strip() == f"onlineq {VERSION}"


def test_the_docs_name_this_version():
    """Every "This is onlineq X.Y" of the README and docs is this release."""
    pages = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
    named = {
        (page.name, m[1])
        for page in pages
        for m in re.finditer(r"This is onlineq (\d+\.\d+)", page.read_text("utf-8"))
    }
    assert {"api.md", "installing.md"} <= {name for name, _ in named}
    assert {v for _, v in named} == {f"{MAJOR}.{MINOR}"}


def test_deprecated_names_go_in_the_next_release():
    """A deprecation that names the release removing it names the next one."""
    said = {
        m[1]
        for path in (ROOT / "python" / "onlineq").rglob("*.py")
        for m in re.finditer(r"goes? in onlineq (\d+\.\d+)", path.read_text("utf-8"))
    }
    assert said == {f"{MAJOR}.{MINOR + 1}"}
