"""The golden snapshot of ``onlineq reproduce --quick``: every data file (``*.json``), table
(``*.md``) and ``report.md``, with the lines that legitimately change between two runs of the same
store normalised (version, machine, wall times, the report's timestamp).

`test_exp_golden.py` compares a fresh ``reproduce --quick`` with the committed snapshot in
``golden/reproduce_quick/``. When a default changes on purpose (the default world, a new summary
field, ...), regenerate the snapshot with ONE command and commit the diff::

    python tests/experiments/golden.py            # runs reproduce --quick in a temp dir
    python tests/experiments/golden.py OUT_DIR    # or snapshots an existing reproduce output
"""

from __future__ import annotations

import re
import sys
import tempfile
from pathlib import Path

SNAPSHOT = Path(__file__).parent / "golden" / "reproduce_quick"
"""The committed snapshot: one normalised file per output file."""

_VOLATILE = [
    (re.compile(r"^- onlineq version: .*$", re.M), "- onlineq version: <version>"),
    (re.compile(r"^- machine: .*$", re.M), "- machine: <machine>"),
    (re.compile(r"^- wall time: .*$", re.M), "- wall time: <wall time>"),
    (re.compile(r"^- report written .*$", re.M), "- report written <timestamp>"),
]
"""Lines of report.md that differ between two runs of the same store, and their stand-ins."""


def normalise(text: str) -> str:
    """`text` with every volatile line replaced by its stand-in."""
    for pattern, stand_in in _VOLATILE:
        text = pattern.sub(stand_in, text)
    return text


def outputs(out: Path) -> dict[str, str]:
    """The normalised text of every JSON / Markdown output of a reproduce directory."""
    files = sorted(p for p in out.iterdir() if p.is_file() and p.suffix in (".json", ".md"))
    return {p.name: normalise(p.read_text("utf-8")) for p in files}


def reproduce_quick(out: Path) -> None:
    """Runs ``reproduce --quick`` into `out` (2 workers, no progress bar)."""
    from onlineq.reproduce import reproduce

    reproduce(out, quick=True, workers=2, progress=False)


def write_snapshot(out: Path) -> None:
    """Replaces the committed snapshot with the normalised outputs of `out`."""
    SNAPSHOT.mkdir(parents=True, exist_ok=True)
    for old in SNAPSHOT.iterdir():
        old.unlink()
    for name, text in outputs(out).items():
        (SNAPSHOT / name).write_text(text, "utf-8")


def main(argv: list[str]) -> int:
    """``python tests/experiments/golden.py [OUT_DIR]``: regenerates the snapshot."""
    if argv:
        write_snapshot(Path(argv[0]))
    else:
        with tempfile.TemporaryDirectory() as tmp:
            reproduce_quick(Path(tmp))
            write_snapshot(Path(tmp))
    print(f"wrote {len(list(SNAPSHOT.iterdir()))} files to {SNAPSHOT}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
