"""Every picture onlineq draws (matplotlib, headless): rooms, rays and trajectories, the η × λ
contours and the smoothed training curves of the paper's figures.

`draw_room` is shared by the Gymnasium renderer, the CLI's `rooms` command and Fig. 7; `contour`
and `curves` draw Figs. 4-6 and 8. Figures are built with `matplotlib.figure.Figure` (no pyplot,
no global state, no display), so they work headless and in worker processes; matplotlib is
imported inside the functions, so importing this module (and the experiments) does not load it.

Curves are smoothed with a centred moving average over `smoothing_window(trials)` trials
(``trials // 100``, at least 10: 500 trials for the paper's 50,000); the paper does not say how its
curves were smoothed. "Normalised steps" is steps per trial / the maximum trial length, dotted,
as in Figs. 4, 5 and 8.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from .atomic import atomic_write
from .paper_data import SUCCESS_THRESHOLD

__all__ = [
    "CONTOUR_LEVELS",
    "band",
    "block_means",
    "contour",
    "curves",
    "draw_room",
    "forest",
    "moving_average",
    "new_figure",
    "ray_endpoints",
    "render_rgb",
    "rooms_figure",
    "save",
    "smoothing_window",
]


def ray_endpoints(
    pose: tuple[float, float, float], ranges: np.ndarray, angles_deg: list[float]
) -> np.ndarray:
    """End points (n, 2) of the range-finder rays: origin + reading · direction."""
    x, y, th = pose
    ang = th + np.radians(np.asarray(angles_deg, dtype=float))
    r = np.asarray(ranges, dtype=float)[: len(ang)]
    return np.stack([x + r * np.cos(ang), y + r * np.sin(ang)], axis=1)


def draw_room(
    ax: Any,
    room: dict[str, Any],
    pose: tuple[float, float, float] | None = None,
    robot_radius: float = 0.2,
    goal_radius: float = 0.5,
    rays: np.ndarray | None = None,
    trail: np.ndarray | None = None,
    title: str | None = None,
) -> None:
    """Draws walls, obstacles, goal, robot (with heading), rays and trail on `ax`."""
    from matplotlib.patches import Circle, Polygon, Rectangle

    size = float(room["size"])
    ax.add_patch(Rectangle((0, 0), size, size, fill=False, lw=2, color="black"))
    for ob in room["obstacles"]:
        if ob["kind"] == "polygon":
            ax.add_patch(Polygon(np.asarray(ob["vertices"]), closed=True, color="0.45"))
        else:
            ax.add_patch(Circle(tuple(ob["centre"]), ob["radius"], color="0.45"))
    gx, gy = room["goal"]
    ax.add_patch(Circle((gx, gy), goal_radius, color="tab:green", alpha=0.35))
    ax.plot([gx], [gy], marker="*", color="tab:green", ms=10)
    if trail is not None and len(trail) > 1:
        t = np.asarray(trail)
        ax.plot(t[:, 0], t[:, 1], "-", color="tab:blue", lw=1.2, alpha=0.8)
    if pose is not None:
        x, y, th = pose
        if rays is not None:
            for ex, ey in rays:
                ax.plot([x, ex], [y, ey], "-", color="tab:red", lw=0.8, alpha=0.8)
                ax.plot([ex], [ey], ".", color="tab:red", ms=4)
        ax.add_patch(Circle((x, y), robot_radius, color="tab:blue"))
        ax.plot(
            [x, x + 2.2 * robot_radius * math.cos(th)],
            [y, y + 2.2 * robot_radius * math.sin(th)],
            "-",
            color="white" if robot_radius > 0.3 else "black",
            lw=1.5,
        )
    ax.set_xlim(-0.05 * size, 1.05 * size)
    ax.set_ylim(-0.05 * size, 1.05 * size)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    if title:
        ax.set_title(title, fontsize=9)


def render_rgb(fig: Any) -> np.ndarray:
    """The figure's pixels as an (H, W, 3) uint8 array (drawn with the Agg renderer)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    if not isinstance(fig.canvas, FigureCanvasAgg):
        FigureCanvasAgg(fig)
    fig.canvas.draw()
    buf = np.asarray(fig.canvas.buffer_rgba())
    return np.array(buf[:, :, :3], dtype=np.uint8)


def rooms_figure(n: int = 6, seed: int = 0, world: Any = None, cols: int = 3) -> Any:
    """A grid of `n` random rooms (room k of the seed's "rooms" stream) with the robot's rays."""
    import json

    from matplotlib.figure import Figure

    from . import _core
    from .config import world_from

    w = world_from(world)
    rows = math.ceil(n / cols)
    fig = Figure(figsize=(3.2 * cols, 3.2 * rows), dpi=100)
    core = _core.World(w.to_core_json(), int(seed))
    for k in range(n):
        if k > 0:
            core.reset()
        room = json.loads(core.room_json())
        ax = fig.add_subplot(rows, cols, k + 1)
        raw = core.sense()
        rays = ray_endpoints(core.pose, raw, w.ray_angles_deg)
        d, ang = raw[-2], math.degrees(raw[-1])
        draw_room(
            ax,
            room,
            core.pose,
            w.robot_radius,
            w.goal_radius,
            rays,
            title=f"room {k} (seed {seed}): goal {d:.1f} at {ang:+.0f}°",
        )
    fig.tight_layout()
    return fig


# -- the paper's figures: contours and training curves ---------------------------------------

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
        ax.contour(etas, lams, zm, levels=[SUCCESS_THRESHOLD], colors="white", linewidths=1.0)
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


def forest(
    ax: Any,
    names: list[str],
    estimates: list[Any],
    scale: float = 1.0,
    target: float | None = None,
    tolerance: float | None = None,
    highlight: list[bool] | None = None,
    labels: bool = True,
) -> None:
    """A forest plot: one row per name (top to bottom), the estimate as a dot with its interval
    as a bar (`estimates` have ``value``, ``lo``, ``hi``, times `scale`), a target line with a
    green band of ± `tolerance`, highlighted rows in bold red. With `labels` False the row names
    are left off (for a panel beside another that shows them)."""
    y = np.arange(len(names))[::-1]
    marks = highlight or [False] * len(names)
    if target is not None:
        if tolerance:
            ax.axvspan(target - tolerance, target + tolerance, color="tab:green", alpha=0.15)
        ax.axvline(target, color="tab:green", lw=1.0)
    for yi, e, hot in zip(y, estimates, marks, strict=True):
        v, lo, hi = (scale * x for x in (e.value, e.lo, e.hi))
        if not np.isfinite(v):
            continue
        color = "tab:red" if hot else "tab:blue"
        ax.plot([lo, hi], [yi, yi], "-", color=color, lw=1.6 if hot else 1.0)
        ax.plot([v], [yi], "o", color=color, ms=5 if hot else 3.5)
    ax.set_yticks(y)
    if labels:
        texts = ax.set_yticklabels(names, fontsize=7)
        for lab, hot in zip(texts, marks, strict=True):
            if hot:
                lab.set_fontweight("bold")
                lab.set_color("tab:red")
    else:
        ax.set_yticklabels([])
    ax.set_ylim(-0.7, len(names) - 0.3)
    ax.grid(axis="x", alpha=0.3)
    ax.tick_params(axis="x", labelsize=8)


# -- beyond the paper: curves over seeds with bands ----------------------------------------------


def block_means(x: np.ndarray, block: int) -> np.ndarray:
    """Means of consecutive blocks of `block` values along the last axis (a shorter last block
    is dropped, unless it is the only one)."""
    x = np.asarray(x, dtype=np.float64)
    if block < 1:
        raise ValueError(f"block = {block}: must be >= 1")
    n = x.shape[-1] // block
    if n == 0:
        return x.mean(axis=-1, keepdims=True) if x.shape[-1] else x
    return x[..., : n * block].reshape(*x.shape[:-1], n, block).mean(axis=-1)


def band(
    ax: Any,
    x: np.ndarray,
    mean: np.ndarray,
    lo: np.ndarray,
    hi: np.ndarray,
    label: str = "",
    color: str | None = None,
    ls: str = "-",
) -> None:
    """A curve (the mean over seeds) with its band (e.g. a pointwise 95 % interval) shaded."""
    (line,) = ax.plot(x, mean, ls, color=color, lw=1.3, label=label or None)
    ax.fill_between(x, lo, hi, color=line.get_color(), alpha=0.2, lw=0)
    ax.grid(alpha=0.3)
