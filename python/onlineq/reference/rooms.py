"""Room generation, written to be read beside `docs/world.md` (the NumPy oracle of the draws).

The named random streams (SplitMix64 seeding, xoshiro256++, the stream and index derivations) and
the exact draw order of a room: obstacle count, each obstacle's centre, radius and points (redrawn
while it breaks the overlap rules), then up to `placement_tries` goal and start draws, then the
start heading. Also the continuing world's placements: a new goal, a new free start pose.

The overlap tests here are written differently from the Rust core's (edge intersections and
containment instead of separating axes), so that the cross-check tests the rules, not a transcript.

References
----------
Rummery & Niranjan (1994), §5.1 ("randomly placed convex polygonal obstacles"; "the robot starts
at a random position with a random orientation"; the goal "also at a random position").
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

from .world import Config, distance_to_obstacle

MASK = (1 << 64) - 1
TAU = 2.0 * math.pi
MAX_HULL_REDRAWS = 100
MAX_OBSTACLE_REDRAWS = 100


class GenerationError(ValueError):
    """No start and goal could be placed (the config is too dense)."""


# --------------------------------------------------------------------------------------------
# Named streams (crates/onlineq-core/src/rng.rs)
# --------------------------------------------------------------------------------------------


def splitmix64(state: int) -> tuple[int, int]:
    """One SplitMix64 step: (new state, output)."""
    state = (state + 0x9E3779B97F4A7C15) & MASK
    z = state
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK
    return state, z ^ (z >> 31)


def fnv1a(name: str) -> int:
    """64-bit FNV-1a hash of a stream name."""
    h = 0xCBF29CE484222325
    for b in name.encode():
        h = ((h ^ b) * 0x100000001B3) & MASK
    return h


def derive_seed(seed: int, name: str) -> int:
    """Seed of the stream `name` of run `seed`."""
    return splitmix64(seed ^ fnv1a(name))[1]


def derive_index(seed: int, index: int) -> int:
    """Seed of item `index` of a stream (room k of a room sequence)."""
    return splitmix64((seed + index * 0xD1B54A32D192ED03) & MASK)[1]


def _rotl(x: int, k: int) -> int:
    return ((x << k) | (x >> (64 - k))) & MASK


class Rng:
    """xoshiro256++ seeded by four SplitMix64 outputs."""

    def __init__(self, seed: int) -> None:
        st, self.s = seed & MASK, []
        for _ in range(4):
            st, out = splitmix64(st)
            self.s.append(out)

    def next_u64(self) -> int:
        s = self.s
        result = (_rotl((s[0] + s[3]) & MASK, 23) + s[0]) & MASK
        t = (s[1] << 17) & MASK
        s[2] ^= s[0]
        s[3] ^= s[1]
        s[1] ^= s[2]
        s[0] ^= s[3]
        s[2] ^= t
        s[3] = _rotl(s[3], 45)
        return result

    def uniform(self) -> float:
        """Uniform in [0, 1) with 53 random bits."""
        return (self.next_u64() >> 11) * (1.0 / (1 << 53))

    def range(self, lo: float, hi: float) -> float:
        """Uniform in [lo, hi)."""
        return lo + (hi - lo) * self.uniform()

    def int_inclusive(self, lo: int, hi: int) -> int:
        """Uniform integer in lo..=hi (multiply-shift)."""
        return lo + ((self.next_u64() * (hi - lo + 1)) >> 64)


def stream_room(cfg: Config, seed: int, stream: str, index: int) -> dict[str, Any]:
    """Room `index` of the stream `stream` of run `seed` (as `RoomSequence::room`)."""
    return generate_room(cfg, Rng(derive_index(derive_seed(seed, stream), index)))


# --------------------------------------------------------------------------------------------
# Obstacles
# --------------------------------------------------------------------------------------------


def convex_hull(points: Sequence[tuple[float, float]]) -> list[tuple[float, float]]:
    """Andrew's monotone chain: counter-clockwise from the lowest (x, y), no collinear points."""
    pts = sorted(set(points))
    if len(pts) < 3:
        return pts

    def turn(o: tuple[float, float], a: tuple[float, float], b: tuple[float, float]) -> float:
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list[tuple[float, float]] = []
    for p in pts:
        while len(lower) >= 2 and turn(lower[-2], lower[-1], p) <= 0.0:
            lower.pop()
        lower.append(p)
    upper: list[tuple[float, float]] = []
    for p in reversed(pts):
        while len(upper) >= 2 and turn(upper[-2], upper[-1], p) <= 0.0:
            upper.pop()
        upper.append(p)
    return lower[:-1] + upper[:-1]


def _draw_obstacle(cfg: Config, rng: Rng) -> dict[str, Any]:
    o, size = cfg["obstacles"], cfg["room_size"]
    c = (rng.range(0.0, size), rng.range(0.0, size))
    if o["kind"] == "circles":
        return {
            "kind": "circle",
            "centre": list(c),
            "radius": rng.range(o["radius_min"], o["radius_max"]),
        }
    rho = rng.range(o["radius_min"], o["radius_max"])
    for _ in range(MAX_HULL_REDRAWS):
        pts = []
        for _ in range(o["points"]):
            r = rho * math.sqrt(rng.uniform())
            phi = TAU * rng.uniform()
            pts.append((c[0] + r * math.cos(phi), c[1] + r * math.sin(phi)))
        hull = convex_hull(pts)
        if len(hull) >= 3:
            bound = max(math.hypot(v[0] - c[0], v[1] - c[1]) for v in hull)
            return {
                "kind": "polygon",
                "vertices": [list(v) for v in hull],
                "centre": list(c),
                "bound_radius": bound,
            }
    raise GenerationError("degenerate hulls")


def _segments_touch(
    p: Sequence[float], q: Sequence[float], a: Sequence[float], b: Sequence[float]
) -> bool:
    """Whether the closed segments p–q and a–b share a point (general position assumed)."""

    def side(o: Sequence[float], u: Sequence[float], v: Sequence[float]) -> float:
        return (u[0] - o[0]) * (v[1] - o[1]) - (u[1] - o[1]) * (v[0] - o[0])

    return side(p, q, a) * side(p, q, b) <= 0.0 and side(a, b, p) * side(a, b, q) <= 0.0


def _edges(vs: Sequence[Sequence[float]]) -> list[tuple[Sequence[float], Sequence[float]]]:
    return [(vs[i], vs[(i + 1) % len(vs)]) for i in range(len(vs))]


def overlap(a: dict[str, Any], b: dict[str, Any]) -> bool:
    """Whether two obstacles' closed regions share a point: two circles by their centres'
    distance; a circle and a polygon by the polygon's distance from the centre; two polygons when
    an edge of one meets an edge of the other or one holds a vertex of the other."""
    if a["kind"] == "circle" and b["kind"] == "circle":
        return math.dist(a["centre"], b["centre"]) <= a["radius"] + b["radius"]
    if a["kind"] == "circle" or b["kind"] == "circle":
        circle, poly = (a, b) if a["kind"] == "circle" else (b, a)
        return distance_to_obstacle(circle["centre"], poly) <= circle["radius"]
    va, vb = a["vertices"], b["vertices"]
    if any(_segments_touch(p, q, s, t) for p, q in _edges(va) for s, t in _edges(vb)):
        return True
    return distance_to_obstacle(va[0], b) == 0.0 or distance_to_obstacle(vb[0], a) == 0.0


def inside_room(o: dict[str, Any], size: float) -> bool:
    """Whether the obstacle lies in [0, size]² (touching a wall is inside)."""
    if o["kind"] == "circle":
        r = o["radius"]
        return all(c - r >= 0.0 and c + r <= size for c in o["centre"])
    return all(0.0 <= x <= size for v in o["vertices"] for x in v)


def draw_obstacles(cfg: Config, rng: Rng) -> list[dict[str, Any]] | None:
    """One obstacle layout: the count, then each obstacle, redrawn while it breaks the overlap
    rules (at most MAX_OBSTACLE_REDRAWS draws); None when one could not be placed."""
    o = cfg["obstacles"]
    count = rng.int_inclusive(o["count_min"], o["count_max"])
    placed: list[dict[str, Any]] = []
    for _ in range(count):
        for _ in range(MAX_OBSTACLE_REDRAWS):
            ob = _draw_obstacle(cfg, rng)
            walls_ok = o["overlap_walls"] or inside_room(ob, cfg["room_size"])
            others_ok = o["overlap"] or not any(overlap(p, ob) for p in placed)
            if walls_ok and others_ok:
                placed.append(ob)
                break
        else:
            return None
    return placed


# --------------------------------------------------------------------------------------------
# Start and goal (the placement rules)
# --------------------------------------------------------------------------------------------


def goal_clearance(cfg: Config) -> float:
    """The free radius around a goal: goal_clearance, or goal_radius when None."""
    c = cfg["goal_clearance"]
    return float(cfg["goal_radius"] if c is None else c)


def start_clearance(cfg: Config) -> float:
    """The free radius around a start: robot_radius + start_clearance."""
    return float(cfg["robot_radius"] + cfg["start_clearance"])


def _free(obstacles: list[dict[str, Any]], p: Sequence[float], radius: float) -> bool:
    return all(distance_to_obstacle(p, o) > radius for o in obstacles)


def _point(cfg: Config, rng: Rng, margin: float) -> tuple[float, float]:
    size = cfg["room_size"]
    return (rng.range(margin, size - margin), rng.range(margin, size - margin))


def generate_room(cfg: Config, rng: Rng) -> dict[str, Any]:
    """A random room, drawing from `rng` in the documented order (docs/world.md)."""
    q, s = goal_clearance(cfg), start_clearance(cfg)
    for _ in range(cfg["room_tries"]):
        obstacles = draw_obstacles(cfg, rng)
        if obstacles is None:
            continue
        for _ in range(cfg["placement_tries"]):
            goal = _point(cfg, rng, q)
            start = _point(cfg, rng, s)
            if (
                math.dist(start, goal) >= cfg["min_start_goal"]
                and _free(obstacles, goal, q)
                and _free(obstacles, start, s)
            ):
                heading = rng.range(0.0, TAU)
                return {
                    "size": cfg["room_size"],
                    "obstacles": obstacles,
                    "start": {"x": start[0], "y": start[1], "heading": heading},
                    "goal": list(goal),
                }
    raise GenerationError("no start and goal fit")


def place_goal(
    cfg: Config, room: dict[str, Any], robot: Sequence[float], rng: Rng
) -> list[float] | None:
    """A new goal for a robot at `robot`: the goal rule, at least min_start_goal from it."""
    q = goal_clearance(cfg)
    for _ in range(cfg["placement_tries"]):
        goal = _point(cfg, rng, q)
        if math.dist(robot, goal) >= cfg["min_start_goal"] and _free(room["obstacles"], goal, q):
            return list(goal)
    return None


def place_start(cfg: Config, room: dict[str, Any], rng: Rng) -> dict[str, float] | None:
    """A new free pose for the room's goal: the start rule, at least min_start_goal from it."""
    s = start_clearance(cfg)
    for _ in range(cfg["placement_tries"]):
        p = _point(cfg, rng, s)
        if math.dist(p, room["goal"]) >= cfg["min_start_goal"] and _free(room["obstacles"], p, s):
            return {"x": p[0], "y": p[1], "heading": rng.range(0.0, TAU)}
    return None
