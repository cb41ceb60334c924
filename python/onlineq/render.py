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
    "HEADING_FRACTION",
    "ROBOT_STYLE",
    "START_STYLE",
    "draw_room",
    "place_robot",
    "ray_endpoints",
    "rays_along",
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


ROBOT_STYLE: dict[str, Any] = {
    "marker": "o",
    "mfc": "tab:orange",
    "mec": "black",
    "ms": 8,
    "mew": 1.0,
}
"""The robot's marker: a filled orange circle of a fixed size on screen, so a point robot
(``robot_radius = 0``, the paper's) or a small one shows at any scale; its true disc is drawn
under it."""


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
    ax.set_xlim(-0.05 * size, 1.05 * size)
    ax.set_ylim(-0.05 * size, 1.05 * size)
    if pose is not None:
        place_robot(robot_artists(ax, robot_radius), pose, robot_radius)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    if title:
        ax.set_title(title, fontsize=9)


HEADING_FRACTION = 0.06
"""Length of the heading line as a fraction of the room's width (at least 2.2 robot radii)."""


def robot_artists(ax: Any, robot_radius: float) -> tuple[Any, Any, Any]:
    """The robot on `ax` (placed by `place_robot`): its disc at its true radius, its marker
    (`ROBOT_STYLE`, labelled "robot") and its heading line."""
    from matplotlib.patches import Circle

    disc = ax.add_patch(Circle((0.0, 0.0), robot_radius, color="tab:orange", alpha=0.5, zorder=4))
    (marker,) = ax.plot([], [], ls="", zorder=6, label="robot", **ROBOT_STYLE)
    (heading,) = ax.plot([], [], "-", lw=2.0, zorder=5, color="black", solid_capstyle="round")
    return disc, marker, heading


def place_robot(
    artists: tuple[Any, Any, Any], pose: tuple[float, float, float], robot_radius: float
) -> None:
    """Moves the robot (`robot_artists`) to `pose` (x, y, heading): the heading line is
    `HEADING_FRACTION` of the axes' width long, at least 2.2 robot radii."""
    disc, marker, heading = artists
    x, y, th = (float(v) for v in pose)
    disc.set_center((x, y))
    marker.set_data([x], [y])
    lo, hi = heading.axes.get_xlim()
    reach = max(2.2 * robot_radius, HEADING_FRACTION * abs(hi - lo))
    heading.set_data([x, x + reach * math.cos(th)], [y, y + reach * math.sin(th)])


def rays_along(world: Any, room: dict[str, Any], poses: np.ndarray) -> np.ndarray:
    """The range-finder rays' end points (n, rays, 2) at each of `poses` (n, 3) in `room`, as the
    robot senses them (the core's `World.sense` at each pose of `world`, a `WorldConfig`)."""
    import json

    from . import _core

    core = _core.World(world.to_core_json(), 0)
    core.set_room(json.dumps(room))
    ends = []
    for x, y, th in np.asarray(poses, dtype=float):
        core.set_pose(float(x), float(y), float(th))
        ends.append(ray_endpoints((x, y, th), core.sense(), world.ray_angles_deg))
    return np.asarray(ends).reshape(len(ends), len(world.ray_angles_deg), 2)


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
