"""The one verdict rule and its degenerate-case policy (issue 31, point 4): every module judges
through `verdicts.judge` / `verdicts.judge_noninferior`, so all-equal seeds, NaN bounds and too few
seeds get the same word everywhere; the findings' `judge` is the same function."""

from __future__ import annotations

import math

import numpy as np
import pytest

from onlineq.experiments.analysis import paper_findings, verdicts
from onlineq.experiments.analysis.stats import (
    MIN_JUDGED_SEEDS,
    Estimate,
    mean_diff_by_cell,
    mean_over_seeds,
    paired_diff,
    spread_by_cell,
)
from onlineq.experiments.analysis.verdicts import (
    HOLDS,
    INCONCLUSIVE,
    NO_DIFFERENCE,
    NOT_JUDGED,
    REVERSED,
    fails,
    holds,
    judge,
    judge_noninferior,
)

NAN = float("nan")


def test_seeds_that_all_agree_are_judged_on_their_zero_width_interval() -> None:
    same = paired_diff([0.2] * 6, [0.2] * 6)  # Δ = 0 on every seed
    assert (same.lo, same.hi, same.se) == (0.0, 0.0, 0.0)
    assert judge(same, ">", 0.002) == NO_DIFFERENCE
    up = paired_diff([0.9] * 5, [0.7] * 5)  # Δ = 0.2 on every seed
    assert judge(up, ">", 0.05) == HOLDS and judge(up, "<", 0.05) == REVERSED
    # a grid statistic whose seeds all agree: the same zero-width interval, the same policy
    grid = mean_diff_by_cell(np.full((3, 5), 0.9), np.full((3, 5), 0.7))
    assert grid.lo == pytest.approx(0.2) and grid.hi == pytest.approx(0.2)
    assert judge(grid, ">", 0.05) == judge(up, ">", 0.05)


@pytest.mark.parametrize(
    "e",
    [
        Estimate(0.3, NAN, NAN, 10),
        Estimate(0.3, 0.1, NAN, 10),
        Estimate(0.3, -math.inf, 0.5, 10),
        Estimate(NAN, 0.1, 0.5, 10),  # no value, whatever the bounds say
    ],
)
def test_nan_or_infinite_bounds_or_value_are_not_judged_by_either_judge(e: Estimate) -> None:
    assert judge(e, ">", 0.05) == NOT_JUDGED
    assert judge_noninferior(e, ">", 0.05) == NOT_JUDGED
    # the findings' judge is the same rule (it called NaN bounds "inconclusive" before)
    assert paper_findings.judge(e, 1, 0.05, 10) == NOT_JUDGED


def test_a_grid_without_an_interval_is_not_judged() -> None:
    lone = np.array([[*([NAN] * 9), 0.9], [0.1] * 10])  # one cell's only finite run
    e = spread_by_cell(lone)
    assert math.isfinite(e.value) and math.isnan(e.lo)
    assert judge(e, ">", 0.01) == NOT_JUDGED


def test_too_few_seeds_are_not_judged_and_the_minimum_is() -> None:
    x = [0.9, 1.0, 0.95, 0.97, 0.92, 0.99]
    few = mean_over_seeds(x[: MIN_JUDGED_SEEDS - 1])
    enough = mean_over_seeds(x[:MIN_JUDGED_SEEDS])
    assert judge(few, ">", 0.05) == NOT_JUDGED
    assert judge(enough, ">", 0.05) == HOLDS
    assert judge(few, ">", 0.05, min_seeds=3) == HOLDS  # the DQN baseline's own minimum
    # the findings count the seeds they were measured on, not more
    assert paper_findings.judge(enough, 1, 0.05, MIN_JUDGED_SEEDS - 1) == NOT_JUDGED
    assert paper_findings.judge(enough, 1, 0.05, 10) == HOLDS
    assert paper_findings.MIN_SEEDS == MIN_JUDGED_SEEDS


def test_the_words_are_read_by_holds_and_fails() -> None:
    assert holds(HOLDS) and not holds(INCONCLUSIVE) and not holds(NOT_JUDGED)
    assert fails(REVERSED) and fails(NO_DIFFERENCE) and fails(verdicts.DOES_NOT_HOLD)
    assert not fails(HOLDS) and not fails(INCONCLUSIVE) and not fails(NOT_JUDGED)


def test_bad_claims_and_margins_are_refused_with_the_field() -> None:
    e = Estimate(0.1, 0.0, 0.2, 10)
    with pytest.raises(ValueError, match=r"^claim = '>=': must be '>' or '<'$"):
        judge(e, ">=", 0.05)
    for bad in (-0.01, NAN):
        with pytest.raises(ValueError, match=r"^margin = .*: must be >= 0$"):
            judge_noninferior(e, ">", bad)
