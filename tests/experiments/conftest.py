"""Fixtures of the experiments tests: one ``reproduce --quick`` shared by the whole session."""

from __future__ import annotations

from pathlib import Path

import pytest


@pytest.fixture(scope="session")
def quick(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The output directory of ``onlineq reproduce --quick`` (run once, through the CLI)."""
    from onlineq.cli import main

    out = tmp_path_factory.mktemp("quick")
    assert main(["reproduce", "--quick", "--out", str(out), "--workers", "2", "--no-progress"]) == 0
    return out
