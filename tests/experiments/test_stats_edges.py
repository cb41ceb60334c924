"""The statistics on degenerate inputs: no seed, one seed, seeds that all agree, NaN rows and
cells, fewer than two cells; each result checked field by field (value, interval, seed count),
and the vectorised versions against the one-call-per-resample ones on the same inputs."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.stats import t as student_t

from onlineq.experiments.analysis.stats import (
    BOOTSTRAP_RESAMPLES,
    PERCENTILE,
    STUDENT_T,
    Estimate,
    by_cell,
    cell_mean,
    cell_means,
    mean_by_cell,
    mean_diff_by_cell,
    mean_over_seeds,
    paired_by_cell,
    paired_diff,
    pointwise_band,
    replicate_bootstrap,
    replicate_bootstrap_batched,
    seed_bootstrap,
    spread_by_cell,
)
from onlineq.experiments.analysis.verdicts import judge

NAN = float("nan")


def all_nan(e: Estimate, n: int) -> bool:
    return math.isnan(e.value) and math.isnan(e.lo) and math.isnan(e.hi) and e.n == n


def point(e: Estimate, value: float, n: int) -> bool:
    return e.value == pytest.approx(value) and e.lo == e.value == e.hi and e.n == n


def test_no_seed_at_all_gives_nan_everywhere_and_n_0() -> None:
    assert all_nan(mean_over_seeds([]), 0)
    assert all_nan(mean_over_seeds([NAN, NAN]), 0)  # nothing finite
    assert all_nan(paired_diff([1.0, NAN], [NAN, 2.0]), 0)  # no seed with both
    assert all_nan(replicate_bootstrap(0, lambda i: 1.0), 0)
    assert all_nan(replicate_bootstrap_batched(0, lambda i: np.ones(len(i))), 0)
    assert Estimate(NAN, NAN, NAN, 0).text() == "—"
    assert Estimate(NAN, NAN, NAN, 0).as_dict()["n"] == 0


def test_one_seed_gives_the_point_without_an_interval() -> None:
    assert point(mean_over_seeds([0.25]), 0.25, 1)
    assert point(mean_over_seeds([NAN, 0.25, NAN]), 0.25, 1)
    assert point(paired_diff([3.0, NAN], [1.0, 5.0]), 2.0, 1)
    assert point(replicate_bootstrap(1, lambda i: float(i.sum() + 7)), 7.0, 1)
    assert point(replicate_bootstrap_batched(1, lambda i: i.sum(axis=1) + 7.0), 7.0, 1)
    a = np.array([[0.2], [0.6]])
    assert point(paired_by_cell(a, a * 0.5), 0.2, 1)
    assert point(mean_by_cell(a), 0.4, 1)
    assert point(cell_mean(a), 0.4, 1)
    assert point(mean_diff_by_cell(a, a * 0.5), 0.2, 1)


def test_seeds_that_all_agree_give_a_zero_width_interval_with_every_seed_counted() -> None:
    assert point(mean_over_seeds([0.5] * 6), 0.5, 6)
    # paired: every sample constant, but they differ from each other
    assert point(paired_diff([2.0] * 4, [0.5] * 4), 1.5, 4)
    # one sample constant is not enough: the other's seeds still vary
    e = paired_diff([2.0] * 6, [0.0, 1.0, 0.5, 0.2, 0.9, 0.4])
    assert e.n == 6 and e.lo < e.value < e.hi
    band = pointwise_band(np.full((3, 4), 0.5))
    for part in band:
        assert np.array_equal(part, np.full(4, 0.5))


def test_nan_seeds_are_dropped_from_every_sample_of_a_paired_bootstrap() -> None:
    a = [1.0, 2.0, NAN, 4.0, 3.0, 2.5]
    b = [0.0, NAN, 1.0, 1.0, 2.0, 0.5]
    e = paired_diff(a, b)
    # seeds 0, 3, 4, 5 have both: differences 1, 3, 1, 2; Student's t on them
    d = np.array([1.0, 3.0, 1.0, 2.0])
    half = student_t.ppf(0.975, 3) * d.std(ddof=1) / 2.0
    assert e.n == 4 and e.value == pytest.approx(1.75)
    assert (e.lo, e.hi) == pytest.approx((1.75 - half, 1.75 + half), rel=1e-12)
    p = paired_diff(a, b, method=PERCENTILE)  # the old method, by name: within the data
    assert 1.0 <= p.lo <= p.value <= p.hi <= 3.0 and p.method == PERCENTILE
    same = seed_bootstrap(
        [[1.0, 4.0, 3.0, 2.5], [0.0, 1.0, 2.0, 0.5]], lambda x, y, axis: np.mean(x - y, axis=axis)
    )
    assert (e.value, e.lo, e.hi) == (same.value, same.lo, same.hi)
    with pytest.raises(ValueError, match="different lengths"):
        seed_bootstrap([[1.0, 2.0], [1.0]], lambda x, y, axis: np.mean(x, axis=axis))


def test_a_cell_without_a_finite_value_is_left_out_of_the_grid_statistics() -> None:
    rng = np.random.default_rng(5)
    a, b = rng.random((4, 6)), rng.random((4, 6))
    a[1, :] = NAN  # a cell whose runs all diverged
    b[3, 2] = NAN  # one run of another cell
    m = cell_means(a)
    assert math.isnan(m[1]) and m[0] == pytest.approx(a[0].mean())
    assert cell_means(b)[3] == pytest.approx(np.nanmean(b[3]))
    keep = [0, 2, 3]
    want = np.mean([a[c].mean() - np.nanmean(b[c]) for c in keep])
    slow, fast = paired_by_cell(a, b), mean_diff_by_cell(a, b)
    assert slow.value == pytest.approx(want) and fast.value == pytest.approx(want)
    assert (fast.lo, fast.hi) == pytest.approx((slow.lo, slow.hi))
    assert mean_by_cell(a).value == pytest.approx(np.mean([a[c].mean() for c in keep]))
    assert cell_mean(a).value == pytest.approx(mean_by_cell(a).value)
    # every cell NaN: no value, no interval, but the seeds are still counted
    empty = np.full((3, 5), NAN)
    for e in (mean_by_cell(empty), cell_mean(empty), paired_by_cell(empty, b[:3, :5])):
        assert all_nan(e, 5)


def test_the_spread_of_fewer_than_two_finite_cells_is_nan() -> None:
    one = np.array([[0.3, 0.5], [NAN, NAN]])
    assert all_nan(spread_by_cell(one), 2)
    two = np.array([[0.2, 0.2], [0.6, 0.6]])
    assert point(spread_by_cell(two), 0.2, 2)  # sd (ddof 0) of 0.2 and 0.6


def test_resamples_without_a_value_leave_no_interval_and_nothing_judged() -> None:
    """A grid whose only finite run of a cell is left out of a resample: that resample has no
    value; the interval is undefined, not the point (which `judge` would call "holds")."""
    nan9 = [NAN] * 9
    spread = spread_by_cell(np.array([[0.1] * 10, [*nan9, 0.9]]))
    lone = np.array([[*nan9, 0.9], [NAN] * 10])
    diffs = (
        mean_diff_by_cell(lone, np.full((2, 10), 0.2)),
        paired_by_cell(lone, np.full((2, 10), 0.2)),
    )
    assert spread.value == pytest.approx(0.4)
    for e in (spread, *diffs):
        assert math.isfinite(e.value) and math.isnan(e.lo) and math.isnan(e.hi) and e.n == 10
        assert judge(e, ">", 0.01) == "not judged"
        assert e.text(digits=2) == f"{e.value:.2f} [no interval]"
    assert diffs[0].value == pytest.approx(0.7)


def test_shapes_that_are_not_two_dimensional_grids_are_refused() -> None:
    with pytest.raises(ValueError, match="paired_by_cell"):
        paired_by_cell(np.zeros(4), np.zeros(4))
    with pytest.raises(ValueError, match="paired_by_cell"):
        paired_by_cell(np.zeros((2, 3)), np.zeros((3, 2)))
    with pytest.raises(ValueError, match="by_cell"):
        by_cell([], lambda m: m)
    with pytest.raises(ValueError, match="by_cell"):
        by_cell([np.zeros(3)], lambda m: m[0])
    with pytest.raises(ValueError, match="pointwise_band"):
        pointwise_band(np.zeros((0, 3)))
    with pytest.raises(ValueError, match="pointwise_band"):
        pointwise_band(np.zeros(3))


def test_a_band_of_one_seed_is_the_curve_and_flat_points_keep_the_mean() -> None:
    y = np.array([[0.1, 0.4, 0.9]])
    mean, lo, hi = pointwise_band(y)
    assert np.array_equal(mean, y[0]) and np.array_equal(lo, y[0]) and np.array_equal(hi, y[0])
    lo[0] = -1.0  # copies, not views of the mean
    assert mean[0] == 0.1
    rng = np.random.default_rng(3)
    y = np.column_stack([np.full(8, 0.5), rng.random(8)])  # point 0: every seed agrees
    mean, lo, hi = pointwise_band(y)
    assert lo[0] == hi[0] == mean[0] == 0.5
    assert lo[1] < mean[1] < hi[1]


def test_estimate_text_scales_and_rounds() -> None:
    e = Estimate(0.5312, 0.502, 0.5581, 10)
    assert e.text() == "0.531 [0.502, 0.558]"
    assert e.text(digits=1, scale=100) == "53.1 [50.2, 55.8]"
    assert e.as_dict() == {"value": 0.5312, "ci95": [0.502, 0.5581], "n": 10, "method": STUDENT_T}


def test_the_bootstrap_resamples_the_seeds_with_the_fixed_generator() -> None:
    rng = np.random.default_rng(11)
    x = rng.normal(0.0, 1.0, 12)
    first, again = mean_over_seeds(x, PERCENTILE), mean_over_seeds(x.copy(), PERCENTILE)
    assert (first.lo, first.hi) == (again.lo, again.hi)  # reproducible bit for bit
    # a percentile interval of BOOTSTRAP_RESAMPLES means of resampled seeds lies within the data
    assert x.min() < first.lo < first.value < first.hi < x.max()
    assert BOOTSTRAP_RESAMPLES >= 1000
