"""The statistics of the experiments beyond the paper: the verdict rules, the vectorised by-cell
bootstrap (against the one-call-per-resample version), spreads and curve bands."""

from __future__ import annotations

import numpy as np
import pytest

from onlineq.experiments.analysis.stats import (
    Estimate,
    by_cell,
    cell_mean,
    mean_by_cell,
    mean_diff_by_cell,
    paired_by_cell,
    paired_diff,
    pointwise_band,
    replicate_bootstrap,
    replicate_bootstrap_batched,
    spread_by_cell,
    spread_diff_by_cell,
)
from onlineq.experiments.analysis.verdicts import judge, judge_noninferior


def est(value: float, lo: float, hi: float, n: int = 10) -> Estimate:
    return Estimate(value, lo, hi, n)


@pytest.mark.parametrize(
    ("e", "claim", "want"),
    [
        (est(0.2, 0.1, 0.3), ">", "holds"),
        (est(-0.2, -0.3, -0.1), ">", "does not hold (reversed)"),
        (est(0.01, -0.03, 0.04), ">", "does not hold (no difference)"),  # inside [-0.05, 0.05]
        (est(0.05, -0.02, 0.12), ">", "inconclusive"),
        (est(-0.2, -0.3, -0.1), "<", "holds"),
        (est(0.2, 0.1, 0.3), "<", "does not hold (reversed)"),
        (est(0.2, 0.1, 0.3, n=4), ">", "not judged"),  # fewer than 5 seeds
        (est(float("nan"), float("nan"), float("nan")), ">", "not judged"),
    ],
)
def test_judge_is_the_verdict_rule_of_the_results_page(e: Estimate, claim: str, want: str) -> None:
    assert judge(e, claim, 0.05) == want


@pytest.mark.parametrize(
    ("e", "claim", "want"),
    [
        (est(-1.0, -2.0, 0.5), ">", "holds"),  # not worse than -3
        (est(-5.0, -6.0, -4.0), ">", "does not hold"),
        (est(-3.0, -4.0, -2.0), ">", "inconclusive"),
        (est(2.0, 1.0, 2.9), "<", "holds"),  # not above +3
        (est(60.0, 40.0, 80.0), "<", "does not hold"),
        (est(3.0, 2.0, 4.0), "<", "inconclusive"),
        (est(0.0, -1.0, 1.0, n=2), ">", "not judged"),
    ],
)
def test_non_inferiority_judgements(e: Estimate, claim: str, want: str) -> None:
    assert judge_noninferior(e, claim, 3.0) == want


def test_bad_claims_and_margins_are_refused() -> None:
    with pytest.raises(ValueError, match="claim"):
        judge(est(0, 0, 0), ">=", 0.05)
    with pytest.raises(ValueError, match="margin"):
        judge_noninferior(est(0, 0, 0), ">", -1.0)


def test_the_batched_bootstrap_gives_the_same_interval_as_one_call_per_resample() -> None:
    rng = np.random.default_rng(4)
    x = rng.normal(size=12)
    slow = replicate_bootstrap(len(x), lambda i: float(np.median(x[i])))
    fast = replicate_bootstrap_batched(len(x), lambda i: np.median(x[i], axis=-1))
    assert (fast.value, fast.lo, fast.hi, fast.n) == (slow.value, slow.lo, slow.hi, slow.n)


def test_vectorised_cell_statistics_equal_the_per_resample_ones() -> None:
    rng = np.random.default_rng(5)
    a, b = rng.random((9, 10)), rng.random((9, 10))
    a[2, 3] = np.nan  # a diverged run: out of its cell's mean only
    b[4, :] = np.nan  # a cell without any value: out of the difference
    for fast, slow in (
        (mean_diff_by_cell(a, b), paired_by_cell(a, b)),
        (cell_mean(a), mean_by_cell(a)),
    ):
        assert fast.value == pytest.approx(slow.value, abs=1e-14)
        assert (fast.lo, fast.hi) == pytest.approx((slow.lo, slow.hi), abs=1e-14)


def test_spread_is_the_sd_over_cells_of_the_cell_means() -> None:
    rng = np.random.default_rng(6)
    a = rng.random((7, 10))
    e = spread_by_cell(a)
    assert e.value == pytest.approx(np.std(a.mean(axis=1)))
    assert e.lo <= e.value <= e.hi and e.n == 10
    # a constant shift changes no spread: a zero difference in every resample
    d = spread_diff_by_cell(a + 0.4, a)
    assert d.value == pytest.approx(0.0, abs=1e-12) and d.hi - d.lo == pytest.approx(0, abs=1e-12)
    # twice the values, twice the spread
    assert spread_diff_by_cell(2 * a, a).value == pytest.approx(e.value)


def test_by_cell_refuses_arrays_of_different_shapes() -> None:
    with pytest.raises(ValueError, match="equally shaped"):
        by_cell([np.zeros((3, 4)), np.zeros((3, 5))], lambda m: m[0].mean(axis=0))


def test_paired_diff_pairs_by_seed() -> None:
    a = np.array([1.0, 2.0, 3.0, 4.0, 5.5])
    e = paired_diff(a, a - 1.0)
    assert e.value == pytest.approx(1.0) and e.hi - e.lo == pytest.approx(0.0)
    e = paired_diff(a, [0.0, 1.0, 2.0, 3.0, 4.0])
    assert e.value == pytest.approx(1.1) and e.lo <= 1.1 <= e.hi and e.hi > e.lo


def test_pointwise_band_contains_the_mean_and_narrows_with_more_seeds() -> None:
    rng = np.random.default_rng(7)
    few = rng.normal(size=(5, 30))
    many = rng.normal(size=(200, 30))
    for y in (few, many):
        m, lo, hi = pointwise_band(y)
        assert np.allclose(m, y.mean(axis=0)) and np.all(lo <= m) and np.all(m <= hi)
    width = lambda y: np.mean(np.subtract(*pointwise_band(y)[:0:-1]))  # noqa: E731
    assert width(many) < width(few) / 3
    # where every seed agrees the band is the curve; one seed: the curve itself
    y = np.ones((4, 3))
    y[:, 0] = [1.0, 2.0, 3.0, 4.0]
    m, lo, hi = pointwise_band(y)
    assert (lo[1:] == 1.0).all() and (hi[1:] == 1.0).all() and lo[0] < 2.5 < hi[0]
    m, lo, hi = pointwise_band(few[:1])
    assert np.array_equal(lo, few[0]) and np.array_equal(hi, few[0])
