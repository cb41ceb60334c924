"""report.html: report.md's content through markdown-it-py, one self-contained file."""

from __future__ import annotations

import base64
import html
import re
from pathlib import Path

from onlineq.report import INLINED_IMAGES, markdown_to_html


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
    files = {p.name for p in [*quick.glob("*.png"), *quick.glob("*.gif")]}
    assert len(srcs) == len(images) == len(files) >= 6 and set(images) == files
    for name, src in zip(images, srcs, strict=True):
        kind = INLINED_IMAGES[Path(name).suffix]
        assert src.startswith(f"data:{kind};base64,"), name
        assert base64.b64decode(src.split(",", 1)[1]) == (quick / name).read_bytes(), name
    assert "<strong>Verdict.</strong>" in page and "<code>TrainConfig()</code>" in page


def test_raw_html_is_escaped_and_a_missing_image_keeps_its_path(tmp_path: Path) -> None:
    page = markdown_to_html("<script>x</script>\n\n![a](missing.png)\n", base=tmp_path)
    assert "<script>" not in page and "&lt;script&gt;" in page
    assert '<img src="missing.png" alt="a"' in page


def test_the_animated_figure_7_is_inlined_and_the_page_stays_small(quick: Path) -> None:
    """Fig. 7's GIF is in the page (a data URI, no file beside it needed), and the page with
    it stays a size a browser and a mail attachment take (quick: ~1.5 MB)."""
    from PIL import Image

    md = (quick / "figure_7.md").read_text()
    assert "![figure_7.gif](figure_7.gif)" in md
    page = (quick / "report.html").read_text()
    assert page.count("data:image/gif;base64,") == 1
    with Image.open(quick / "figure_7.gif") as gif:
        assert gif.format == "GIF" and gif.n_frames > 10
    assert (quick / "figure_7.gif").stat().st_size < 400_000
    assert len(page.encode()) < 4_000_000


def test_a_gif_is_inlined_with_its_media_type(tmp_path: Path) -> None:
    from PIL import Image

    Image.new("RGB", (4, 4), "red").save(tmp_path / "a.gif")
    page = markdown_to_html("![a](a.gif) ![b](b.txt)\n", base=tmp_path)
    assert '<img src="data:image/gif;base64,' in page and '<img src="b.txt"' in page
