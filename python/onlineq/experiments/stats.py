"""Statistics for the report: success rates with intervals, and measured comparisons.

The paper trained one robot per (η, λ) cell. With ``--seeds N`` there are N per cell. A *rate* is
the fraction of robots (cells × seeds) whose final payoff exceeds 0.95. Intervals are 95 %:

- `wilson`: the Wilson score interval of one proportion (Wilson 1927; statsmodels);
- `newcombe_diff`: Newcombe's hybrid score interval (his method 10, 1998) for the difference of
  two proportions, built from the two Wilson intervals (statsmodels). It treats the two groups
  as independent samples; the groups here are paired by cell, for which it is conservative.

A comparison is stated as *measured*: "A − B = +0.31 [0.12, 0.47]"; it is called a difference only
when the interval excludes 0.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

__all__ = [
    "BOOTSTRAP_RESAMPLES",
    "BOOTSTRAP_SEED",
    "Z95",
    "Comparison",
    "Estimate",
    "Rate",
    "compare",
    "mean_by_cell",
    "mean_over_seeds",
    "newcombe_diff",
    "paired_by_cell",
    "replicate_bootstrap",
    "seed_bootstrap",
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


@dataclass(frozen=True)
class Estimate:
    """A statistic over seeds with its 95 % percentile-bootstrap interval (`scipy.stats.bootstrap`,
    resampling the seeds). With one seed, or when every resample gives the same value, the interval
    is the point itself; with none, everything is NaN."""

    value: float
    lo: float
    hi: float
    n: int
    """Seeds the statistic was computed over."""

    def text(self, digits: int = 3, scale: float = 1.0) -> str:
        """``"53.1 [50.2, 55.8]"`` (values times `scale`)."""
        if not math.isfinite(self.value):
            return "—"
        v, lo, hi = (x * scale for x in (self.value, self.lo, self.hi))
        return f"{v:.{digits}f} [{lo:.{digits}f}, {hi:.{digits}f}]"

    def as_dict(self) -> dict[str, float | int]:
        """The numbers, for JSON."""
        return {"value": self.value, "ci95": [self.lo, self.hi], "n": self.n}  # type: ignore[dict-item]


def seed_bootstrap(samples: Sequence[Sequence[float]], statistic: Callable[..., Any]) -> Estimate:
    """`statistic(*samples)` with a 95 % interval from resampling the seeds jointly.

    `samples` are equally long per-seed sequences (element k of each belongs to seed k; NaN
    seeds are dropped from all of them); `statistic(*arrays, axis)` must reduce along `axis`
    (vectorised, as `scipy.stats.bootstrap` calls it). The resampling is paired: one draw of seed
    indices serves every sample.
    """
    import numpy as np
    from scipy import stats as sps

    arrays = [np.asarray(s, dtype=np.float64) for s in samples]
    if len({len(a) for a in arrays}) != 1:
        raise ValueError("seed_bootstrap: samples of different lengths")
    keep = np.all([np.isfinite(a) for a in arrays], axis=0) if arrays[0].size else []
    arrays = [a[keep] for a in arrays]
    n = int(arrays[0].size)
    if n == 0:
        return Estimate(math.nan, math.nan, math.nan, 0)
    value = float(statistic(*arrays, axis=-1))
    if n == 1 or all(np.all(a == a[0]) for a in arrays):
        return Estimate(value, value, value, n)
    res = sps.bootstrap(
        arrays,
        statistic,
        paired=True,
        vectorized=True,
        n_resamples=BOOTSTRAP_RESAMPLES,
        confidence_level=0.95,
        method="percentile",
        rng=np.random.default_rng(BOOTSTRAP_SEED),
    )
    lo, hi = (float(x) for x in res.confidence_interval)
    if not (math.isfinite(lo) and math.isfinite(hi)):  # degenerate resamples
        lo = hi = value
    return Estimate(value, min(lo, value), max(hi, value), n)


def mean_over_seeds(values: Sequence[float]) -> Estimate:
    """The mean over seeds with its bootstrap interval."""
    import numpy as np

    return seed_bootstrap([values], lambda x, axis: np.mean(x, axis=axis))


def replicate_bootstrap(n: int, statistic: Callable[[Any], float]) -> Estimate:
    """`statistic(indices)` over replicate indices ``0 .. n-1`` with a 95 % percentile-bootstrap
    interval from resampling the indices (`scipy.stats.bootstrap` on the index array).

    This is how statistics over whole grids are bootstrapped: `statistic` selects the replicates
    `indices` of every cell of its own arrays, so each resample is one draw of replicate indices
    applied to every cell (runs of different cells are independent, so the pairing of replicate
    indices across cells is arbitrary and harmless).
    """
    import numpy as np
    from scipy import stats as sps

    if n == 0:
        return Estimate(math.nan, math.nan, math.nan, 0)
    idx = np.arange(n)
    value = float(statistic(idx))
    if n == 1:
        return Estimate(value, value, value, 1)
    res = sps.bootstrap(
        (idx,),
        lambda i: statistic(np.asarray(i, dtype=np.intp)),
        vectorized=False,
        n_resamples=BOOTSTRAP_RESAMPLES,
        confidence_level=0.95,
        method="percentile",
        rng=np.random.default_rng(BOOTSTRAP_SEED),
    )
    lo, hi = (float(x) for x in res.confidence_interval)
    if not (math.isfinite(lo) and math.isfinite(hi)):
        lo = hi = value
    return Estimate(value, min(lo, value), max(hi, value), n)


def paired_by_cell(a: Any, b: Any) -> Estimate:
    """The mean over (η, λ) cells of the per-cell difference of means, ``mean_c (mean_s a[c, s]
    − mean_s b[c, s])``, for two arrays of shape (cells, seeds) paired by cell, with its 95 %
    bootstrap interval over seeds (`replicate_bootstrap`). NaN entries (e.g. diverged runs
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

    return replicate_bootstrap(a.shape[1], stat)


def mean_by_cell(a: Any) -> Estimate:
    """``mean_c mean_s a[c, s]`` for an array of shape (cells, seeds), with its 95 % bootstrap
    interval over seeds."""
    import numpy as np

    a = np.asarray(a, dtype=np.float64)

    def stat(i: Any) -> float:
        m = _nanmean_rows(a[:, i])
        m = m[np.isfinite(m)]
        return float(m.mean()) if m.size else math.nan

    return replicate_bootstrap(a.shape[1], stat)


def _nanmean_rows(x: Any) -> Any:
    """Row means over the finite entries (NaN for a row without one), without warnings."""
    import numpy as np

    ok = np.isfinite(x)
    n = ok.sum(axis=1)
    s = np.where(ok, x, 0.0).sum(axis=1)
    return np.divide(s, n, out=np.full(len(x), np.nan), where=n > 0)
