"""Shared fixtures: small configs so that every test runs in well under a second."""

from __future__ import annotations

import matplotlib
import pytest

matplotlib.use("Agg")


def pytest_addoption(parser: pytest.Parser) -> None:
    """``--fuzz-long``: the long store fuzz (`tests/reliability/test_store_fuzz.py`)."""
    parser.addoption("--fuzz-long", action="store_true", help="run the store fuzzer's 3,000 cases")


@pytest.fixture
def tiny_train():
    """A TrainConfig with a tiny budget (short trials, few of them)."""
    import onlineq

    def make(**kw):
        base = {"trials": 30, "seed": 3, "t_trials": 20, "world": {"max_steps": 40}}
        base.update(kw)
        return onlineq.TrainConfig.model_validate(base)

    return make
