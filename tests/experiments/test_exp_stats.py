"""Intervals for success rates and their differences, against published values."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as hs

from onlineq.experiments.analysis.stats import Rate, compare, newcombe_diff, wilson


def test_wilson_matches_published_values() -> None:
    # Newcombe (1998), Table I: 81/263 -> 0.2553, 0.3662; 15/148 -> 0.0624, 0.1605
    assert wilson(81, 263) == pytest.approx((0.2553, 0.3662), abs=1e-4)
    assert wilson(15, 148) == pytest.approx((0.0624, 0.1605), abs=1e-4)
    assert wilson(0, 20) == pytest.approx((0.0, 0.1611), abs=1e-4)
    assert wilson(0, 0) == (0.0, 1.0)


def test_newcombe_difference_matches_his_worked_example() -> None:
    # Newcombe (1998), method 10: 56/70 - 48/80 = 0.2000, 95% CI 0.0524 to 0.3339
    assert newcombe_diff(56, 70, 48, 80) == pytest.approx((0.0524, 0.3339), abs=1e-4)
    # 9/10 - 3/10 = 0.6, CI 0.1705 to 0.8090
    assert newcombe_diff(9, 10, 3, 10) == pytest.approx((0.1705, 0.8090), abs=1e-4)


def test_comparison_verdicts() -> None:
    assert compare("a", Rate(30, 36), "b", Rate(5, 36)).verdict == "higher"
    assert compare("a", Rate(5, 36), "b", Rate(30, 36)).verdict == "lower"
    c = compare("a", Rate(18, 36), "b", Rate(16, 36))
    assert c.verdict == "no clear difference"
    assert "+0.06" in c.text()


def test_bad_counts_are_refused() -> None:
    with pytest.raises(ValueError, match="successes = 5, n = 3"):
        wilson(5, 3)


@given(hs.integers(0, 200), hs.integers(1, 200))
def test_wilson_contains_the_estimate(k: int, n: int) -> None:
    k = min(k, n)
    lo, hi = wilson(k, n)
    assert 0.0 <= lo <= k / n <= hi <= 1.0


def test_seed_bootstrap_intervals_contain_the_estimate_and_shrink_with_more_seeds() -> None:
    import numpy as np

    from onlineq.experiments.analysis.stats import mean_over_seeds

    rng = np.random.default_rng(1)
    small = mean_over_seeds(rng.normal(0.0, 1.0, 5))
    large = mean_over_seeds(rng.normal(0.0, 1.0, 500))
    for e in (small, large):
        assert e.lo <= e.value <= e.hi
    assert (large.hi - large.lo) < (small.hi - small.lo) / 4
    assert mean_over_seeds([2.0, 2.0, 2.0]).as_dict() == {
        "value": 2.0,
        "ci95": [2.0, 2.0],
        "n": 3,
        "method": "Student t, jackknife standard error over seeds",
    }
    assert mean_over_seeds([1.0, float("nan"), 3.0]).n == 2


def test_paired_by_cell_is_the_mean_of_the_per_cell_differences() -> None:
    import numpy as np

    from onlineq.experiments.analysis.stats import mean_by_cell, paired_by_cell

    rng = np.random.default_rng(2)
    b = rng.random((6, 8))
    # a constant shift in every cell: the same difference in every resample, a zero-width interval
    e = paired_by_cell(b + 0.3, b)
    assert e.value == pytest.approx(0.3) and e.hi - e.lo == pytest.approx(0.0, abs=1e-12)
    # by hand, with a NaN left out of its own cell's mean only
    a = rng.random((6, 8))
    a[2, 3] = np.nan
    want = np.mean([np.nanmean(a[c]) - b[c].mean() for c in range(6)])
    e = paired_by_cell(a, b)
    assert e.value == pytest.approx(want)
    assert e.lo < e.value < e.hi and e.n == 8
    assert mean_by_cell(b).value == pytest.approx(b.mean())
    # resampling happens over seeds: one seed gives no interval at all
    one = paired_by_cell(a[:, :1], b[:, :1])
    assert one.lo == one.hi == one.value
    with pytest.raises(ValueError, match="cells, seeds"):
        paired_by_cell(a, b[:, :3])
