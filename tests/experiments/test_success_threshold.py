"""The success threshold of Tables 1-2 and Fig. 6 (§5.3: robots "averaging > 0.95 average payoff
over the last 10,000 training trials"): one constant, strictly greater-than, and the counts of
the tables taken with it. No real run of the suite gets near 0.95, so these tests drive the
measures with payoffs set on either side of it."""

from __future__ import annotations

import importlib
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest
from exp_helpers import tiny

import onlineq
from onlineq import paper_data
from onlineq.config import TrainConfig
from onlineq.experiments import table_1, table_2
from onlineq.experiments.analysis.grids import QUICK_ETAS, QUICK_LAMS, RULES
from onlineq.experiments.sweeps import runner
from onlineq.experiments.sweeps.spec import SweepConfig
from onlineq.experiments.sweeps.store import Store
from onlineq.summary import final_window, summarise_run


def test_the_threshold_is_the_papers_and_defined_once() -> None:
    assert paper_data.SUCCESS_THRESHOLD == 0.95  # §5.3, Tables 1-2: "> 0.95"
    root = Path(onlineq.__file__).parent
    users = [
        ".".join(p.relative_to(root).with_suffix("").parts).removesuffix("__init__").rstrip(".")
        for p in sorted(root.rglob("*.py"))
        if "SUCCESS_THRESHOLD" in p.read_text("utf-8") and p.name != "paper_data.py"
    ]
    assert {"summary", "experiments.paper.rule_tables", "experiments.paper.figure_6"} <= set(users)
    # every user (read from the sources) imports the one object: a module writing its own 0.95
    # would fail here
    for name in users:
        module = importlib.import_module(f"onlineq.{name}".rstrip("."))
        assert module.SUCCESS_THRESHOLD is paper_data.SUCCESS_THRESHOLD, name


def _log(payoff: list[float]) -> SimpleNamespace:
    n = len(payoff)
    return SimpleNamespace(
        payoff=np.array(payoff),
        outcome=np.ones(n, np.uint8),
        steps=np.full(n, 7, np.uint32),
        updates=np.full(n, 7, np.uint32),
        wall_time=0.0,
        diverged_at=None,
    )


@pytest.mark.parametrize(
    ("mean", "successful"), [(0.949, False), (0.95, False), (0.951, True), (1.0, True)]
)
def test_a_run_is_successful_only_above_the_threshold(mean: float, successful: bool) -> None:
    # 50 trials: the final window is the last 10; the 40 before it must not count.
    earlier = [1.0] * 40 if mean < 0.95 + 1e-9 else [0.0] * 40
    s = summarise_run(_log([*earlier, *[mean] * 10]), 50)
    assert s.final_window == 10 and s.final_payoff == pytest.approx(mean, abs=1e-15)
    assert s.successful is successful


def test_a_final_window_mean_of_exactly_the_threshold_is_not_successful() -> None:
    # a one-trial window: the mean is the payoff itself, 0.95 to the last bit
    s = summarise_run(_log([1.0, 1.0, 1.0, 1.0, 0.95]), 5)
    assert s.final_window == 1 and s.final_payoff == 0.95
    assert s.successful is False


PAYOFFS = [0.949, 0.95, 0.951, 0.9, 1.0, 0.96, 0.5, 0.9501, 0.85]
"""Final payoffs given to the 9 cells of the quick grid (eta-major), shifted by one per rule and
mode so that each table row gets its own count. Around the threshold on both sides: a threshold
of 0.9 or 0.85 counts more, 1.0 counts fewer, ``>=`` counts 0.95 too."""


def _cell_payoff(cfg: TrainConfig) -> float:
    k = QUICK_ETAS.index(cfg.eta) * len(QUICK_LAMS) + QUICK_LAMS.index(cfg.lam)
    shift = RULES.index(cfg.rule) + (3 if cfg.mode == "online" else 0)
    return PAYOFFS[(k + shift) % len(PAYOFFS)]


def straddling_train(cfg: TrainConfig) -> Any:
    """Real training of one tiny trial, its payoff then set to its cell's `PAYOFFS` entry (one
    trial: the final window's mean is that payoff exactly)."""
    res = onlineq.train(
        cfg.model_copy(update={"trials": 1, "t_trials": 0, "world": tiny(max_steps=5).world})
    )
    res.payoff = np.full(1, _cell_payoff(cfg))
    return res


def test_tables_1_and_2_count_the_runs_above_the_threshold(tmp_path: Path) -> None:
    cfg = SweepConfig(experiments=["table_1", "table_2"], quick=True)
    runner.run_sweep(cfg, tmp_path / "s", workers=1, progress=False, train_fn=straddling_train)
    st = Store.open(tmp_path / "s")
    for make, mode in ((table_1, "replay"), (table_2, "online")):
        rows = {r["rule"]: r for r in make(st, tmp_path).data["rows"]}
        for rule in RULES:
            cfgs = [
                spec.config
                for spec in st.runs
                if spec.cell.get("mode") == mode and spec.cell.get("rule") == rule
            ]
            payoffs = [_cell_payoff(c) for c in cfgs]
            want = sum(p > 0.95 for p in payoffs)
            assert len(cfgs) == rows[rule]["robots"] == 9
            assert rows[rule]["successful"] == want, (mode, rule, payoffs)
            # the stored summaries agree run by run, and the straddle is real in every row
            assert 0 < want < 9 and any(p == 0.95 for p in payoffs)
    # final_window of a quick run (300 trials) is 60: the one trial run is all of it
    assert final_window(300) == 60


def test_every_summary_field_by_hand() -> None:
    """`summarise_run` on a hand-made log of 10 trials (final window: the last 2), then on the
    same log diverged at trial 9: each field against its count or mean worked out here."""
    log = _log([0.1, 0.2, 1.0, 0.3, 1.0, 0.25, 0.4, 1.0, 0.35, 1.0])
    log.outcome = np.array([2, 3, 1, 2, 1, 2, 3, 1, 2, 1], np.uint8)  # 1 goal, 2 crash, 3 timeout
    log.steps = np.array([5, 200, 30, 8, 40, 9, 200, 50, 7, 60], np.uint32)
    log.updates = np.array([5, 200, 30, 8, 40, 9, 200, 50, 7, 60], np.uint32) * 2
    s = summarise_run(log, 10)
    assert s.model_dump() == {
        "status": "ok",
        "trials": 10,
        "final_window": 2,
        "final_payoff": pytest.approx((0.35 + 1.0) / 2),
        "successful": False,
        "final_trial_length": 60.0,  # the goal trials of the window: the last one only
        "final_steps": 33.5,
        "goals": 4,
        "crashes": 4,
        "timeouts": 2,
        "goals_final": 1,
        "crashes_final": 1,
        "timeouts_final": 0,
        "total_updates": 2 * 609,
        "wall_time": 0.0,
        "diverged_at": None,
    }
    log.diverged_at = 9
    d = summarise_run(log, 10)
    assert (d.status, d.diverged_at, d.final_payoff, d.successful) == ("diverged", 9, None, False)
    # a final window without a goal and with a time-out: no trial length, one final time-out
    log.diverged_at = None
    log.outcome = np.array([2, 3, 1, 2, 1, 2, 3, 1, 3, 2], np.uint8)
    w = summarise_run(log, 10)
    assert (w.final_trial_length, w.goals_final, w.crashes_final, w.timeouts_final) == (
        None,
        0,
        1,
        1,
    )
    assert (w.goals, w.crashes, w.timeouts) == (3, 4, 3)
    # a run shorter than its window (stopped early) averages all it has
    short = summarise_run(_log([0.5, 1.0]), 100)
    assert (short.final_window, short.final_payoff, short.trials) == (20, 0.75, 2)
