"""The failure anatomy of a trial, written plainly (the NumPy oracle of `onlineq.anatomy`).

Given the room, the poses of a trial (the start, then one pose per step) and its outcome:

- a crash is **head_on** when a ray from the pose before the crash, at its heading, first sees the
  object the robot then touched; otherwise **outside_arc** when the contact point's bearing from
  that pose lies outside [min ray angle, max ray angle], else **between_rays**. The object touched
  is the one nearest to the robot's centre at the contact (walls or obstacles); the contact point
  is its point nearest to the centre. Flags: **wall**, **early** (step <= early_steps).
- a time-out is a **loop** when the final pose is within `loop_distance` and `loop_heading` (rad)
  of an earlier pose (period: steps back to the latest such pose), else **no_loop**.

References
----------
Rummery & Niranjan (1994), §5.1 (five rays across −30°…+30°), §5.4 (loops).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

from .world import CRASH, TIMEOUT, Config, Pose, _ray_circle_roots, _ray_segment, wrap_angle

KINDS = ("goal", "head_on", "outside_arc", "between_rays", "loop", "no_loop")


def _objects_along(room: dict[str, Any], o: tuple[float, float], d: tuple[float, float]):
    """(t, object) for every wall and obstacle boundary the ray o + t·d meets at t >= 0."""
    size = float(room["size"])
    walls = [(0, 0, 0.0), (1, 0, size), (2, 1, 0.0), (3, 1, size)]  # (id, axis, coordinate)
    for wid, axis, coord in walls:
        if d[axis] != 0.0:
            t = (coord - o[axis]) / d[axis]
            if t >= 0.0:
                yield t, ("wall", wid)
    for i, ob in enumerate(room["obstacles"]):
        if ob["kind"] == "circle":
            roots = _ray_circle_roots(o, d, tuple(ob["centre"]), float(ob["radius"]))
            ahead = [t for t in (roots or ()) if t >= 0.0]
            if ahead:
                yield min(ahead), ("obstacle", i)
        else:
            vs = [tuple(v) for v in ob["vertices"]]
            ts = [_ray_segment(o, d, vs[k], vs[(k + 1) % len(vs)]) for k in range(len(vs))]
            ts = [t for t in ts if t is not None]
            if ts:
                yield min(ts), ("obstacle", i)


def seen(room: dict[str, Any], o: tuple[float, float], angle: float, max_range: float):
    """The object a ray sees first, or None if the reading is capped at max_range."""
    d = (math.cos(angle), math.sin(angle))
    hits = [(t, obj) for t, obj in _objects_along(room, o, d) if t <= max_range]
    return min(hits, key=lambda h: h[0])[1] if hits else None


def _nearest_point_segment(p, a, b):
    ex, ey = b[0] - a[0], b[1] - a[1]
    s = max(0.0, min(1.0, ((p[0] - a[0]) * ex + (p[1] - a[1]) * ey) / (ex * ex + ey * ey)))
    return (a[0] + s * ex, a[1] + s * ey)


def touched(room: dict[str, Any], c: tuple[float, float]):
    """(object, contact point): the wall or obstacle nearest to the centre c."""
    size = float(room["size"])
    cands = [
        (c[0], ("wall", 0), (0.0, c[1])),
        (size - c[0], ("wall", 1), (size, c[1])),
        (c[1], ("wall", 2), (c[0], 0.0)),
        (size - c[1], ("wall", 3), (c[0], size)),
    ]
    for i, ob in enumerate(room["obstacles"]):
        if ob["kind"] == "circle":
            cx, cy = ob["centre"]
            r = float(ob["radius"])
            dd = math.hypot(c[0] - cx, c[1] - cy)
            q = c if dd <= r else (cx + (c[0] - cx) * r / dd, cy + (c[1] - cy) * r / dd)
        else:
            vs = [tuple(v) for v in ob["vertices"]]
            pts = [_nearest_point_segment(c, vs[k], vs[(k + 1) % len(vs)]) for k in range(len(vs))]
            q = min(pts, key=lambda p: math.dist(p, c))
        cands.append((math.dist(q, c), ("obstacle", i), q))
    best = min(cands, key=lambda x: x[0])
    return best[1], best[2]


def classify(
    cfg: Config,
    room: dict[str, Any],
    poses: Sequence[Pose | Sequence[float]],
    outcome: int,
    early_steps: int = 2,
    loop_distance: float | None = None,
    loop_heading: float | None = None,
) -> dict[str, Any]:
    """The kind, flags, bearing (rad), first seeing ray (-1 none) and loop period of a trial."""
    ps = [Pose(*p) for p in poses]
    out = {
        "kind": "goal",
        "wall": False,
        "early": False,
        "bearing": math.nan,
        "seen_by": -1,
        "loop_period": 0,
    }
    n = len(ps) - 1
    if outcome == CRASH:
        before, at = ps[n - 1], ps[n]
        obj, k = touched(room, (at.x, at.y))
        max_range = cfg["max_range"] or float(room["size"]) * math.sqrt(2.0)
        rays = [math.radians(a) for a in cfg["ray_angles_deg"]]
        seers = [
            i
            for i, a in enumerate(rays)
            if seen(room, (before.x, before.y), before.heading + a, max_range) == obj
        ]
        if k == (before.x, before.y):
            bearing = wrap_angle(at.heading - before.heading)
        else:
            bearing = wrap_angle(math.atan2(k[1] - before.y, k[0] - before.x) - before.heading)
        arc = [wrap_angle(a) for a in rays]
        if seers:
            kind = "head_on"
        elif bearing < min(arc) - 1e-9 or bearing > max(arc) + 1e-9:
            kind = "outside_arc"
        else:
            kind = "between_rays"
        out.update(
            kind=kind,
            wall=obj[0] == "wall",
            early=n <= early_steps,
            bearing=bearing,
            seen_by=seers[0] if seers else -1,
        )
    elif outcome == TIMEOUT:
        dist_tol = cfg["move_distance"] / 2 if loop_distance is None else loop_distance
        head_tol = math.radians(cfg["turn_deg"] / 2) if loop_heading is None else loop_heading
        last = ps[n]
        period = next(
            (
                n - i
                for i in range(n - 1, -1, -1)
                if math.dist((last.x, last.y), (ps[i].x, ps[i].y)) <= dist_tol
                and abs(wrap_angle(last.heading - ps[i].heading)) <= head_tol
            ),
            0,
        )
        out.update(kind="loop" if period else "no_loop", loop_period=period)
    return out
