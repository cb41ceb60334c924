"""`onlineq.plots`: the contours' levels, colours, labels and legend entries, the curves' styles,
the start in a room picture, and the animations, checked on the matplotlib objects (not pixels),
except the saved GIF, which is decoded."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.colors import to_rgb
from matplotlib.figure import Figure

import onlineq
from onlineq import plots
from onlineq.paper_data import SUCCESS_THRESHOLD

ETAS = [0.1, 0.5, 1.0, 2.0, 3.0, 4.0]
LAMS = [0.0, 0.25, 0.5, 0.75, 0.85, 1.0]


def _grid(low: float = 0.90, high: float = 0.97) -> np.ndarray:
    """A 6 × 6 payoff grid between `low` and `high`, as the on-line grids end."""
    return np.linspace(low, high, 36).reshape(6, 6)


def test_levels_resolve_the_top_of_the_scale_and_include_the_threshold():
    levels = plots.CONTOUR_LEVELS
    assert levels[0] == 0.0 and levels[-1] == 1.0 and np.all(np.diff(levels) > 0)
    assert SUCCESS_THRESHOLD in levels
    # most bands are in 0.8-1.0, where trained robots end; tenths would give that range two
    assert np.sum(levels >= 0.8) - 1 >= 7
    z = _grid()
    bands = {int(np.searchsorted(levels, v, side="right")) for v in z.ravel()}
    assert len(bands) >= 4  # 0.90-0.97 spreads over several bands, not one


def test_the_colours_turn_at_the_threshold():
    cmap, norm = plots.contour_colors()
    assert list(norm.boundaries) == list(plots.CONTOUR_LEVELS)
    assert len(plots.CONTOUR_LEVELS) - 1 == cmap.N
    below = to_rgb(cmap(norm(SUCCESS_THRESHOLD - 0.001)))
    above = to_rgb(cmap(norm(SUCCESS_THRESHOLD + 0.001)))
    assert below[0] > below[2] and above[2] > above[0]  # warm below, blue above
    # every band has a colour of its own, and neighbouring bands are apart (RdBu's dark reds
    # for the four bands below 0.8 were 0.14-0.16 apart and hard to tell from each other)
    colours = np.array([to_rgb(cmap(k)) for k in range(cmap.N)])
    assert np.linalg.norm(np.diff(colours, axis=0), axis=1).min() > 0.16


def test_contour_draws_the_levels_labels_the_threshold_and_names_its_markers():
    fig = Figure(figsize=(5, 4), layout="constrained")
    ax = fig.add_subplot()
    z = _grid()
    failed = np.zeros_like(z, dtype=bool)
    failed[5, 5] = True
    z[5, 5] = np.nan
    plot = plots.contour(ax, ETAS, LAMS, z, marked=(2.0, 0.25), failed=failed)
    assert list(plot.filled.levels) == list(plots.CONTOUR_LEVELS)
    assert list(plot.threshold.levels) == [SUCCESS_THRESHOLD]
    assert [t.get_text() for t in plot.threshold.labelTexts] == [f"{SUCCESS_THRESHOLD:g}"] * len(
        plot.threshold.labelTexts
    ) and plot.threshold.labelTexts
    labels = [h.get_label() for h in plot.handles]
    assert labels == [
        f"payoff {SUCCESS_THRESHOLD:g} (success)",
        "diverged (no value)",
        "sample curve's cell",
    ]
    markers = {h.get_label(): h.get_marker() for h in plot.handles}
    assert markers["sample curve's cell"] == "+" and markers["diverged (no value)"] == "x"
    # the markers drawn are the ones the legend names, where the legend says
    drawn = {(ln.get_marker(), tuple(ln.get_xydata()[0])) for ln in ax.lines if ln.get_marker()}
    assert ("+", (2.0, 0.25)) in drawn and ("x", (4.0, 1.0)) in drawn
    assert ax.get_xlabel() == "η" and ax.get_ylabel() == "λ"


def test_each_cell_value_is_printed_where_it_fits():
    z = _grid()
    z[0, 0] = np.nan  # no value, no label
    big = Figure(figsize=(6, 5)).add_subplot()
    plot = plots.contour(big, ETAS, LAMS, z)
    texts = {(t.xy, t.get_text()) for t in plot.values}
    want = {
        ((eta, lam), f"{z[i, j]:.3f}")
        for i, lam in enumerate(LAMS)
        for j, eta in enumerate(ETAS)
        if np.isfinite(z[i, j])
    }
    assert texts == want and len(texts) == 35
    small = Figure(figsize=(1.5, 1.2)).add_subplot()
    assert plots.contour(small, ETAS, LAMS, z).values == []
    assert plots.contour(Figure().add_subplot(), ETAS, LAMS, z, values=False).values == []


def test_cell_values_take_the_largest_size_that_fits():
    """Legible labels where there is room (`VALUE_FONTSIZE`, about 10 px in the report's HTML);
    a tighter axes gets smaller ones, down to the smallest of `VALUE_FONTSIZES`, before none."""
    z = _grid()
    roomy = plots.contour(Figure(figsize=(6, 5)).add_subplot(), ETAS, LAMS, z)
    assert {t.get_fontsize() for t in roomy.values} == {plots.VALUE_FONTSIZE}
    sizes = []
    for width in np.arange(1.5, 6.01, 0.25):
        plot = plots.contour(Figure(figsize=(width, width)).add_subplot(), ETAS, LAMS, z)
        sizes.append(max((t.get_fontsize() for t in plot.values), default=0.0))
    assert sizes == sorted(sizes)  # never smaller on a larger axes
    assert set(sizes) - {0.0} == set(plots.VALUE_FONTSIZES)  # every size is used somewhere
    assert (
        plots.contour(Figure(figsize=(6, 5)).add_subplot(), ETAS, LAMS, z, fontsize=6.0)
        .values[0]
        .get_fontsize()
        == 6.0
    )


def test_a_grid_that_never_crosses_the_threshold_has_no_threshold_line():
    ax = Figure(figsize=(5, 4)).add_subplot()
    plot = plots.contour(ax, ETAS, LAMS, _grid(0.2, 0.6))
    assert plot.filled is not None and plot.threshold is None
    assert all("success" not in h.get_label() for h in plot.handles)
    few = plots.contour(Figure().add_subplot(), [1.0], [0.0, 1.0], np.array([[0.5], [0.6]]))
    assert few.filled is None and len(few.values) == 2


def test_the_colorbar_has_a_tick_per_level_and_the_threshold_line():
    fig = Figure(figsize=(5, 4), layout="constrained")
    ax = fig.add_subplot()
    plot = plots.contour(ax, ETAS, LAMS, _grid())
    cb = plots.contour_colorbar(fig, plot, ax, label="final payoff")
    assert list(cb.get_ticks()) == pytest.approx(list(plots.CONTOUR_LEVELS))
    assert cb.ax.get_ylabel() == "final payoff"
    assert len(cb.lines) == 1  # the threshold contour, across the bar
    empty = plots.contour(Figure().add_subplot(), [1.0], [0.0], np.array([[0.5]]))
    assert plots.contour_colorbar(fig, empty, ax) is None
    # below the axes (grid_variants' layout): the same ticks and labels, along x
    fig2 = Figure(figsize=(5, 4), layout="constrained")
    ax2 = fig2.add_subplot()
    bar = plots.contour_colorbar(
        fig2, plots.contour(ax2, ETAS, LAMS, _grid()), ax2, location="bottom", shrink=0.5
    )
    assert bar.orientation == "horizontal" and bar.ax.get_xlabel() == "payoff"
    assert list(bar.get_ticks()) == pytest.approx(list(plots.CONTOUR_LEVELS))
    labels = [t.get_text() for t in bar.ax.get_xticklabels()]
    assert labels == [f"{v:g}" for v in plots.CONTOUR_LEVELS]


def test_curves_tell_payoff_from_steps_by_colour_and_style():
    ax = Figure().add_subplot()
    rng = np.random.default_rng(0)
    payoff, steps = rng.random(500), rng.integers(1, 200, 500)
    pl, sl = plots.curves(ax, np.arange(500), payoff, steps, 200, 50)
    assert pl.get_linestyle() == "-" and sl.get_linestyle() == ":"
    assert to_rgb(pl.get_color()) != to_rgb(sl.get_color())
    assert (pl.get_label(), sl.get_label()) == ("payoff", "steps / 200")
    assert ax.get_ylabel() == "payoff; steps / 200" and ax.get_xlabel() == "trials"
    assert sl.get_ydata().max() <= 1.0 and len(pl.get_xdata()) == 451
    # several series: one colour each, the steps a lighter tint of it
    ax2 = Figure().add_subplot()
    a = plots.curves(ax2, np.arange(500), payoff, steps, 100, 50, label="γ = 1", color="tab:red")
    assert to_rgb(a[1].get_color()) == plots.tint("tab:red")
    assert a[1].get_label() == "γ = 1 steps / 100"
    leg = plots.legend_beside(ax2)
    assert [t.get_text() for t in leg.get_texts()] == ["γ = 1 payoff", "γ = 1 steps / 100"]
    assert leg.get_bbox_to_anchor().x0 > ax2.get_window_extent().x1  # off the data, to the right


def test_unique_handles_keeps_the_first_of_each_label():
    ax = Figure().add_subplot()
    lines = [ax.plot([], [], label=x)[0] for x in ("a", "b", "a", "c", "b")]
    assert [h.get_label() for h in plots.unique_handles(lines)] == ["a", "b", "c"]
    assert plots.unique_handles(lines)[0] is lines[0]


def _trajectory(max_steps: int = 25, index: int = 0, world: str = "paper") -> onlineq.Trajectory:
    agent = onlineq.Agent(rule="mcql", mode="online", seed=3)
    return onlineq.trajectory(
        agent, world=world, index=index, temperature=0.05, max_steps=max_steps
    )


def test_draw_room_marks_the_start_only_when_asked():
    tr = _trajectory()
    ax = Figure().add_subplot()
    plots.draw_room(ax, tr.room, pose=tuple(tr.poses[-1]), trail=tr.poses[:, :2], start=True)
    start = [ln for ln in ax.lines if ln.get_label() == "start"]
    assert len(start) == 1
    assert tuple(start[0].get_xydata()[0]) == (tr.room["start"]["x"], tr.room["start"]["y"])
    assert tuple(tr.poses[0][:2]) == pytest.approx(tuple(start[0].get_xydata()[0]))
    labels = ax.get_legend_handles_labels()[1]
    assert {"goal", "path", "start", "robot"} <= set(labels)
    bare = Figure().add_subplot()
    plots.draw_room(bare, tr.room)
    assert "start" not in bare.get_legend_handles_labels()[1]


def test_trajectory_frames_keep_the_start_and_the_end():
    assert list(plots.trajectory_frames(5)) == [0, 1, 2, 3, 4]
    assert list(plots.trajectory_frames(5, 10)) == [0, 1, 2, 3, 4]
    f = plots.trajectory_frames(301, 60)
    assert f[0] == 0 and f[-1] == 300 and len(f) == 60 and np.all(np.diff(f) > 0)
    assert len(plots.trajectory_frames(0)) == 0


def test_an_animation_plays_each_path_to_its_end_and_saves_a_gif(tmp_path):
    from PIL import Image

    paths = [_trajectory(20, 0), _trajectory(20, 1)]
    fig = Figure(figsize=(4, 4))
    anim = plots.animate_trajectories(fig, [paths], [["a", "b"]], fps=10, hold=0.5)
    assert anim.frames == sum(len(p.poses) for p in paths) + 2 * 5
    ax = fig.axes[0]
    obstacles = paths[0].room["obstacles"]
    assert len([p for p in ax.patches if type(p).__name__ == "Polygon"]) == len(obstacles)
    anim.anim._func(len(paths[0].poses) - 1)  # the first path's last pose
    last = len(paths[0].poses) - 1
    outcome = paths[0].outcome.name.lower()
    assert ax.get_title() == f"a: {outcome} after {last} steps"
    trail = next(ln for ln in ax.lines if ln.get_label().startswith("_") and len(ln.get_xdata()))
    assert len(trail.get_xdata()) == len(paths[0].poses)
    anim.anim._func(anim.frames - 1)  # the second room is drawn anew
    assert ax.get_title().startswith("b: ")
    out = plots.save_animation(anim, tmp_path / "run.gif", fps=10, dpi=40)
    with Image.open(out) as gif:
        assert gif.format == "GIF" and gif.n_frames > 1
        first = np.asarray(gif.convert("RGB"))
    # the room is in the picture: the walls (black) and the obstacles (grey 0.45)
    grey = np.all(np.abs(first.astype(int) - 115) <= 12, axis=-1)
    assert grey.mean() > 0.005 and (first.sum(axis=-1) < 60).mean() > 0.005
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.gif"]  # no temporary left


def test_animation_writer_names_the_suffix_and_ffmpeg(tmp_path, monkeypatch):
    from matplotlib import animation

    assert plots.animation_writer(tmp_path / "a.GIF") == "pillow"
    with pytest.raises(ValueError, match=r"expected a file ending in \.gif, \.mp4"):
        plots.animation_writer(tmp_path / "a.png")
    monkeypatch.setattr(animation.writers, "is_available", lambda name: name != "ffmpeg")
    with pytest.raises(ValueError, match="needs the ffmpeg program"):
        plots.animation_writer(tmp_path / "a.mp4")


def test_save_makes_the_folder_and_writes_a_png(tmp_path):
    fig = plots.new_figure(2, 2)
    fig.subplots().plot([0, 1], [1, 0])
    path = plots.save(fig, tmp_path / "new" / "deeper" / "fig.png")
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(p.name for p in path.parent.iterdir()) == ["fig.png"]  # no temporary left
