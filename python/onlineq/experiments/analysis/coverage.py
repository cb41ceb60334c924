"""How often a 95 % interval of a mean over seeds covers the true mean, at this project's seed
counts: a Monte Carlo coverage study of the interval methods (issue 31, "intervals that cover").

Data shaped like ours (`SHAPES`): per-seed values that are normal, skewed (a goal-rate-like
mixture: most robots near 1, some spread below) and bimodal (most robots good, some looping, as
Table 3's); n = 3, 5, 10 seeds (`SEED_COUNTS`). Methods (`METHODS`): the percentile bootstrap
the verdicts use today (`scipy.stats.bootstrap`, ``method="percentile"``), BCa and the basic
bootstrap (the same SciPy call), and Student's t on the per-seed values (`scipy.stats.t`). Each
cell of the table is the fraction of `REPLICATES` simulated data sets whose interval contains
the shape's exact mean (Monte Carlo standard error about 0.3 points at 95 %).

    python -m onlineq.experiments.analysis.coverage           # the table, as in docs/results.md

Every random stream is a named `numpy.random.default_rng` seeded from `SEED`; the table is the
same on every run.

# References
Efron & Tibshirani (1993), *An Introduction to the Bootstrap*, ch. 12-14 (percentile, BCa);
Agarwal et al. (2021), *Deep RL at the edge of the statistical precipice* (few-seed intervals).
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

__all__ = ["METHODS", "SEED_COUNTS", "SHAPES", "Shape", "coverage", "coverage_table", "main"]

SEED = 20261220
"""Seed of the study's generators (data and resamples)."""
REPLICATES = 4000
"""Simulated data sets per cell."""
RESAMPLES = 2000
"""Bootstrap resamples per interval (the verdicts use 10,000; coverage barely depends on it)."""
SEED_COUNTS = (3, 5, 10)
"""Seeds per data set: the DQN baseline's 3, the robustness table's 5, the reproduction's 10."""


@dataclass(frozen=True)
class Shape:
    """A distribution of per-seed values: a sampler and its exact mean."""

    name: str
    mean: float
    draw: Callable[[np.random.Generator, tuple[int, int]], np.ndarray]


def _normal(rng: np.random.Generator, size: tuple[int, int]) -> np.ndarray:
    return rng.normal(0.0, 1.0, size)


def _goal_rates(rng: np.random.Generator, size: tuple[int, int]) -> np.ndarray:
    """80 %: Beta(40, 1) (a robot near 1); 20 %: Beta(2, 2) (one spread below)."""
    good = rng.random(size) < 0.8
    return np.where(good, rng.beta(40.0, 1.0, size), rng.beta(2.0, 2.0, size))


def _bimodal(rng: np.random.Generator, size: tuple[int, int]) -> np.ndarray:
    """70 %: N(0.95, 0.01) (a good robot); 30 %: N(0.6, 0.05) (one that loops)."""
    good = rng.random(size) < 0.7
    return np.where(good, rng.normal(0.95, 0.01, size), rng.normal(0.6, 0.05, size))


SHAPES: tuple[Shape, ...] = (
    Shape("normal", 0.0, _normal),
    Shape("skewed (goal-rate mixture)", 0.8 * 40 / 41 + 0.2 * 0.5, _goal_rates),
    Shape("bimodal (good or looping)", 0.7 * 0.95 + 0.3 * 0.6, _bimodal),
)


def _bootstrap(method: str) -> Callable[[np.ndarray, np.random.Generator], np.ndarray]:
    def interval(x: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        from scipy import stats as sps

        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # degenerate data sets are counted as they come
            res = sps.bootstrap(
                (x,),
                np.mean,
                axis=-1,
                vectorized=True,
                n_resamples=RESAMPLES,
                confidence_level=0.95,
                method=method,
                rng=rng,
                batch=200,
            )
        return np.stack([res.confidence_interval.low, res.confidence_interval.high])

    return interval


def _student_t(x: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    from scipy import stats as sps

    n = x.shape[-1]
    m, se = x.mean(axis=-1), x.std(axis=-1, ddof=1) / np.sqrt(n)
    half = sps.t.ppf(0.975, n - 1) * se
    return np.stack([m - half, m + half])


METHODS: dict[str, Callable[[np.ndarray, np.random.Generator], np.ndarray]] = {
    "percentile bootstrap (today's)": _bootstrap("percentile"),
    "BCa bootstrap": _bootstrap("BCa"),
    "basic bootstrap": _bootstrap("basic"),
    "Student t": _student_t,
}


def coverage(shape: Shape, n: int, method: str, replicates: int = REPLICATES) -> float:
    """The fraction of `replicates` data sets of `n` seeds whose 95 % interval covers the mean."""
    key = [SEED, SEED_COUNTS.index(n) if n in SEED_COUNTS else n, SHAPES.index(shape)]
    data = shape.draw(np.random.default_rng([*key, 0]), (replicates, n))
    lo, hi = METHODS[method](data, np.random.default_rng([*key, 1]))
    return float(np.mean((lo <= shape.mean) & (shape.mean <= hi)))


def coverage_table(replicates: int = REPLICATES) -> str:
    """The Markdown table: a row per method and shape, a column per seed count."""
    head = "| method | data | " + " | ".join(f"n = {n}" for n in SEED_COUNTS) + " |"
    rows = [head, "|---|---|" + "---:|" * len(SEED_COUNTS)]
    for method in METHODS:
        for shape in SHAPES:
            cells = [f"{100 * coverage(shape, n, method, replicates):.1f} %" for n in SEED_COUNTS]
            rows.append(f"| {method} | {shape.name} | " + " | ".join(cells) + " |")
    return "\n".join(rows)


def main() -> None:
    """Prints the table (about a minute on two cores)."""
    print(coverage_table())


if __name__ == "__main__":
    main()
