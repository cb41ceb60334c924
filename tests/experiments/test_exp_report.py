"""report.html: report.md's content through markdown-it-py, one self-contained file."""

from __future__ import annotations

import html
import re
from pathlib import Path

from onlineq.report import markdown_to_html


def test_the_html_has_every_heading_table_row_and_image_of_the_markdown(quick: Path) -> None:
    md = (quick / "report.md").read_text()
    page = (quick / "report.html").read_text()
    assert page.startswith("<!DOCTYPE html>") and page.rstrip().endswith("</html>")
    for line in md.splitlines():
        m = re.match(r"^(#+) (.*)$", line)
        if m:
            level = len(m[1])
            assert f"<h{level}>{html.escape(m[2], quote=False)}</h{level}>" in page, line
    rows = [ln for ln in md.splitlines() if ln.startswith("|") and not re.match(r"^\|[-|]+\|$", ln)]
    assert page.count("<tr>") == len(rows)
    images = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", md)
    srcs = re.findall(r'<img src="([^"]+)"', page)
    pngs = {p.name for p in quick.glob("*.png")}
    assert len(srcs) == len(images) == len(pngs) >= 5 and set(images) == pngs
    for name, src in zip(images, srcs, strict=True):
        assert src.startswith("data:image/png;base64,"), name
        assert len(src) > len((quick / name).read_bytes())  # the whole file, base64-encoded
    assert "<strong>Verdict.</strong>" in page and "<code>TrainConfig()</code>" in page


def test_raw_html_is_escaped_and_a_missing_image_keeps_its_path(tmp_path: Path) -> None:
    page = markdown_to_html("<script>x</script>\n\n![a](missing.png)\n", base=tmp_path)
    assert "<script>" not in page and "&lt;script&gt;" in page
    assert '<img src="missing.png" alt="a"' in page
