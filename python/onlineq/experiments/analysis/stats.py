"""Statistics for the report: success rates with intervals, and measured comparisons.

The paper trained one robot per (η, λ) cell. With ``--seeds N`` there are N per cell. A *rate* is
the fraction of robots (cells × seeds) whose final payoff exceeds 0.95. Intervals are 95 %:

- `wilson`: the Wilson score interval of one proportion (Wilson 1927; statsmodels);
- `newcombe_diff`: Newcombe's hybrid score interval (his method 10, 1998) for the difference of
  two proportions, built from the two Wilson intervals (statsmodels). It treats the two groups
  as independent samples; the groups here are paired by cell, for which it is conservative.

A comparison is stated as *measured*: "A − B = +0.31 [0.12, 0.47]"; it is called a difference only
when the interval excludes 0.

The verdicts on these estimates are `verdicts.judge`'s (one rule and one degenerate-case
policy for every verdict; `MIN_JUDGED_SEEDS` is here). Intervals over seeds are by
`INTERVAL_METHOD` (Student t with the jackknife standard error, issue 31) unless one is named.
`by_cell` bootstraps any statistic of the per-cell means of (cells, seeds) arrays (the spread of a
grid, differences of spreads); `pointwise_band` gives the bands of curves over seeds.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

__all__ = [
    "BOOTSTRAP_BATCH",
    "BOOTSTRAP_RESAMPLES",
    "BOOTSTRAP_SEED",
    "INTERVAL_METHOD",
    "INTERVAL_METHODS",
    "MIN_JUDGED_SEEDS",
    "PERCENTILE",
    "STUDENT_T",
    "Z95",
    "Comparison",
    "Estimate",
    "Rate",
    "by_cell",
    "cell_mean",
    "cell_means",
    "compare",
    "mean_by_cell",
    "mean_diff_by_cell",
    "mean_over_seeds",
    "newcombe_diff",
    "paired_by_cell",
    "paired_diff",
    "pointwise_band",
    "replicate_bootstrap",
    "replicate_bootstrap_batched",
    "seed_bootstrap",
    "spread_by_cell",
    "spread_diff_by_cell",
    "wilson",
]

Z95 = 1.959963984540054
"""The standard normal 97.5 % quantile."""


def wilson(successes: int, n: int, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval for `successes` out of `n` (``(0, 1)`` when n = 0), from
    `statsmodels.stats.proportion.proportion_confint` (``method="wilson"``); the ends are exactly 0
    with no success and exactly 1 with no failure."""
    from scipy.stats import norm
    from statsmodels.stats.proportion import proportion_confint

    if n < 0 or successes < 0 or successes > n:
        raise ValueError(f"successes = {successes}, n = {n}: need 0 <= successes <= n")
    if n == 0:
        return (0.0, 1.0)
    alpha = 2.0 * float(norm.sf(z))
    lo, hi = proportion_confint(successes, n, alpha=alpha, method="wilson")
    p = successes / n
    lower = 0.0 if successes == 0 else max(0.0, min(p, float(lo)))
    upper = 1.0 if successes == n else min(1.0, max(p, float(hi)))
    return (lower, upper)


def newcombe_diff(s1: int, n1: int, s2: int, n2: int, z: float = Z95) -> tuple[float, float]:
    """Newcombe's hybrid score interval (method 10) for p1 − p2, from
    `statsmodels.stats.proportion.confint_proportions_2indep` (``method="newcomb"``)."""
    from scipy.stats import norm
    from statsmodels.stats.proportion import confint_proportions_2indep

    if n1 == 0 or n2 == 0:
        return (-1.0, 1.0)
    alpha = 2.0 * float(norm.sf(z))
    lo, hi = confint_proportions_2indep(
        s1, n1, s2, n2, method="newcomb", compare="diff", alpha=alpha
    )
    return (max(-1.0, float(lo)), min(1.0, float(hi)))


@dataclass(frozen=True)
class Rate:
    """`successes` out of `n`, with its Wilson 95 % interval."""

    successes: int
    n: int

    @property
    def p(self) -> float:
        """The observed proportion (0 when n = 0)."""
        return self.successes / self.n if self.n else 0.0

    @property
    def ci(self) -> tuple[float, float]:
        """Wilson 95 % interval."""
        return wilson(self.successes, self.n)

    def text(self) -> str:
        """``"24/36 = 0.67 [0.50, 0.80]"``."""
        lo, hi = self.ci
        return f"{self.successes}/{self.n} = {self.p:.2f} [{lo:.2f}, {hi:.2f}]"


@dataclass(frozen=True)
class Comparison:
    """A measured difference of two rates, with Newcombe's 95 % interval."""

    label_a: str
    a: Rate
    label_b: str
    b: Rate

    @property
    def diff(self) -> float:
        """p_a − p_b."""
        return self.a.p - self.b.p

    @property
    def ci(self) -> tuple[float, float]:
        """Newcombe 95 % interval of p_a − p_b."""
        return newcombe_diff(self.a.successes, self.a.n, self.b.successes, self.b.n)

    @property
    def verdict(self) -> str:
        """``"higher"``, ``"lower"`` or ``"no clear difference"`` (the interval contains 0)."""
        lo, hi = self.ci
        if lo > 0:
            return "higher"
        if hi < 0:
            return "lower"
        return "no clear difference"

    def text(self) -> str:
        """One sentence with the numbers."""
        lo, hi = self.ci
        return (
            f"{self.label_a} {self.a.text()} vs {self.label_b} {self.b.text()}: difference "
            f"{self.diff:+.2f} [{lo:+.2f}, {hi:+.2f}] ({self.verdict})"
        )


def compare(label_a: str, a: Rate, label_b: str, b: Rate) -> Comparison:
    """A `Comparison` of rate `a` against rate `b`."""
    return Comparison(label_a, a, label_b, b)


# -- intervals over seeds (bootstrap, SciPy) -----------------------------------------------------

BOOTSTRAP_RESAMPLES = 10_000
"""Resamples of every bootstrap interval."""
BOOTSTRAP_SEED = 20261215
"""Seed of the bootstrap's own generator (`numpy.random.default_rng`), so intervals are
reproducible bit for bit."""


STUDENT_T = "Student t, jackknife standard error over seeds"
"""The interval of the verdicts (issue 31, chosen by measured coverage, docs/results.md "How
often these intervals cover"): ``value ± t(0.975, n − 1) · se`` with ``se`` the jackknife
(delete-one-seed) standard error of the statistic. For a mean of per-seed values (a mean of
per-seed paired differences) the jackknife standard error is exactly ``s / √n``, so the interval
is Student's t on those values; for other statistics (a spread over cells, a mean over cells
with NaN cells left out) it is the same formula with the jackknife's standard error."""
PERCENTILE = "percentile bootstrap"
"""The 95 % percentile bootstrap of `scipy.stats.bootstrap` over seeds (`BOOTSTRAP_RESAMPLES`
from `BOOTSTRAP_SEED`): the verdicts' method until issue 31, kept by name."""
INTERVAL_METHODS = (STUDENT_T, PERCENTILE)
"""The interval methods by name (the ``method`` argument of every estimator here)."""
INTERVAL_METHOD = STUDENT_T
"""The method of every interval over seeds unless one is named: the one choice (issue 31)."""


@dataclass(frozen=True)
class Estimate:
    """A statistic over seeds with its 95 % interval by `method` (`INTERVAL_METHOD` unless named).

    One policy for the degenerate cases (issue 31), the same for every estimator: with no seed,
    everything is NaN; with one seed, the interval is the point (shown, never judged:
    `verdicts.judge` wants ≥ `MIN_JUDGED_SEEDS`); when every seed gives the same value, the
    interval is the point (zero spread: Student's t with a zero standard error, and judged like any
    interval); when the statistic has no value on some resample or leave-one-seed-out subset (a
    grid whose only finite run of a cell is left out) or an infinite one, the bounds are NaN: no
    interval, "not judged"."""

    value: float
    lo: float
    hi: float
    n: int
    """Seeds the statistic was computed over."""
    method: str = INTERVAL_METHOD
    """The interval's method (one of `INTERVAL_METHODS`)."""
    se: float = math.nan
    """The standard error behind a Student-t interval (NaN for the percentile bootstrap)."""

    def text(self, digits: int = 3, scale: float = 1.0) -> str:
        """``"53.1 [50.2, 55.8]"`` (values times `scale`)."""
        if not math.isfinite(self.value):
            return "—"
        v, lo, hi = (x * scale for x in (self.value, self.lo, self.hi))
        if not (math.isfinite(lo) and math.isfinite(hi)):
            return f"{v:.{digits}f} [no interval]"
        return f"{v:.{digits}f} [{lo:.{digits}f}, {hi:.{digits}f}]"

    def as_dict(self) -> dict[str, Any]:
        """The numbers, for JSON (the method's name with them)."""
        return {"value": self.value, "ci95": [self.lo, self.hi], "n": self.n, "method": self.method}

    def p_value(self, null: float = 0.0, side: int = 0) -> float:
        """The p-value of "Δ = `null`" that matches the interval: Student's t with ``n − 1``
        degrees of freedom on ``(value − null) / se``; two-sided for ``side = 0``, and for
        ``side = ±1`` twice the one-sided p of "Δ on the `side` of `null`" (so p < 0.05 exactly
        when the 95 % interval lies on that side). A zero standard error gives 0 (1 if the value
        is the null, or on the other side). NaN without a Student-t interval (the percentile
        bootstrap has no matching p-value here), with fewer than two seeds or no finite bound."""
        from scipy.stats import t as student

        ok = math.isfinite(self.lo) and math.isfinite(self.hi) and math.isfinite(self.se)
        if self.method != STUDENT_T or self.n < 2 or not ok:
            return math.nan
        d = self.value - null
        if side != 0:
            d *= side
        if self.se == 0.0:
            return 0.0 if (d > 0 if side else d != 0) else 1.0
        tv = d / self.se
        return float(min(1.0, 2.0 * student.sf(tv if side else abs(tv), self.n - 1)))


def _check_method(method: str) -> None:
    if method not in INTERVAL_METHODS:
        raise ValueError(f"method = {method!r}: must be one of {', '.join(INTERVAL_METHODS)}")


def _interval(
    method: str,
    data: Sequence[Any],
    statistic: Any,
    value: float,
    n: int,
    leave_one_out: Callable[[], Any],
    **kw: Any,
) -> Estimate:
    """`value` with its 95 % interval by `method`: Student t from the jackknife over the
    statistic's `leave_one_out` values (n of them, seed k left out of the k-th), or the percentile
    bootstrap (`_percentile_interval` over `data`, `kw` as SciPy takes them)."""
    _check_method(method)
    if method == PERCENTILE:
        return _percentile_interval(data, statistic, value, n, **kw)
    return _student_t_interval(value, n, leave_one_out())


def _student_t_interval(value: float, n: int, loo: Any) -> Estimate:
    """`value` ± t(0.975, n − 1) times the jackknife standard error of the n leave-one-out
    values `loo`; NaN bounds when one of them is not finite (no interval)."""
    import numpy as np
    from scipy.stats import t as student

    loo = np.asarray(loo, dtype=np.float64).reshape(-1)
    if loo.size != n or not np.all(np.isfinite(loo)):
        return Estimate(value, math.nan, math.nan, n, STUDENT_T)
    se = float(math.sqrt((n - 1) / n * float(np.sum((loo - loo.mean()) ** 2))))
    if se <= 1e-12 * max(1.0, abs(value)):  # every seed the same (rounding aside)
        se = 0.0
    half = float(student.ppf(0.975, n - 1)) * se
    return Estimate(value, value - half, value + half, n, STUDENT_T, se)


def _percentile_interval(
    data: Sequence[Any], statistic: Any, value: float, n: int, **kw: Any
) -> Estimate:
    """`value` with the 95 % percentile-bootstrap interval of `scipy.stats.bootstrap` over `data`
    (`BOOTSTRAP_RESAMPLES` resamples from `BOOTSTRAP_SEED`; `kw` as SciPy takes them); NaN bounds
    when some resamples have no value."""
    import numpy as np
    from scipy import stats as sps

    with warnings.catch_warnings():
        # resamples without a value are handled below, not warned about
        warnings.simplefilter("ignore", sps.DegenerateDataWarning)
        res = sps.bootstrap(
            data,
            statistic,
            n_resamples=BOOTSTRAP_RESAMPLES,
            confidence_level=0.95,
            method="percentile",
            rng=np.random.default_rng(BOOTSTRAP_SEED),
            **kw,
        )
    lo, hi = (float(x) for x in res.confidence_interval)
    if not (math.isfinite(lo) and math.isfinite(hi)):
        # Some resamples have no value (e.g. every cell NaN in them: a grid whose only finite
        # run is left out): the interval is undefined, not the point (which would be judged).
        return Estimate(value, math.nan, math.nan, n, PERCENTILE)
    return Estimate(value, min(lo, value), max(hi, value), n, PERCENTILE)


def _loo_indices(n: int) -> Any:
    """(n, n − 1) replicate indices: row k is every index but k."""
    import numpy as np

    idx = np.arange(n)
    return np.stack([np.delete(idx, k) for k in range(n)])


def seed_bootstrap(
    samples: Sequence[Sequence[float]],
    statistic: Callable[..., Any],
    method: str = INTERVAL_METHOD,
) -> Estimate:
    """`statistic(*samples)` with a 95 % interval over the seeds by `method` (`Estimate`).

    `samples` are equally long per-seed sequences (element k of each belongs to seed k; NaN
    seeds are dropped from all of them); `statistic(*arrays, axis)` must reduce along `axis`
    (vectorised, as `scipy.stats.bootstrap` calls it). The seeds are paired: one draw of seed
    indices (a bootstrap resample, or all seeds but one for the jackknife) serves every sample.
    """
    import numpy as np

    arrays = [np.asarray(s, dtype=np.float64) for s in samples]
    if len({len(a) for a in arrays}) != 1:
        raise ValueError("seed_bootstrap: samples of different lengths")
    keep = np.all([np.isfinite(a) for a in arrays], axis=0) if arrays[0].size else []
    arrays = [a[keep] for a in arrays]
    n = int(arrays[0].size)
    _check_method(method)
    if n == 0:
        return Estimate(math.nan, math.nan, math.nan, 0, method)
    value = float(statistic(*arrays, axis=-1))
    if n == 1 or all(np.all(a == a[0]) for a in arrays):
        se = 0.0 if n > 1 and method == STUDENT_T else math.nan
        return Estimate(value, value, value, n, method, se)
    loo = _loo_indices(n)
    return _interval(
        method,
        arrays,
        statistic,
        value,
        n,
        lambda: statistic(*(a[loo] for a in arrays), axis=-1),
        paired=True,
        vectorized=True,
    )


def paired_diff(a: Sequence[float], b: Sequence[float], method: str = INTERVAL_METHOD) -> Estimate:
    """The mean over seeds of ``a[k] − b[k]`` (paired by seed k) with its interval (seeds where
    either is NaN are left out); Student's t on the per-seed differences by default."""
    import numpy as np

    return seed_bootstrap([a, b], lambda x, y, axis: np.mean(x - y, axis=axis), method)


def mean_over_seeds(values: Sequence[float], method: str = INTERVAL_METHOD) -> Estimate:
    """The mean over seeds with its interval (Student's t on the values by default)."""
    import numpy as np

    return seed_bootstrap([values], lambda x, axis: np.mean(x, axis=axis), method)


def replicate_bootstrap(
    n: int, statistic: Callable[[Any], float], method: str = INTERVAL_METHOD
) -> Estimate:
    """`statistic(indices)` over replicate indices ``0 .. n-1`` with a 95 % interval by `method`:
    the jackknife's Student t (`statistic` of every index but one, n times) or the percentile
    bootstrap (resampling the indices, `scipy.stats.bootstrap` on the index array).

    This is how statistics over whole grids are bootstrapped: `statistic` selects the replicates
    `indices` of every cell of its own arrays, so each resample is one draw of replicate indices
    applied to every cell (runs of different cells are independent, so the pairing of replicate
    indices across cells is arbitrary and harmless).
    """
    import numpy as np

    _check_method(method)
    if n == 0:
        return Estimate(math.nan, math.nan, math.nan, 0, method)
    idx = np.arange(n)
    value = float(statistic(idx))
    if n == 1:
        return Estimate(value, value, value, 1, method)
    return _interval(
        method,
        (idx,),
        lambda i: statistic(np.asarray(i, dtype=np.intp)),
        value,
        n,
        lambda: [statistic(row) for row in _loo_indices(n)],
        vectorized=False,
    )


def paired_by_cell(a: Any, b: Any, method: str = INTERVAL_METHOD) -> Estimate:
    """The mean over (η, λ) cells of the per-cell difference of means, ``mean_c (mean_s a[c, s]
    − mean_s b[c, s])``, for two arrays of shape (cells, seeds) paired by cell, with its 95 %
    interval over seeds (`replicate_bootstrap`). NaN entries (e.g. diverged runs
    where a value is undefined) are left out of their cell's mean."""
    import numpy as np

    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    if a.shape != b.shape or a.ndim != 2:
        raise ValueError(
            f"paired_by_cell: need two (cells, seeds) arrays, got {a.shape}, {b.shape}"
        )

    def stat(i: Any) -> float:
        with np.errstate(invalid="ignore"):
            d = _nanmean_rows(a[:, i]) - _nanmean_rows(b[:, i])
        d = d[np.isfinite(d)]
        return float(d.mean()) if d.size else math.nan

    return replicate_bootstrap(a.shape[1], stat, method)


def mean_by_cell(a: Any, method: str = INTERVAL_METHOD) -> Estimate:
    """``mean_c mean_s a[c, s]`` for an array of shape (cells, seeds), with its 95 % interval
    over seeds."""
    import numpy as np

    a = np.asarray(a, dtype=np.float64)

    def stat(i: Any) -> float:
        m = _nanmean_rows(a[:, i])
        m = m[np.isfinite(m)]
        return float(m.mean()) if m.size else math.nan

    return replicate_bootstrap(a.shape[1], stat, method)


def cell_means(a: Any) -> Any:
    """The mean of each row (cell) of a (cells, seeds) array over its finite entries (NaN for a
    cell without one), without warnings."""
    import numpy as np

    return _nanmean_rows(np.asarray(a, dtype=np.float64))


def _nanmean_rows(x: Any) -> Any:
    """Row means over the finite entries (NaN for a row without one), without warnings."""
    import numpy as np

    ok = np.isfinite(x)
    n = ok.sum(axis=1)
    s = np.where(ok, x, 0.0).sum(axis=1)
    return np.divide(s, n, out=np.full(len(x), np.nan), where=n > 0)


def replicate_bootstrap_batched(
    n: int, statistic: Callable[[Any], Any], method: str = INTERVAL_METHOD
) -> Estimate:
    """`replicate_bootstrap` for a vectorised statistic: ``statistic(indices)`` takes an integer
    array of shape (resamples, n) of replicate indices and returns one value per resample. The
    same resamples (`scipy.stats.bootstrap`, `BOOTSTRAP_SEED`), so the same interval, in a few
    array operations instead of one Python call per resample; the jackknife's n subsets in one
    call."""
    import numpy as np

    _check_method(method)
    if n == 0:
        return Estimate(math.nan, math.nan, math.nan, 0, method)
    idx = np.arange(n)
    value = float(np.asarray(statistic(idx[None, :]))[0])
    if n == 1:
        return Estimate(value, value, value, 1, method)

    def stat(i: Any, axis: int = -1) -> Any:
        i = np.moveaxis(np.asarray(i, dtype=np.intp), axis, -1)
        return np.asarray(statistic(i.reshape(-1, n)), dtype=np.float64).reshape(i.shape[:-1])

    return _interval(
        method,
        (idx,),
        stat,
        value,
        n,
        lambda: statistic(_loo_indices(n)),
        vectorized=True,
        batch=BOOTSTRAP_BATCH,
    )


BOOTSTRAP_BATCH = 1000
"""Resamples evaluated at once by `replicate_bootstrap_batched` (bounds its memory)."""


def by_cell(
    arrays: Sequence[Any], statistic: Callable[[list[Any]], Any], method: str = INTERVAL_METHOD
) -> Estimate:
    """`statistic` of the per-cell means of equally shaped (cells, seeds) arrays, with its 95 %
    interval over seeds (one draw of replicate indices serves every cell of every
    array, as in `replicate_bootstrap`). `statistic` gets one (cells, resamples) array of cell
    means per array (NaN where a cell has no finite value) and returns one value per resample."""
    import numpy as np

    arrs = [np.asarray(a, dtype=np.float64) for a in arrays]
    if not arrs or arrs[0].ndim != 2 or any(a.shape != arrs[0].shape for a in arrs):
        raise ValueError(
            f"by_cell: need equally shaped (cells, seeds) arrays, got {[a.shape for a in arrs]}"
        )

    def stat(i: Any) -> Any:  # i: (resamples, seeds)
        return statistic([_nanmean_last(a[:, i]) for a in arrs])

    return replicate_bootstrap_batched(arrs[0].shape[1], stat, method)


def _nanmean_last(x: Any) -> Any:
    """Means over the last axis of the finite entries (NaN where there is none)."""
    import numpy as np

    ok = np.isfinite(x)
    n = ok.sum(axis=-1)
    s = np.where(ok, x, 0.0).sum(axis=-1)
    return np.divide(s, n, out=np.full(n.shape, np.nan), where=n > 0)


def _mean_cells(m: Any) -> Any:
    """Mean over the finite cells (axis 0) of (cells, resamples) cell means."""
    return _nanmean_last(m.T)


def _sd_cells(m: Any) -> Any:
    """Standard deviation (ddof = 0) over the finite cells (axis 0); NaN with fewer than two."""
    import numpy as np

    ok = np.isfinite(m)
    k = ok.sum(axis=0)
    mean = _mean_cells(m)
    dev = np.where(ok, m - mean, 0.0)
    var = np.divide((dev**2).sum(axis=0), k, out=np.full(k.shape, np.nan), where=k > 1)
    return np.sqrt(var)


def mean_diff_by_cell(a: Any, b: Any, method: str = INTERVAL_METHOD) -> Estimate:
    """`paired_by_cell` (the mean over cells of the per-cell difference of seed means, cells
    where either side has no finite value left out), vectorised (`by_cell`): the same value and
    interval."""
    return by_cell([a, b], lambda m: _mean_cells(m[0] - m[1]), method)


def cell_mean(a: Any, method: str = INTERVAL_METHOD) -> Estimate:
    """`mean_by_cell` (the mean over cells of the seed means), vectorised: the same numbers."""
    return by_cell([a], lambda m: _mean_cells(m[0]), method)


def spread_by_cell(a: Any, method: str = INTERVAL_METHOD) -> Estimate:
    """The spread of a grid: the standard deviation over cells (ddof = 0) of the cells' mean
    values, for a (cells, seeds) array, with its 95 % interval over seeds."""
    return by_cell([a], lambda m: _sd_cells(m[0]), method)


def spread_diff_by_cell(a: Any, b: Any, method: str = INTERVAL_METHOD) -> Estimate:
    """``spread(a) − spread(b)`` (see `spread_by_cell`) for two grids of the same cells, with its
    95 % interval over seeds (the same replicate indices for both)."""
    return by_cell([a, b], lambda m: _sd_cells(m[0]) - _sd_cells(m[1]), method)


MIN_JUDGED_SEEDS = 5
"""Fewer seeds than this: a finding is shown but not judged (docs/results.md)."""


BAND_RESAMPLES = 2000
"""Resamples of a curve's pointwise band (a picture, not a reported interval)."""


def pointwise_band(y: Any) -> tuple[Any, Any, Any]:
    """Mean over seeds of curves ``y[seed, point]`` with a pointwise 95 % percentile-bootstrap band
    over seeds (`scipy.stats.bootstrap` along axis 0, `BAND_RESAMPLES` resamples): (mean, lo, hi).
    With one seed the band is the curve itself."""
    import numpy as np
    from scipy import stats as sps

    y = np.asarray(y, dtype=np.float64)
    if y.ndim != 2 or y.shape[0] == 0:
        raise ValueError(f"pointwise_band: need a (seeds, points) array, got {y.shape}")
    mean = y.mean(axis=0)
    if y.shape[0] == 1 or np.all(y == y[0]):
        return mean, mean.copy(), mean.copy()
    res = sps.bootstrap(
        (y,),
        np.mean,
        axis=0,
        vectorized=True,
        n_resamples=BAND_RESAMPLES,
        confidence_level=0.95,
        method="percentile",
        rng=np.random.default_rng(BOOTSTRAP_SEED),
    )
    lo, hi = (np.asarray(x, dtype=np.float64) for x in res.confidence_interval)
    flat = ~(np.isfinite(lo) & np.isfinite(hi))  # points where every seed agrees
    lo[flat], hi[flat] = mean[flat], mean[flat]
    return mean, np.minimum(lo, mean), np.maximum(hi, mean)


def __getattr__(name: str) -> Any:
    """`judge` and `judge_noninferior` moved to `verdicts` (issue 31: one judge for every
    verdict): the old names forward there with a `DeprecationWarning` until onlineq 1.2."""
    if name not in ("judge", "judge_noninferior"):
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    import importlib

    # looked up by name, not imported: `verdicts` imports this module
    verdicts = importlib.import_module("onlineq.experiments.analysis.verdicts")
    warnings.warn(
        f"{__name__}.{name} moved to {verdicts.__name__}.{name} (the old name goes in onlineq 1.2)",
        DeprecationWarning,
        stacklevel=2,
    )
    return getattr(verdicts, name)
