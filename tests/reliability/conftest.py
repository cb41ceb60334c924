"""The reliability tests (issue 6) reuse the experiments' helpers (tiny budgets, store comparison,
the CLI in a subprocess): `tests/experiments` is put on the path for ``import exp_helpers``."""

from __future__ import annotations

import sys
from pathlib import Path

_EXPERIMENTS = Path(__file__).resolve().parents[1] / "experiments"
if str(_EXPERIMENTS) not in sys.path:
    sys.path.insert(0, str(_EXPERIMENTS))
