"""The docs site's strict build catches what it is there to catch: with the project's own
`mkdocs.yml` settings (theme, extensions, mkdocstrings options), a page with a valid API reference
and link builds, and an API reference to a name that does not exist, or a link to a page that does
not exist, fails the build naming it. (`scripts/test` builds the real site with the same
``--strict``.) Each build reads a two-page site in a temporary directory."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

yaml = pytest.importorskip("yaml")
pytest.importorskip("mkdocstrings_handlers.python", reason="the docs extra: pip install '.[docs]'")

ROOT = Path(__file__).resolve().parents[1]


class _PyName(str):
    """A ``!!python/name:`` value of mkdocs.yml (the mermaid fence's format function), kept as
    its dotted name and written back with its tag."""


class _Loader(yaml.SafeLoader):
    pass


class _Dumper(yaml.SafeDumper):
    pass


_Loader.add_multi_constructor(
    "tag:yaml.org,2002:python/name:", lambda _l, suffix, _n: _PyName(suffix)
)
_Dumper.add_representer(
    _PyName, lambda d, v: d.represent_scalar(f"tag:yaml.org,2002:python/name:{v}", "")
)


def config() -> dict:
    return yaml.load((ROOT / "mkdocs.yml").read_text(), Loader=_Loader)


def build(tmp_path: Path, index: str) -> subprocess.CompletedProcess[str]:
    """Builds a site of `index` and one other page with the project's settings, strictly."""
    docs = tmp_path / "docs"
    docs.mkdir()
    (docs / "index.md").write_text(index)
    (docs / "other.md").write_text("# Other\n")
    cfg = config()
    cfg.update(docs_dir=str(docs), site_dir=str(tmp_path / "site"))
    cfg["nav"] = [{"Home": "index.md"}, {"Other": "other.md"}]
    handler = cfg["plugins"][1]["mkdocstrings"]["handlers"]["python"]
    handler["paths"] = [str(ROOT / "python")]
    # an extension given as a file is found relative to mkdocs.yml: point it at the project's
    handler["options"]["extensions"] = [
        {str(ROOT / k) if ".py:" in k else k: v for k, v in e.items()} if isinstance(e, dict) else e
        for e in handler["options"]["extensions"]
    ]
    (tmp_path / "mkdocs.yml").write_text(yaml.dump(cfg, Dumper=_Dumper))
    env = {**os.environ, "NO_MKDOCS_2_WARNING": "1"}
    return subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "-f", str(tmp_path / "mkdocs.yml")],
        capture_output=True,
        text=True,
        cwd=ROOT,
        env=env,
    )


def test_the_config_is_strict_and_reads_the_package_statically():
    cfg = config()
    assert cfg["strict"] is True and cfg["docs_dir"] == "docs"
    assert cfg["theme"]["font"] is False  # no web fonts fetched by a reader's browser
    handler = cfg["plugins"][1]["mkdocstrings"]["handlers"]["python"]
    assert handler["paths"] == ["python"]
    # every guide page is in the nav (strict mode also fails on a page left out)
    nav = str(cfg["nav"])
    assert all(p.name in nav for p in (ROOT / "docs").glob("*.md"))


def test_a_valid_reference_and_link_build(tmp_path):
    r = build(tmp_path, "# Home\n\nSee [other](other.md).\n\n::: onlineq.world_from\n")
    assert r.returncode == 0, r.stderr
    html = (tmp_path / "site" / "index.html").read_text()
    assert 'id="onlineq.world_from"' in html and "A WorldConfig from a name" in html


def test_mermaid_doctests_and_pydantic_fields_render(tmp_path):
    """A ```mermaid block becomes Material's diagram element (not code), a module's doctest an
    example code block (not a triple blockquote), and a pydantic model lists its fields."""
    page = (
        "# Home\n\n```mermaid\nflowchart LR\n  A --> B\n```\n\n::: onlineq\n"
        "    options:\n      members: false\n\n::: onlineq.config.TrainConfig\n"
    )
    r = build(tmp_path, page)
    assert r.returncode == 0, r.stderr
    html = (tmp_path / "site" / "index.html").read_text()
    assert '<pre class="mermaid"><code>flowchart LR' in html
    assert "<blockquote>" not in html and "&gt;&gt;&gt;" in html  # the doctest, as code
    for field in ("eta", "lam", "gamma", "trials", "n_hidden"):
        assert f'id="onlineq.config.TrainConfig.{field}"' in html, field
    assert "learning rate eta" in html  # a field's description


def test_an_api_reference_to_a_missing_name_fails(tmp_path):
    r = build(tmp_path, "# Home\n\n::: onlineq.no_such_function\n")
    assert r.returncode != 0 and "onlineq.no_such_function" in r.stderr


def test_a_link_to_a_missing_page_fails(tmp_path):
    r = build(tmp_path, "# Home\n\nSee [gone](no-such-page.md).\n")
    assert r.returncode != 0 and "no-such-page.md" in r.stderr
    assert "target is not found among documentation files" in r.stderr
