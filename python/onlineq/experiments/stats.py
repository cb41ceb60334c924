"""Statistics for the report: success rates with intervals, and measured comparisons.

The paper trained one robot per (η, λ) cell. With ``--seeds N`` there are N per cell. A *rate* is
the fraction of robots (cells × seeds) whose final payoff exceeds 0.95. Intervals are 95 %:

- `wilson`: the Wilson score interval of one proportion (Wilson 1927);
- `newcombe_diff`: Newcombe's hybrid score interval (his method 10, 1998) for the difference of
  two proportions, built from the two Wilson intervals. It treats the two groups as independent
  samples; the groups here are paired by cell, for which this interval is conservative.

A comparison is stated as *measured*: "A − B = +0.31 [0.12, 0.47]"; it is called a difference only
when the interval excludes 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["Z95", "Comparison", "Rate", "compare", "newcombe_diff", "wilson"]

Z95 = 1.959963984540054
"""The standard normal 97.5 % quantile."""


def wilson(successes: int, n: int, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval for `successes` out of `n` (``(0, 1)`` when n = 0)."""
    if n < 0 or successes < 0 or successes > n:
        raise ValueError(f"successes = {successes}, n = {n}: need 0 <= successes <= n")
    if n == 0:
        return (0.0, 1.0)
    p = successes / n
    denom = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    lower = 0.0 if successes == 0 else max(0.0, min(p, centre - half))
    upper = 1.0 if successes == n else min(1.0, max(p, centre + half))
    return (lower, upper)


def newcombe_diff(s1: int, n1: int, s2: int, n2: int, z: float = Z95) -> tuple[float, float]:
    """Newcombe's (method 10) interval for p1 − p2 from two Wilson intervals."""
    p1 = s1 / n1 if n1 else 0.0
    p2 = s2 / n2 if n2 else 0.0
    l1, u1 = wilson(s1, n1, z)
    l2, u2 = wilson(s2, n2, z)
    d = p1 - p2
    lower = d - math.sqrt((p1 - l1) ** 2 + (u2 - p2) ** 2)
    upper = d + math.sqrt((u1 - p1) ** 2 + (p2 - l2) ** 2)
    return (max(-1.0, lower), min(1.0, upper))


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
