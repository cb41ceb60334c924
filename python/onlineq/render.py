"""The pictures of the world itself (matplotlib, headless): a room with its obstacles, the robot,
its heading and its range-finder rays, as the Gymnasium renderer, ``onlineq rooms``,
``onlineq watch`` and Fig. 7 draw them.

This is the library's one picture module (`onlineq.env` renders with it); the lab's figures
(contours, curves, forests, animations) are `onlineq.plots`, which re-exports these names.
matplotlib is imported inside the functions, so importing this module does not load it.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

__all__ = [
    "START_STYLE",
    "draw_room",
    "place_robot",
    "ray_endpoints",
    "render_rgb",
    "robot_artists",
    "rooms_figure",
]


def ray_endpoints(
    pose: tuple[float, float, float], ranges: np.ndarray, angles_deg: list[float]
) -> np.ndarray:
    """End points (n, 2) of the range-finder rays: origin + reading · direction."""
    x, y, th = pose
    ang = th + np.radians(np.asarray(angles_deg, dtype=float))
    r = np.asarray(ranges, dtype=float)[: len(ang)]
    return np.stack([x + r * np.cos(ang), y + r * np.sin(ang)], axis=1)


START_STYLE: dict[str, Any] = {"marker": "o", "mfc": "none", "mec": "black", "ms": 9, "mew": 1.5}
"""The robot's start position in a room picture (Fig. 7): a hollow black circle."""


def draw_room(
    ax: Any,
    room: dict[str, Any],
    pose: tuple[float, float, float] | None = None,
    robot_radius: float = 0.2,
    goal_radius: float = 0.5,
    rays: np.ndarray | None = None,
    trail: np.ndarray | None = None,
    title: str | None = None,
    start: bool = False,
) -> None:
    """Draws walls, obstacles, goal, robot (with heading), rays and trail on `ax`; with `start`,
    the room's start position too. The goal, trail, robot and start carry legend labels."""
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
    ax.plot([gx], [gy], marker="*", color="tab:green", ms=10, ls="", label="goal")
    if trail is not None and len(trail) > 1:
        t = np.asarray(trail)
        ax.plot(t[:, 0], t[:, 1], "-", color="tab:blue", lw=1.2, alpha=0.8, label="path")
    if start and "start" in room:
        ax.plot([room["start"]["x"]], [room["start"]["y"]], ls="", label="start", **START_STYLE)
    if pose is not None:
        x, y, _ = pose
        if rays is not None:
            for ex, ey in rays:
                ax.plot([x, ex], [y, ey], "-", color="tab:red", lw=0.8, alpha=0.8)
                ax.plot([ex], [ey], ".", color="tab:red", ms=4)
        place_robot(robot_artists(ax, robot_radius), pose, robot_radius)
    ax.set_xlim(-0.05 * size, 1.05 * size)
    ax.set_ylim(-0.05 * size, 1.05 * size)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    if title:
        ax.set_title(title, fontsize=9)


def robot_artists(ax: Any, robot_radius: float) -> tuple[Any, Any]:
    """The robot's disc and heading line on `ax` (placed by `place_robot`)."""
    from matplotlib.patches import Circle

    body = ax.add_patch(Circle((0.0, 0.0), robot_radius, color="tab:blue", zorder=4, label="robot"))
    (heading,) = ax.plot([], [], "-", lw=1.5, zorder=5, color=_heading_color(robot_radius))
    return body, heading


def place_robot(
    artists: tuple[Any, Any], pose: tuple[float, float, float], robot_radius: float
) -> None:
    """Moves the robot's disc and heading line (`robot_artists`) to `pose` (x, y, heading)."""
    body, heading = artists
    x, y, th = (float(v) for v in pose)
    body.set_center((x, y))
    reach = 2.2 * robot_radius
    heading.set_data([x, x + reach * math.cos(th)], [y, y + reach * math.sin(th)])


def _heading_color(robot_radius: float) -> str:
    return "white" if robot_radius > 0.3 else "black"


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
