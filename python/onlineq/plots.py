"""Every picture onlineq draws (matplotlib, headless): rooms, rays and trajectories, the η × λ
contours and the smoothed training curves of the paper's figures, and the robot animated.

The world's own pictures (`draw_room`, the robot and its rays, `render_rgb`, `rooms_figure`) are
`onlineq.render`'s, re-exported here; `contour` and `curves` draw Figs. 4-6 and 8;
`animate_trajectories` and `save_animation` the robot moving (`onlineq watch`, the report's
animated Fig. 7). Figures are built with `matplotlib.figure.Figure` (no pyplot, no global state,
no display), so they work headless and in worker processes; matplotlib is imported inside the
functions, so importing this module (and the experiments) does not load it.

Contours: fixed bands (`CONTOUR_LEVELS`, finer near the success threshold), a diverging scale
that turns at `paper_data.SUCCESS_THRESHOLD` (`contour_colors`), that threshold drawn and
labelled, each cell's value printed where it fits, and legend entries for the sample ``+`` and
the diverged ``×``. Curves are smoothed with a centred moving average over
`smoothing_window(trials)` trials (``trials // 100``, at least 10: 500 trials for the paper's
50,000); the paper does not say how its curves were smoothed. "Normalised steps" is steps per
trial / the maximum trial length, dotted, as in Figs. 4, 5 and 8, in a colour of its own.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .atomic import atomic_write
from .paper_data import SUCCESS_THRESHOLD
from .render import (
    START_STYLE,
    draw_room,
    place_robot,
    ray_endpoints,
    rays_along,
    render_rgb,
    robot_artists,
    rooms_figure,
)

__all__ = [
    "ANIMATION_FORMATS",
    "CONTOUR_LEVELS",
    "DIVERGED_STYLE",
    "NOT_JUDGED_STYLE",
    "PAYOFF_COLOR",
    "PAYOFF_STYLE",
    "SAMPLE_STYLE",
    "START_STYLE",
    "STEPS_COLOR",
    "STEPS_STYLE",
    "THRESHOLD_STYLE",
    "VALUE_DIGITS",
    "VALUE_FONTSIZE",
    "VALUE_FONTSIZES",
    "Animation",
    "ContourPlot",
    "animate_trajectories",
    "animation_writer",
    "band",
    "block_means",
    "contour",
    "contour_colorbar",
    "contour_colors",
    "curves",
    "draw_room",
    "forest",
    "legend_below",
    "legend_beside",
    "moving_average",
    "new_figure",
    "place_robot",
    "ray_endpoints",
    "rays_along",
    "render_rgb",
    "robot_artists",
    "rooms_figure",
    "save",
    "save_animation",
    "saved_frames",
    "smoothing_window",
    "tint",
    "trajectory_frames",
    "unique_handles",
]


# -- the paper's figures: contours and training curves ---------------------------------------

CONTOUR_LEVELS = np.array(
    sorted({0.0, 0.2, 0.4, 0.6, 0.8, 0.85, 0.9, 0.92, 0.94, SUCCESS_THRESHOLD, 0.96, 0.98, 1.0})
)
"""Payoff levels of every contour plot (payoffs lie in [0, 1]), the same in every figure so plots
compare at a glance: 0.2 wide below 0.8, 0.05 wide to 0.9, then 0.02 wide with a level at
`SUCCESS_THRESHOLD` (0.95). Most trained robots end between 0.85 and 0.97, so that range gets
most of the bands (a plain 0-1 scale in tenths put 90 of the 108 on-line cells in one band)."""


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
    """Saves `fig` as PNG (via a temporary file, atomically) and returns the path; its folder
    is made if absent (an experiment called with a new `out` saves its figure first)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write(path, lambda p: fig.savefig(p, dpi=110, format="png"), suffix=".png")
    return path


SAMPLE_STYLE: dict[str, Any] = {"marker": "+", "color": "red", "ms": 10, "mew": 2.2}
"""The ``+`` of the sample curve's cell on a contour (Figs. 4-6)."""
DIVERGED_STYLE: dict[str, Any] = {"marker": "x", "color": "red", "ms": 7, "mew": 1.5}
"""The ``×`` of a cell whose runs all diverged (no value)."""
THRESHOLD_STYLE: dict[str, Any] = {"color": "black", "lw": 1.4}
"""The labelled contour line at `SUCCESS_THRESHOLD`."""
PAYOFF_STYLE: dict[str, Any] = {"ls": "-", "lw": 1.3}
"""A training curve's smoothed payoff: solid."""
STEPS_STYLE: dict[str, Any] = {"ls": ":", "lw": 1.6}
"""A training curve's normalised steps (steps / the maximum trial length): dotted, as in the
paper, and in a colour of its own."""
PAYOFF_COLOR = "tab:blue"
"""The payoff curve's colour when a panel shows one curve."""
STEPS_COLOR = "tab:orange"
"""The steps curve's colour when a panel shows one curve."""


@dataclass
class ContourPlot:
    """What `contour` drew: the filled bands (None if there were too few values), the labelled
    threshold line (None if no cell is on each side of it), the printed cell values, and the
    legend entries of the markers it used (sample ``+``, diverged ``×``, the threshold line)."""

    filled: Any
    threshold: Any
    values: list[Any]
    handles: list[Any]


def contour_colors() -> tuple[Any, Any]:
    """(colormap, norm) of the contour bands: a diverging scale that turns at
    `SUCCESS_THRESHOLD`: below it inferno's purple-red-orange-yellow (darker = lower payoff;
    the bands differ in hue as well as lightness, so the coarse low bands stay apart too), blues
    above it (darker = higher); one colour per band of `CONTOUR_LEVELS`."""
    from matplotlib import colormaps
    from matplotlib.colors import BoundaryNorm, ListedColormap

    below = int(np.searchsorted(CONTOUR_LEVELS, SUCCESS_THRESHOLD))
    above = len(CONTOUR_LEVELS) - 1 - below
    warm, blues = colormaps["inferno"], colormaps["Blues"]
    colours = [warm(0.15 + 0.80 * i / max(1, below - 1)) for i in range(below)]
    colours += [blues(0.35 + 0.55 * i / max(1, above - 1)) for i in range(above)]
    cmap = ListedColormap(colours, name="onlineq_payoff")
    return cmap, BoundaryNorm(CONTOUR_LEVELS, cmap.N)


VALUE_DIGITS = 3
"""Decimals of the cell values printed on a contour: three, so that a cell just below
`SUCCESS_THRESHOLD` (0.947) reads apart from one just above it (0.953)."""


def _label_offset(j: int, i: int, n_cols: int, n_rows: int) -> tuple[float, float]:
    """Where cell (row `i`, column `j`)'s value sits, in points from its grid point: above and
    to the right, so it clears the dot and the ``+``; to the left in the last column and below
    on the top row, so it stays inside the axes."""
    return (-4.0 if j == n_cols - 1 else 4.0, -3.0 if i == n_rows - 1 else 3.0)


VALUE_FONTSIZE = 8.5
"""Points of a contour's threshold label and, where they fit, its cell values: 13 px in the
110-dpi PNG (`save`), about 10 px where the report's HTML shrinks an 11-inch figure to its 60-em
column."""
VALUE_FONTSIZES: tuple[float, ...] = (VALUE_FONTSIZE, 7.5, 6.5, 6.0)
"""The cell values' sizes a contour tries, largest first (`_fits`): a denser grid gets smaller
labels rather than none."""


def _fits(ax: Any, xs: list[float], ys: list[float], fontsize: float) -> bool:
    """True if every cell's value label (`VALUE_DIGITS` decimals at `fontsize` points, placed by
    `_label_offset`) keeps clear of its neighbours'. The axes size is an estimate, from its
    place in the figure's grid before the layout runs (a constrained layout then takes the
    room of the colour bar and the legends, and gives back the margins)."""
    width, height = (ax.figure.get_size_inches() * ax.get_position().size * 72).tolist()
    text_w, text_h = (VALUE_DIGITS + 2) * 0.62 * fontsize, 1.25 * fontsize
    xs, ys = sorted(xs), sorted(ys)

    def gaps(values: list[float], size: float) -> list[float]:
        span = values[-1] - values[0]
        return list(np.diff(values) / span * size) if span else []

    gx, gy = gaps(xs, width), gaps(ys, height)
    # a label spans its offset plus its size; the last pair face each other (both between them)
    need_x = [text_w + 4.0] * (len(gx) - 1) + [2 * (text_w + 4.0)] * bool(gx)
    need_y = [text_h + 3.0] * (len(gy) - 1) + [2 * (text_h + 3.0)] * bool(gy)
    return all(g >= n for g, n in zip(gx + gy, need_x + need_y, strict=True))


def _print_values(
    ax: Any, etas: list[float], lams: list[float], z: np.ndarray, fontsize: float | None
) -> list[Any]:
    """Each finite cell's value (`VALUE_DIGITS` decimals) beside its grid point
    (`_label_offset`), at `fontsize` (None: the largest of `VALUE_FONTSIZES`) when `_fits`;
    returns the text artists."""
    sizes = VALUE_FONTSIZES if fontsize is None else (fontsize,)
    fontsize = next((f for f in sizes if _fits(ax, etas, lams, f)), None)
    if fontsize is None:
        return []
    texts = []
    for i, lam in enumerate(lams):
        for j, eta in enumerate(etas):
            v = float(z[i, j])
            if not math.isfinite(v):
                continue
            dx, dy = _label_offset(j, i, len(etas), len(lams))
            texts.append(
                ax.annotate(
                    f"{v:.{VALUE_DIGITS}f}",
                    (eta, lam),
                    xytext=(dx, dy),
                    textcoords="offset points",
                    ha="left" if dx > 0 else "right",
                    va="bottom" if dy > 0 else "top",
                    fontsize=fontsize,
                    color="black",
                    bbox={"boxstyle": "round,pad=0.1", "fc": "white", "ec": "none", "alpha": 0.7},
                    annotation_clip=False,
                    zorder=8,
                )
            )
    return texts


def contour(
    ax: Any,
    etas: list[float],
    lams: list[float],
    z: np.ndarray,
    marked: tuple[float, float] | None = None,
    title: str = "",
    failed: np.ndarray | None = None,
    values: bool = True,
    fontsize: float | None = None,
) -> ContourPlot:
    """Filled contour of `z[lam_index, eta_index]` over η (x) and λ (y), grid points marked.

    Bands are `CONTOUR_LEVELS` in `contour_colors`; the `SUCCESS_THRESHOLD` line is drawn and
    labelled. Every grid point is a dot with its value printed beside it (`values`, where it
    fits: at `fontsize` points, or if None the largest of `VALUE_FONTSIZES` that fits);
    `marked` (η, λ) is a ``+`` (the sample curve's cell); cells where `failed` is true
    (diverged runs, no value) are a red ``×``. The legend entries are in the result's `handles`
    (the caller places the legend, off the data).
    """
    from matplotlib.lines import Line2D

    zm = np.ma.masked_invalid(np.asarray(z, dtype=np.float64))
    filled = line = None
    handles: list[Any] = []
    if zm.count() >= 4 and len(etas) > 1 and len(lams) > 1:
        cmap, norm = contour_colors()
        filled = ax.contourf(etas, lams, zm, levels=CONTOUR_LEVELS, cmap=cmap, norm=norm)
        if zm.min() < SUCCESS_THRESHOLD < zm.max():
            line = ax.contour(
                etas,
                lams,
                zm,
                levels=[SUCCESS_THRESHOLD],
                colors=THRESHOLD_STYLE["color"],
                linewidths=THRESHOLD_STYLE["lw"],
            )
            ax.clabel(line, fmt=f"{SUCCESS_THRESHOLD:g}", fontsize=VALUE_FONTSIZE, inline=True)
            label = f"payoff {SUCCESS_THRESHOLD:g} (success)"
            handles.append(Line2D([], [], **THRESHOLD_STYLE, label=label))
    ee, ll = np.meshgrid(etas, lams)
    ax.plot(ee.ravel(), ll.ravel(), "k.", ms=3, clip_on=False, zorder=5)
    if failed is not None and np.any(failed):
        ax.plot(ee[failed], ll[failed], ls="", clip_on=False, zorder=6, **DIVERGED_STYLE)
        handles.append(Line2D([], [], ls="", **DIVERGED_STYLE, label="diverged (no value)"))
    if marked is not None:
        ax.plot([marked[0]], [marked[1]], ls="", clip_on=False, zorder=7, **SAMPLE_STYLE)
        handles.append(Line2D([], [], ls="", **SAMPLE_STYLE, label="sample curve's cell"))
    texts = _print_values(ax, etas, lams, np.asarray(z, dtype=float), fontsize) if values else []
    ax.set_xlabel("η")
    ax.set_ylabel("λ")
    ax.set_title(title, fontsize=9)
    return ContourPlot(filled=filled, threshold=line, values=texts, handles=handles)


def contour_colorbar(fig: Any, plot: ContourPlot, ax: Any, label: str = "payoff", **kw: Any) -> Any:
    """The colour bar of `plot` beside `ax` (one or several axes): a tick per level, equal room
    per band, the threshold line across it; `kw` goes to ``fig.colorbar`` (e.g. ``location``,
    ``shrink``). None if `plot` has no bands."""
    if plot.filled is None:
        return None
    kw = {"shrink": 0.8, **kw}
    cb = fig.colorbar(plot.filled, ax=ax, spacing="uniform", **kw)
    cb.set_ticks(CONTOUR_LEVELS, labels=[f"{v:g}" for v in CONTOUR_LEVELS], fontsize=7)
    cb.set_label(label)
    if plot.threshold is not None:
        cb.add_lines(plot.threshold)
    return cb


def unique_handles(handles: list[Any]) -> list[Any]:
    """`handles` with repeated labels dropped (first kept): one legend for several panels."""
    seen: set[str] = set()
    out = []
    for h in handles:
        if h.get_label() not in seen:
            seen.add(h.get_label())
            out.append(h)
    return out


def tint(color: Any, amount: float = 0.45) -> tuple[float, float, float]:
    """`color` mixed with white by `amount` (0: unchanged, 1: white)."""
    from matplotlib.colors import to_rgb

    r, g, b = to_rgb(color)
    return (r + (1 - r) * amount, g + (1 - g) * amount, b + (1 - b) * amount)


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
) -> tuple[Any, Any]:
    """Smoothed payoff (solid) and normalised steps (dotted) against `x` (trials or updates).

    With no `color` the payoff is `PAYOFF_COLOR` and the steps `STEPS_COLOR`; with one (a panel
    of several curves, one colour each) the steps are a lighter `tint` of it. Both lines carry a
    label for the legend (``"<label> payoff"``, ``"<label> steps / <max_steps>"``); the y axis
    is labelled. Returns the (payoff, steps) lines.
    """
    p = moving_average(payoff, window)
    s = moving_average(np.asarray(steps, dtype=np.float64) / max_steps, window)
    xs = moving_average(np.asarray(x, dtype=np.float64), window)
    pc = color or PAYOFF_COLOR
    sc = tint(color) if color else STEPS_COLOR
    (pl,) = ax.plot(xs, p, color=pc, label=f"{label} payoff".strip(), **PAYOFF_STYLE)
    (sl,) = ax.plot(xs, s, color=sc, label=f"{label} steps / {max_steps}".strip(), **STEPS_STYLE)
    ax.set_ylim(0, 1.02)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(f"payoff; steps / {max_steps}")
    ax.grid(alpha=0.3)
    return pl, sl


def legend_below(fig: Any, handles: list[Any], ncol: int = 5) -> Any:
    """One legend for the whole figure, below its panels (outside them, so it never covers the
    data), each label once (`unique_handles`)."""
    return fig.legend(
        handles=unique_handles(handles),
        loc="outside lower center",
        ncol=ncol,
        fontsize=8,
        frameon=False,
    )


def legend_beside(ax: Any, handles: list[Any] | None = None, fontsize: float = 7) -> Any:
    """A legend to the right of `ax`, outside it (so it never covers the data)."""
    kw: dict[str, Any] = {"handles": handles} if handles is not None else {}
    return ax.legend(
        loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=fontsize, frameon=False, **kw
    )


NOT_JUDGED_STYLE: dict[str, Any] = {"color": "0.55", "ls": (0, (2, 2)), "mfc": "white"}
"""A forest row that was not judged (too few seeds): grey, a dotted bar, a hollow dot, its name
in grey italics, so it reads as neither a success nor a failure."""


def forest(
    ax: Any,
    names: list[str],
    estimates: list[Any],
    scale: float = 1.0,
    target: float | None = None,
    tolerance: float | None = None,
    highlight: list[bool] | None = None,
    labels: bool = True,
    not_judged: list[bool] | None = None,
) -> None:
    """A forest plot: one row per name (top to bottom), the estimate as a dot with its interval
    as a bar (`estimates` have ``value``, ``lo``, ``hi``, times `scale`), a target line with a
    green band of ± `tolerance`, highlighted rows in bold red, rows flagged in `not_judged` in
    `NOT_JUDGED_STYLE`. With `labels` False the row names are left off (for a panel beside
    another that shows them)."""
    y = np.arange(len(names))[::-1]
    marks = highlight or [False] * len(names)
    muted = not_judged or [False] * len(names)
    if target is not None:
        if tolerance:
            ax.axvspan(target - tolerance, target + tolerance, color="tab:green", alpha=0.15)
        ax.axvline(target, color="tab:green", lw=1.0)
    for yi, e, hot, grey in zip(y, estimates, marks, muted, strict=True):
        v, lo, hi = (scale * x for x in (e.value, e.lo, e.hi))
        if not np.isfinite(v):
            continue
        if grey:
            st = NOT_JUDGED_STYLE
            ax.plot([lo, hi], [yi, yi], color=st["color"], ls=st["ls"], lw=1.2)
            ax.plot([v], [yi], "o", color=st["color"], mfc=st["mfc"], ms=5, mew=1.2)
            continue
        color = "tab:red" if hot else "tab:blue"
        ax.plot([lo, hi], [yi, yi], "-", color=color, lw=1.6 if hot else 1.0)
        ax.plot([v], [yi], "o", color=color, ms=5 if hot else 3.5)
    ax.set_yticks(y)
    if labels:
        texts = ax.set_yticklabels(names, fontsize=7)
        for lab, hot, grey in zip(texts, marks, muted, strict=True):
            if grey:
                lab.set_color(NOT_JUDGED_STYLE["color"])
                lab.set_fontstyle("italic")
            elif hot:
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


# -- animations: the robot moving (onlineq watch, the report's Fig. 7) ------------------------

ANIMATION_FORMATS = {".gif": "pillow", ".mp4": "ffmpeg"}
"""File suffix → matplotlib animation writer: GIF through Pillow (a matplotlib dependency), MP4
through ffmpeg (only if the ffmpeg program is on PATH)."""


def trajectory_frames(n: int, max_frames: int | None = None) -> np.ndarray:
    """The pose indices shown of a path of `n` poses: every one, or `max_frames` of them evenly
    spaced (the start and the end always among them)."""
    if n <= 0:
        return np.zeros(0, dtype=int)
    if max_frames is None or n <= max_frames:
        return np.arange(n)
    return np.unique(np.round(np.linspace(0, n - 1, max(2, max_frames))).astype(int))


@dataclass
class _Panel:
    """One animated axes: its trajectories played one after another."""

    ax: Any
    trajectories: list[Any]
    titles: list[str]
    schedule: list[tuple[int, int]]
    shown: int = -1
    trail: Any = None
    robot: Any = None
    rays: Any = None
    ends: Any = None


def _schedule(trajectories: list[Any], max_frames: int | None, hold: int) -> list[tuple[int, int]]:
    frames: list[tuple[int, int]] = []
    for k, tr in enumerate(trajectories):
        idx = trajectory_frames(len(tr.poses), max_frames)
        frames += [(k, int(i)) for i in idx] + [(k, int(idx[-1]))] * hold
    return frames


def _outcome_text(tr: Any, steps: int) -> str:
    name = getattr(tr.outcome, "name", str(tr.outcome)).lower()
    return f"{name} after {steps} steps"


def _draw_frame(p: _Panel, frame: int) -> None:
    k, i = p.schedule[min(frame, len(p.schedule) - 1)]
    tr = p.trajectories[k]
    w = tr.world
    poses = np.asarray(tr.poses)
    if k != p.shown:
        from matplotlib.collections import LineCollection

        p.ax.clear()
        draw_room(p.ax, tr.room, robot_radius=w.robot_radius, goal_radius=w.goal_radius, start=True)
        (p.trail,) = p.ax.plot([], [], "-", color="tab:blue", lw=1.2, alpha=0.8)
        p.rays = p.ax.add_collection(LineCollection([], colors="tab:red", lw=1.0))
        p.ends = {}
        p.robot = robot_artists(p.ax, w.robot_radius)
        p.shown = k
    if i not in p.ends:
        p.ends[i] = rays_along(w, tr.room, poses[i : i + 1])[0]
    p.trail.set_data(poses[: i + 1, 0], poses[: i + 1, 1])
    p.rays.set_segments([[poses[i, :2], end] for end in p.ends[i]])
    place_robot(p.robot, tuple(poses[i]), w.robot_radius)
    last = len(poses) - 1
    state = _outcome_text(tr, last) if i == last else f"step {i} of {last}"
    p.ax.set_title(f"{p.titles[k]}: {state}", fontsize=9)


@dataclass
class Animation:
    """An animation of `animate_trajectories`: the matplotlib `FuncAnimation` and its frames."""

    anim: Any
    frames: int


def animate_trajectories(
    fig: Any,
    panels: list[list[Any]],
    titles: list[list[str]] | None = None,
    fps: int = 10,
    max_frames: int | None = None,
    hold: float = 1.0,
) -> Animation:
    """The robot moving along its path(s) on `fig`: an `Animation` (a matplotlib
    `FuncAnimation` and its number of frames).

    `panels`: one list of trajectories (`onlineq.Trajectory`: room, poses, outcome, world) per
    axes, side by side; a panel plays its trajectories one after another, all panels at once
    (a finished panel holds its last frame). Each path shows at most `max_frames` poses (all if
    None, `trajectory_frames`), then holds its end for `hold` seconds. The room, its start
    (hollow circle) and goal are drawn as in `draw_room`, and at each frame the robot (its
    marker, `ROBOT_STYLE`, and heading line), its trail and its range-finder rays as it senses
    them (`rays_along`); the title counts the steps, then says how the trial ended.
    """
    from matplotlib.animation import FuncAnimation

    titles = titles or [[f"room {k}" for k in range(len(ts))] for ts in panels]
    axes = fig.subplots(1, len(panels), squeeze=False)[0]
    states = [
        _Panel(ax, list(ts), list(tt), _schedule(list(ts), max_frames, round(hold * fps)))
        for ax, ts, tt in zip(axes, panels, titles, strict=True)
    ]
    n_frames = max(len(p.schedule) for p in states)

    def update(frame: int) -> list[Any]:
        for p in states:
            _draw_frame(p, frame)
        return []

    update(0)
    anim = FuncAnimation(fig, update, frames=n_frames, interval=1000 / fps, repeat=True)
    return Animation(anim, n_frames)


def animation_writer(path: Path) -> str:
    """The matplotlib writer of `path`'s suffix (`ANIMATION_FORMATS`); `ValueError` naming the
    suffix, or saying that ffmpeg is missing for an MP4."""
    from matplotlib import animation

    suffix = Path(path).suffix.lower()
    if suffix not in ANIMATION_FORMATS:
        known = ", ".join(ANIMATION_FORMATS)
        raise ValueError(f"{path}: expected a file ending in {known} (got {suffix or 'none'!r})")
    writer = ANIMATION_FORMATS[suffix]
    if not animation.writers.is_available(writer):
        raise ValueError(
            f"{path}: writing {suffix} needs the {writer} program, which is not on PATH; "
            "save a .gif instead (Pillow)"
        )
    return writer


def save_animation(animation: Animation, path: Path, fps: int = 10, dpi: int = 80) -> Path:
    """Writes `animation` to `path` (GIF or MP4, `animation_writer`), atomically; returns the
    path."""
    path = Path(path)
    writer = animation_writer(path)

    def write(tmp: Path) -> None:
        animation.anim.save(tmp, writer=writer, fps=fps, dpi=dpi)

    atomic_write(path, write, suffix=path.suffix.lower())
    return path


def saved_frames(path: Path, animation: Animation) -> int:
    """The frames in the file `save_animation` wrote: a GIF's as Pillow reads them (its writer
    merges consecutive identical frames, such as a held end or a robot that stays, into one
    longer frame), else the animation's."""
    if Path(path).suffix.lower() != ".gif":
        return animation.frames
    from PIL import Image

    with Image.open(path) as gif:
        return int(gif.n_frames)
