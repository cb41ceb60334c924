"""Pictures of rooms, rays and trajectories (matplotlib, Agg-safe).

`draw_room` is shared by the Gymnasium renderer, the CLI's `rooms` job and Fig. 7.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

__all__ = ["draw_room", "ray_endpoints", "render_rgb", "rooms_figure"]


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
