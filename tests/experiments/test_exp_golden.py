"""`reproduce --quick` writes, byte for byte, the committed golden outputs (volatile lines aside).

The snapshot in ``golden/reproduce_quick/`` was taken before the experiments were split into one
module per experiment; a refactor that changes any number, table, verdict or report line fails
here. Regenerate on purpose (a deliberate change of defaults) with
``python tests/experiments/golden.py`` (see `golden.py`).
"""

from __future__ import annotations

import difflib
from pathlib import Path

from golden import SNAPSHOT, normalise, outputs


def test_reproduce_quick_matches_the_golden_snapshot(quick: Path) -> None:
    ours = outputs(quick)
    golden = {p.name: p.read_text("utf-8") for p in sorted(SNAPSHOT.iterdir())}
    assert sorted(ours) == sorted(golden), "the set of output files changed"
    for name, text in golden.items():
        if ours[name] != text:
            diff = "\n".join(
                difflib.unified_diff(text.splitlines(), ours[name].splitlines(), lineterm="", n=1)
            )
            raise AssertionError(f"{name} differs from the golden snapshot:\n{diff[:4000]}")


def test_normalise_hides_only_the_volatile_lines() -> None:
    text = (
        "- onlineq version: 0.1.0 (store written by 0.1.0, store format 1)\n"
        "- machine: 2 cores; last sweep: backend local, 2 workers\n"
        "- runs: 57 (57 complete)\n"
        "- wall time: sweeps 5.7 s over 1 invocation(s)\n"
        "- report written 2026-12-15 00:40:59 +0000\n"
    )
    lines = normalise(text).splitlines()
    assert lines[2] == "- runs: 57 (57 complete)"
    assert all("<" in line for i, line in enumerate(lines) if i != 2)
    assert normalise("| 0.913 | 2 cores |") == "| 0.913 | 2 cores |"
