"""Matplotlib helpers for the paper's figures: η × λ contours and smoothed training curves.

Figures are built with `matplotlib.figure.Figure` (no pyplot, no global state, no display), so they
work headless and in worker processes.

Curves are smoothed with a centred moving average over `smoothing_window(trials)` trials
(``trials // 100``, at least 10: 500 trials for the paper's 50,000); the paper does not say how its
curves were smoothed. "Normalised steps" is steps per trial / the maximum trial length, dotted,
as in Figs. 4, 5 and 8.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

__all__ = [
    "CONTOUR_LEVELS",
    "contour",
    "curves",
    "moving_average",
    "new_figure",
    "save",
    "smoothing_window",
]

CONTOUR_LEVELS = np.linspace(0.0, 1.0, 11)
"""Payoff levels of every contour plot (payoffs lie in [0, 1]), so plots compare at a glance."""


def smoothing_window(trials: int) -> int:
    """Trials averaged per point of a training curve: ``trials // 100``, at least 10."""
    return max(1, min(trials, max(10, trials // 100)))


def moving_average(x: np.ndarray, window: int) -> np.ndarray:
    """Mean of each run of `window` consecutive values (length ``len(x) - window + 1``)."""
    x = np.asarray(x, dtype=np.float64)
    window = max(1, min(window, len(x)))
    if len(x) == 0:
        return x
    c = np.concatenate([[0.0], np.cumsum(x)])
    return (c[window:] - c[:-window]) / window


def new_figure(width: float, height: float) -> Any:
    """A headless figure of the given size in inches."""
    from matplotlib.figure import Figure

    return Figure(figsize=(width, height), layout="constrained")


def save(fig: Any, path: Path) -> Path:
    """Saves `fig` as PNG (via a temporary file, atomically) and returns the path."""
    from .store import atomic_write

    atomic_write(path, lambda p: fig.savefig(p, dpi=110, format="png"), suffix=".png")
    return path


def contour(
    ax: Any,
    etas: list[float],
    lams: list[float],
    z: np.ndarray,
    marked: tuple[float, float] | None = None,
    title: str = "",
    failed: np.ndarray | None = None,
) -> Any:
    """Filled contour of `z[lam_index, eta_index]` over η (x) and λ (y), grid points marked.

    Every grid point is a dot; `marked` (η, λ) is a ``+`` (the sample curve's cell); cells where
    `failed` is true (diverged runs, no value) are a red ``x``.
    """
    zm = np.ma.masked_invalid(np.asarray(z, dtype=np.float64))
    cs = None
    if zm.count() >= 4 and len(etas) > 1 and len(lams) > 1:
        cs = ax.contourf(etas, lams, zm, levels=CONTOUR_LEVELS, cmap="viridis", extend="neither")
        ax.contour(etas, lams, zm, levels=[0.95], colors="white", linewidths=1.0)
    ee, ll = np.meshgrid(etas, lams)
    ax.plot(ee.ravel(), ll.ravel(), "k.", ms=4, clip_on=False, zorder=5)
    if failed is not None and np.any(failed):
        ax.plot(ee[failed], ll[failed], "rx", ms=7, clip_on=False, zorder=6)
    if marked is not None:
        ax.plot([marked[0]], [marked[1]], "+", color="red", ms=16, mew=2.5, clip_on=False, zorder=7)
    ax.set_xlabel("η")
    ax.set_ylabel("λ")
    ax.set_title(title, fontsize=9)
    return cs


def curves(
    ax: Any,
    x: np.ndarray,
    payoff: np.ndarray,
    steps: np.ndarray,
    max_steps: int,
    window: int,
    label: str = "",
    color: str | None = None,
    xlabel: str = "trials",
) -> None:
    """Smoothed payoff (solid) and normalised steps (dotted) against `x` (trials or updates)."""
    p = moving_average(payoff, window)
    s = moving_average(np.asarray(steps, dtype=np.float64) / max_steps, window)
    xs = moving_average(np.asarray(x, dtype=np.float64), window)
    (line,) = ax.plot(xs, p, "-", color=color, lw=1.2, label=f"{label} payoff".strip())
    ax.plot(xs, s, ":", color=line.get_color(), lw=1.2, label=f"{label} steps/max".strip())
    ax.set_ylim(0, 1.02)
    ax.set_xlabel(xlabel)
    ax.grid(alpha=0.3)
