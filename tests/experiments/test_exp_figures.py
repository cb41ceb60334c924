"""The paper's figures as drawn from a store (`reproduce --quick`'s): their contour levels and
colour bars, legends for every marker and line, y labels on every panel, the start in Fig. 7,
"greedy" in Table 3, the animated Fig. 7. Each figure is caught on its way to `save` and checked
as matplotlib objects, not pixels."""

from __future__ import annotations

import importlib
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from onlineq import plots
from onlineq.experiments import figure_4, figure_5, figure_6, figure_7, figure_8
from onlineq.experiments.analysis import grids
from onlineq.experiments.paper import grid_figures
from onlineq.paper_data import SUCCESS_THRESHOLD

# the package's names figure_6, ... are the experiments (functions); these are their modules
FIGURE_MODULES = [
    importlib.import_module(f"onlineq.experiments.paper.{name}")
    for name in ("grid_figures", "figure_6", "figure_7", "figure_8")
]


@pytest.fixture
def caught(monkeypatch: pytest.MonkeyPatch) -> dict[str, Any]:
    """The figures the experiments save, by file name (saved as well)."""
    figures: dict[str, Any] = {}

    def keep(fig: Any, path: Path) -> Path:
        figures[Path(path).name] = fig
        return plots.save(fig, path)

    for module in FIGURE_MODULES:
        monkeypatch.setattr(module, "save", keep)
    return figures


def _legend_labels(fig: Any) -> list[str]:
    legends = list(fig.legends) + [ax.get_legend() for ax in fig.axes if ax.get_legend()]
    return [t.get_text() for leg in legends for t in leg.get_texts()]


def _contour_sets(ax: Any) -> list[Any]:
    from matplotlib.contour import ContourSet

    return [c for c in ax.get_children() if isinstance(c, ContourSet)]


def _is_colorbar(ax: Any) -> bool:
    return hasattr(ax, "_colorbar")


@pytest.mark.parametrize("experiment", [figure_4, figure_5])
def test_grid_figures_have_the_levels_values_and_one_legend(quick, tmp_path, caught, experiment):
    experiment(quick / "store", tmp_path)
    fig = caught[f"{experiment.__name__}.png"]
    panels = [ax for ax in fig.axes if not _is_colorbar(ax)]
    assert len(panels) == 6  # a contour and a curve panel per rule
    contours, curves = panels[0::2], panels[1::2]
    for ax in contours:
        (filled,) = [c for c in _contour_sets(ax) if c.filled]
        assert list(filled.levels) == list(plots.CONTOUR_LEVELS)
        values = [t for t in ax.texts if t.get_text().startswith(("0.", "1.00"))]
        assert len(values) == 9  # every cell of the quick 3 x 3 grid, printed
        assert ax.get_ylabel() == "λ"
    for ax in curves:
        assert ax.get_ylabel() == "payoff; steps / 200"
        styles = sorted(ln.get_linestyle() for ln in ax.lines)
        assert styles == ["-", ":"]
    labels = _legend_labels(fig)
    assert {"sample curve's cell", "payoff", "steps / 200"} <= set(labels)
    assert len(labels) == len(set(labels))  # one legend entry per kind, not one per panel
    assert len(fig.legends) == 1 and all(ax.get_legend() is None for ax in panels)
    bars = [ax for ax in fig.axes if _is_colorbar(ax)]
    assert len(bars) == 1
    ticks = bars[0]._colorbar.get_ticks()
    assert list(ticks) == pytest.approx(list(plots.CONTOUR_LEVELS))


def test_grid_figure_marks_diverged_cells_and_the_threshold(tmp_path, caught, monkeypatch):
    """With cells that diverged and values on both sides of 0.95, the figure's legend names the
    × and the labelled threshold line."""
    values = iter(np.linspace(0.9, 0.99, 27))

    def fake_summaries(store: Any, cell: dict[str, Any]) -> list[dict[str, Any]]:
        diverged = cell["eta"] == 4.0 and cell["lam"] == 1.0
        v = next(values)
        return [
            {
                "final_payoff": None if diverged else float(v),
                "status": "diverged" if diverged else "ok",
                "successful": (not diverged) and v > SUCCESS_THRESHOLD,
                "run_id": "r",
                "final_window": 10,
            }
        ]

    class FakeStore:
        class config:  # noqa: N801 (a stand-in for SweepConfig)
            quick = True
            seeds = 1

            @staticmethod
            def run_base() -> Any:
                class Base:
                    trials = 300

                return Base

        def summary(self, run_id: str) -> dict[str, Any]:
            return {"final_window": 60}

    log = {"payoff": np.full(300, 0.5), "steps": np.full(300, 20)}
    monkeypatch.setattr(grids, "summaries", fake_summaries)
    monkeypatch.setattr(grid_figures, "sample_log", lambda store, sample: (log, 200))
    grid = grids.grid_results(FakeStore(), "online")
    png = grid_figures.draw(FakeStore(), grid, tmp_path, "figure_x", "online")
    data = grid_figures.grid_data(FakeStore(), grid, "online")
    fig = caught[png]
    labels = _legend_labels(fig)
    assert f"payoff {SUCCESS_THRESHOLD:g} (success)" in labels and "diverged (no value)" in labels
    contour_axes = [ax for ax in fig.axes if not _is_colorbar(ax)][0::2]
    lines = [c for ax in contour_axes for c in _contour_sets(ax) if not c.filled]
    assert lines and all(list(c.levels) == [SUCCESS_THRESHOLD] for c in lines)
    assert any(c.labelTexts for c in lines)
    assert [c["diverged"] for c in data["rules"]["mcql"]["cells"]] == [0] * 8 + [1]


def test_figure_6_has_a_legend_for_the_contour_and_the_curves(quick, tmp_path, caught):
    figure_6(quick / "store", tmp_path)
    fig = caught["figure_6.png"]
    panels = [ax for ax in fig.axes if not _is_colorbar(ax)]
    ax_c, ax_u = panels
    (filled,) = [c for c in _contour_sets(ax_c) if c.filled]
    assert list(filled.levels) == list(plots.CONTOUR_LEVELS)
    assert [t.get_text() for t in ax_c.get_legend().get_texts()] == ["sample curve's cell"]
    curve_labels = [t.get_text() for t in ax_u.get_legend().get_texts()]
    assert sum(x.endswith(" payoff") for x in curve_labels) == 3
    assert sum(x.endswith(" steps / 200") for x in curve_labels) == 3
    assert ax_u.get_ylabel() == "payoff; steps / 200" and ax_c.get_ylabel() == "λ"
    # the legend is outside the data: right of the curve panel
    fig.draw_without_rendering()
    legend_box = ax_u.get_legend().get_window_extent()
    assert legend_box.x0 >= ax_u.get_window_extent().x1


def test_figure_8_legend_is_off_the_data(quick, tmp_path, caught):
    figure_8(quick / "store", tmp_path)
    fig = caught["figure_8.png"]
    (ax,) = fig.axes
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels == [
        "γ = 0.99 payoff",
        "γ = 0.99 steps / 200",
        "γ = 1 payoff",
        "γ = 1 steps / 200",
    ]
    fig.draw_without_rendering()
    assert ax.get_legend().get_window_extent().x0 >= ax.get_window_extent().x1
    assert ax.get_ylabel() == "payoff; steps / 200"


def test_figure_7_marks_the_start_and_animates_both_paths(quick, tmp_path, caught):
    from PIL import Image

    res = figure_7(quick / "store", tmp_path)
    fig = caught["figure_7.png"]
    assert {"start", "goal", "path", "robot"} <= set(_legend_labels(fig))
    for ax in fig.axes:
        (start,) = [ln for ln in ax.lines if ln.get_label() == "start"]
        assert start.get_marker() == "o"
    assert "figure_7.gif" in res.files and "![figure_7.gif](figure_7.gif)" in res.ours
    with Image.open(tmp_path / "figure_7.gif") as gif:
        assert gif.n_frames > 1
        width, height = gif.size
    assert width > height  # the two paths side by side
    steps = [v["steps"] for v in res.data["shown"].values()]
    assert all(s >= 1 for s in steps)


def test_table_3_says_greedy_for_t_0(quick):
    md = (quick / "table_3.md").read_text()
    rows = [ln for ln in md.splitlines() if ln.startswith("| 100 ") or ln.startswith("| 200 ")]
    assert rows and all("| greedy |" in ln or "| 0.01 |" in ln for ln in rows)
    assert "none" not in md
