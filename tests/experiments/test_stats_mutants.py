"""Tests written to kill the mutants of `onlineq.experiments.analysis.stats` that survived mutmut
(run of 15 December): the boundaries of the verdict rules, Newcombe's interval for an empty group, a
group of one and another z, the labels of a comparison, the bootstrap's documented settings
(resamples, seed, percentile method, batches) against a bootstrap done by hand with numpy, two seeds
(a closed form), values read back from JSON (None for NaN), boolean per-seed flags and statistics
that need an integer axis, and the "without warnings" promise of the NaN-aware means. Every expected
value comes from a closed form, numpy directly or a published number."""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

from onlineq.experiments.analysis.stats import (
    BAND_RESAMPLES,
    BOOTSTRAP_BATCH,
    BOOTSTRAP_RESAMPLES,
    BOOTSTRAP_SEED,
    MIN_JUDGED_SEEDS,
    PERCENTILE,
    STUDENT_T,
    Z95,
    Estimate,
    Rate,
    by_cell,
    cell_mean,
    cell_means,
    compare,
    mean_by_cell,
    mean_diff_by_cell,
    mean_over_seeds,
    newcombe_diff,
    paired_by_cell,
    paired_diff,
    pointwise_band,
    replicate_bootstrap_batched,
    seed_bootstrap,
    spread_by_cell,
)
from onlineq.experiments.analysis.verdicts import judge, judge_noninferior

NAN = float("nan")
Z99 = 2.5758293035489004  # the standard normal 99.5 % quantile


def wilson_by_hand(k: int, n: int, z: float) -> tuple[float, float]:
    """The Wilson score interval in closed form (Wilson 1927)."""
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return centre - half, centre + half


def newcombe_by_hand(s1: int, n1: int, s2: int, n2: int, z: float) -> tuple[float, float]:
    """Newcombe's method 10 (1998) from the two Wilson intervals."""
    p1, p2 = s1 / n1, s2 / n2
    (l1, u1), (l2, u2) = wilson_by_hand(s1, n1, z), wilson_by_hand(s2, n2, z)
    d = p1 - p2
    return d - math.hypot(p1 - l1, u2 - p2), d + math.hypot(u1 - p1, p2 - l2)


def bootstrap_by_hand(
    n: int, statistic: Callable[[Any], Any], resamples: int = BOOTSTRAP_RESAMPLES
) -> Any:
    """The 2.5 % and 97.5 % points of `statistic` over `resamples` draws of n indices with
    replacement from ``default_rng(BOOTSTRAP_SEED)`` (the percentile bootstrap, in numpy)."""
    rng = np.random.default_rng(BOOTSTRAP_SEED)
    idx = rng.integers(0, n, size=(resamples, n))
    return np.percentile(statistic(idx), [2.5, 97.5], axis=0)


def est(value: float, lo: float, hi: float, n: int = 10) -> Estimate:
    return Estimate(value, lo, hi, n)


# -- Newcombe and comparisons -------------------------------------------------------------------


def test_newcombe_for_an_empty_group_is_the_whole_range_of_a_difference() -> None:
    assert newcombe_diff(0, 0, 3, 10) == (-1.0, 1.0)
    assert newcombe_diff(3, 10, 0, 0) == (-1.0, 1.0)
    assert newcombe_diff(0, 0, 0, 0) == (-1.0, 1.0)


def test_newcombe_by_hand_for_a_group_of_one_and_for_another_z() -> None:
    # the hand route reproduces Newcombe's worked example (56/70 - 48/80: 0.0524 to 0.3339)
    assert newcombe_by_hand(56, 70, 48, 80, Z95) == pytest.approx((0.0524, 0.3339), abs=1e-4)
    for s1, n1, s2, n2 in ((1, 1, 2, 5), (0, 1, 2, 5), (2, 5, 1, 1), (3, 7, 0, 1)):
        assert newcombe_diff(s1, n1, s2, n2) == pytest.approx(
            newcombe_by_hand(s1, n1, s2, n2, Z95), abs=1e-12
        )
    # a 99 % interval: z reaches statsmodels (as its alpha), and is wider than the 95 % one
    assert newcombe_diff(9, 10, 3, 10, z=Z99) == pytest.approx(
        newcombe_by_hand(9, 10, 3, 10, Z99), abs=1e-12
    )
    lo95, hi95 = newcombe_diff(9, 10, 3, 10)
    lo99, hi99 = newcombe_diff(9, 10, 3, 10, z=Z99)
    assert lo99 < lo95 and hi99 > hi95


def test_a_comparison_names_both_groups_in_its_sentence() -> None:
    c = compare("on-line", Rate(9, 10), "replay", Rate(3, 10))
    assert (c.label_a, c.label_b) == ("on-line", "replay")
    (la, ua), (lb, ub) = wilson_by_hand(9, 10, Z95), wilson_by_hand(3, 10, Z95)
    # Newcombe (1998): 9/10 - 3/10 = 0.6, CI 0.1705 to 0.8090
    assert c.text() == (
        f"on-line 9/10 = 0.90 [{la:.2f}, {ua:.2f}] vs replay 3/10 = 0.30 [{lb:.2f}, {ub:.2f}]: "
        "difference +0.60 [+0.17, +0.81] (higher)"
    )


# -- the verdict rules at their boundaries --------------------------------------------------------


def test_judge_at_the_edges_of_the_rule() -> None:
    m = 0.05
    # an interval that touches 0 does not lie above (or below) it
    assert judge(est(0.1, 0.0, 0.2), ">", m) == "inconclusive"
    assert judge(est(-0.1, -0.2, 0.0), ">", m) == "inconclusive"
    assert judge(est(-0.1, -0.2, 0.0), "<", m) == "inconclusive"
    # [-m, m] is closed: an interval reaching either end is inside it
    assert judge(est(0.0, -m, 0.01), ">", m) == "does not hold (no difference)"
    assert judge(est(0.0, -0.01, m), ">", m) == "does not hold (no difference)"
    # a margin of 0 is allowed
    assert judge(est(0.1, 0.05, 0.2), ">", 0.0) == "holds"
    assert judge(est(0.1, -0.05, 0.2), ">", 0.0) == "inconclusive"
    assert judge_noninferior(est(0.1, 0.05, 0.2), ">", 0.0) == "holds"


def test_exactly_the_minimum_of_seeds_is_judged_and_a_half_interval_is_not() -> None:
    e = est(0.2, 0.1, 0.3, n=MIN_JUDGED_SEEDS)
    assert judge(e, ">", 0.05) == "holds"
    assert judge_noninferior(e, ">", 0.05) == "holds"
    assert judge(est(0.2, 0.1, 0.3, n=3), ">", 0.05, min_seeds=3) == "holds"
    assert judge(est(0.2, 0.1, 0.3, n=2), ">", 0.05, min_seeds=3) == "not judged"
    for half in (est(0.2, 0.1, NAN), est(0.2, NAN, 0.3), est(0.2, -math.inf, 0.3)):
        assert judge(half, ">", 0.05) == "not judged"
        assert judge_noninferior(half, ">", 0.05) == "not judged"


def test_non_inferiority_at_the_margin() -> None:
    # an interval touching -margin does not lie above it, nor below it
    assert judge_noninferior(est(-1.0, -3.0, 1.0), ">", 3.0) == "inconclusive"
    assert judge_noninferior(est(-4.0, -5.0, -3.0), ">", 3.0) == "inconclusive"
    assert judge_noninferior(est(1.0, -1.0, 3.0), "<", 3.0) == "inconclusive"


def test_an_estimate_with_one_finite_bound_has_no_interval_in_text() -> None:
    assert est(0.5, 0.1, NAN).text() == "0.500 [no interval]"
    assert est(0.5, NAN, 0.7).text() == "0.500 [no interval]"
    assert est(0.5, -math.inf, 0.7).text(digits=1) == "0.5 [no interval]"


# -- the bootstrap's settings, against a bootstrap by hand -----------------------------------------


def test_the_interval_over_seeds_is_the_documented_percentile_bootstrap() -> None:
    rng = np.random.default_rng(21)
    x = rng.normal(size=9)
    e = mean_over_seeds(x, PERCENTILE)
    lo, hi = bootstrap_by_hand(9, lambda i: x[i].mean(axis=-1))
    assert (e.lo, e.hi) == pytest.approx((lo, hi), rel=1e-12)
    assert e.value == pytest.approx(x.mean())


def test_two_seeds_give_the_closed_form_interval() -> None:
    # a resample of two seeds takes both from one seed with probability 1/2, so the 2.5 % and
    # 97.5 % points of the resampled means are the two seeds themselves
    e = mean_over_seeds([0.0, 1.0], PERCENTILE)
    assert (e.value, e.lo, e.hi, e.n) == (0.5, 0.0, 1.0, 2)
    d = paired_diff([3.0, 1.0], [1.0, 0.0], PERCENTILE)  # differences 2 and 1
    assert (d.value, d.lo, d.hi, d.n) == (1.5, 1.0, 2.0, 2)


def test_boolean_per_seed_flags_and_json_nones_are_numbers() -> None:
    a = [True, True, False, True, False, True]
    b = [False, True, False, False, False, True]
    flags, floats = paired_diff(a, b), paired_diff(np.array(a, float), np.array(b, float))
    assert flags.value == pytest.approx(2 / 6)
    assert flags == floats  # every field (a frozen dataclass)
    # a value read back from the JSON results (NaN stored as None) is a NaN seed
    e = mean_over_seeds([1.0, None, 3.0, 2.0])
    same = mean_over_seeds([1.0, 3.0, 2.0])
    assert e == same and e.n == 3


def test_a_statistic_gets_the_integer_axis_scipy_uses() -> None:
    x = np.array([0.2, 0.9, 0.97, 0.99, 0.5, 0.96, 0.1])

    def share_above(v: Any, axis: int) -> Any:  # needs an integer axis (v.shape[axis])
        return np.count_nonzero(v > 0.95, axis=axis) / v.shape[axis]

    e = seed_bootstrap([x], share_above)
    want = mean_over_seeds((x > 0.95).astype(float))  # the same resamples of the indicators
    assert e.value == pytest.approx(3 / 7)
    assert (e.value, e.lo, e.hi) == pytest.approx((want.value, want.lo, want.hi), abs=1e-12)


def test_samples_of_different_lengths_are_refused_with_the_message() -> None:
    with pytest.raises(ValueError, match=r"^seed_bootstrap: samples of different lengths$"):
        seed_bootstrap([[1.0, 2.0], [1.0]], lambda x, y, axis: np.mean(x, axis=axis))


def test_the_batched_bootstrap_evaluates_batches_of_resamples() -> None:
    rows: list[int] = []
    x = np.random.default_rng(8).normal(size=6)

    def stat(i: Any) -> Any:
        rows.append(i.shape[0])
        return x[i].mean(axis=-1)

    e = replicate_bootstrap_batched(6, stat, PERCENTILE)
    # the point (one row), then the resamples BOOTSTRAP_BATCH at a time: a few calls, not one
    # per resample, and never more than a batch at once (that bounds the memory)
    assert rows[0] == 1 and sum(rows) == 1 + BOOTSTRAP_RESAMPLES
    assert max(rows[1:]) == BOOTSTRAP_BATCH
    assert len(rows) == 1 + math.ceil(BOOTSTRAP_RESAMPLES / BOOTSTRAP_BATCH)
    lo, hi = bootstrap_by_hand(6, lambda i: x[i].mean(axis=-1))
    assert (e.lo, e.hi) == pytest.approx((lo, hi), rel=1e-12)


def test_the_statistics_own_warnings_are_not_hidden() -> None:
    def stat(i: Any) -> Any:
        warnings.warn("from the statistic", UserWarning, stacklevel=2)
        return i.mean(axis=-1)

    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        replicate_bootstrap_batched(5, stat, PERCENTILE)
    mine = [w for w in seen if str(w.message) == "from the statistic"]
    # the point's call and every batch of resamples
    assert len(mine) == 1 + math.ceil(BOOTSTRAP_RESAMPLES / BOOTSTRAP_BATCH)


def test_an_infinite_bound_is_no_interval() -> None:
    # 1 / (times seed 0 is drawn): infinite in the resamples without seed 0 (a share
    # 0.9 ** 10 = 0.35 of them), so the upper point is infinite and the lower one finite
    def stat(i: Any) -> Any:
        with np.errstate(divide="ignore"):
            return 1.0 / np.count_nonzero(i == 0, axis=-1)

    with warnings.catch_warnings():  # SciPy's standard error of infinite values (inf - inf)
        warnings.filterwarnings("ignore", "invalid value", RuntimeWarning)
        e = replicate_bootstrap_batched(10, stat)
    assert e.value == 1.0 and e.n == 10
    assert math.isnan(e.lo) and math.isnan(e.hi)
    assert judge(e, ">", 0.05) == "not judged"


# -- grids: NaN cells, None entries, no warnings ---------------------------------------------------


def test_the_spread_leaves_a_cell_without_a_finite_value_out() -> None:
    rng = np.random.default_rng(9)
    a = rng.random((4, 6))
    with_nan = np.vstack([a[:2], np.full((1, 6), NAN), a[2:]])
    e, want = spread_by_cell(with_nan), spread_by_cell(a)
    assert e.value == pytest.approx(np.std(a.mean(axis=1)))
    assert (e.value, e.lo, e.hi) == pytest.approx((want.value, want.lo, want.hi), abs=1e-12)


def test_grids_read_back_from_json_take_none_as_nan() -> None:
    rng = np.random.default_rng(10)
    a, b = rng.random((3, 5)), rng.random((3, 5))
    a[1, 2] = NAN
    b[2, :] = NAN
    as_json = [[None if math.isnan(v) else float(v) for v in row] for row in a.tolist()]
    b_json = [[None if math.isnan(v) else float(v) for v in row] for row in b.tolist()]

    fast = mean_diff_by_cell(a, b)  # the vectorised twin of paired_by_cell (same numbers)
    slow = paired_by_cell(as_json, b_json)
    assert (slow.value, slow.lo, slow.hi) == pytest.approx((fast.value, fast.lo, fast.hi))
    assert slow.n == 5
    slow, fast = mean_by_cell(as_json), cell_mean(a)
    assert (slow.value, slow.lo, slow.hi) == pytest.approx((fast.value, fast.lo, fast.hi))
    assert mean_diff_by_cell(as_json, b_json) == mean_diff_by_cell(a, b)
    np.testing.assert_array_equal(cell_means(as_json), cell_means(a))
    assert cell_means(b_json)[2] != cell_means(b_json)[2]  # NaN: the cell has no value
    got = by_cell([as_json], lambda m: m[0][0])
    assert got.value == pytest.approx(a[0].mean())


def test_cell_means_of_diverged_cells_raise_no_warning() -> None:
    rng = np.random.default_rng(12)
    g = rng.random((3, 5))
    g[1, :] = NAN  # every run of cell 1 diverged
    empty = np.full((3, 5), NAN)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        m = cell_means(g)
        assert np.isnan(m[1]) and m[0] == pytest.approx(g[0].mean())
        keep = [0, 2]
        assert cell_mean(g).value == pytest.approx(np.mean([g[c].mean() for c in keep]))
        assert spread_by_cell(g).value == pytest.approx(np.std([g[c].mean() for c in keep]))
        for e in (paired_by_cell(empty, g), mean_by_cell(empty)):
            assert math.isnan(e.value) and e.n == 5


# -- curve bands ---------------------------------------------------------------------------------


def test_the_band_is_the_documented_percentile_bootstrap_and_reproducible() -> None:
    rng = np.random.default_rng(13)
    y = rng.normal(size=(7, 5))
    mean, lo, hi = pointwise_band(y)
    want_lo, want_hi = bootstrap_by_hand(7, lambda i: y[i].mean(axis=1), BAND_RESAMPLES)
    np.testing.assert_allclose(mean, y.mean(axis=0), rtol=1e-12)
    np.testing.assert_allclose(lo, want_lo, rtol=1e-12)
    np.testing.assert_allclose(hi, want_hi, rtol=1e-12)
    again = pointwise_band(y.copy())
    assert np.array_equal(again[1], lo) and np.array_equal(again[2], hi)


def test_a_band_of_one_point_or_two_seeds() -> None:
    rng = np.random.default_rng(14)
    y = rng.normal(size=(6, 1))  # one point, six seeds: still a band
    mean, lo, hi = pointwise_band(y)
    want_lo, want_hi = bootstrap_by_hand(6, lambda i: y[i].mean(axis=1), BAND_RESAMPLES)
    assert lo[0] == pytest.approx(want_lo[0]) and hi[0] == pytest.approx(want_hi[0])
    assert lo[0] < mean[0] < hi[0]
    # two seeds: the band runs from one seed's value to the other's (see the closed form above)
    y2 = np.array([[0.0, 1.0, 2.0], [1.0, 0.5, 2.0]])
    mean, lo, hi = pointwise_band(y2)
    np.testing.assert_array_equal(mean, [0.5, 0.75, 2.0])
    np.testing.assert_array_equal(lo, [0.0, 0.5, 2.0])
    np.testing.assert_array_equal(hi, [1.0, 1.0, 2.0])


# -- the verdicts' interval: Student t with the jackknife's standard error (issue 31) ----------


def test_a_mean_over_seeds_gets_students_t_on_the_per_seed_values() -> None:
    from scipy.stats import t as student_t

    x = np.random.default_rng(4).normal(size=7)
    e = mean_over_seeds(x)
    half = student_t.ppf(0.975, 6) * x.std(ddof=1) / math.sqrt(7)
    assert e.method == STUDENT_T and e.se == pytest.approx(x.std(ddof=1) / math.sqrt(7))
    assert (e.lo, e.hi) == pytest.approx((x.mean() - half, x.mean() + half), rel=1e-12)
    # two seeds: t(0.975, 1) = 12.706 times |x1 - x2| / 2
    two = mean_over_seeds([0.0, 1.0])
    assert (two.lo, two.hi) == pytest.approx((0.5 - 12.7062047 * 0.5, 0.5 + 12.7062047 * 0.5))


def test_the_grid_statistics_get_the_same_interval_one_call_or_batched() -> None:
    rng = np.random.default_rng(12)
    a, b = rng.random((5, 6)), rng.random((5, 6))
    slow, fast = paired_by_cell(a, b), mean_diff_by_cell(a, b)
    # no NaN: the mean over cells of per-cell differences is the mean over seeds of the per-seed
    # mean differences, so the jackknife gives Student's t on those six numbers
    want = paired_diff((a - b).mean(axis=0), np.zeros(6))
    for e in (slow, fast):
        assert (e.value, e.lo, e.hi) == pytest.approx((want.value, want.lo, want.hi), rel=1e-9)


def test_the_p_value_matches_the_interval() -> None:
    x = np.random.default_rng(3).normal(0.8, 1.0, size=6)
    e = mean_over_seeds(x)
    # the interval excludes 0 exactly when the two-sided p is below 0.05
    assert (e.p_value() < 0.05) == (e.lo > 0 or e.hi < 0)
    # p of "Δ above lo" (one side, doubled) at the interval's lower end is 0.05
    assert e.p_value(e.lo, side=1) == pytest.approx(0.05, rel=1e-9)
    assert e.p_value(e.hi, side=-1) == pytest.approx(0.05, rel=1e-9)
    flat = mean_over_seeds([0.3] * 5)
    assert flat.se == 0.0 and flat.p_value() == 0.0 and flat.p_value(0.3) == 1.0
    assert math.isnan(mean_over_seeds(x, PERCENTILE).p_value())
    assert math.isnan(mean_over_seeds([0.3]).p_value())


def test_an_unknown_interval_method_is_refused_with_its_name() -> None:
    with pytest.raises(ValueError, match=r"^method = 'bca': must be one of "):
        mean_over_seeds([1.0, 2.0], "bca")
