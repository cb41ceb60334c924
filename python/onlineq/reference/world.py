"""The robot world of §5.1–5.2, written to be read beside the paper (the NumPy oracle).

A square walled room [0, L]² with convex polygonal (or circular) obstacles; a disc-shaped robot
with five range finders at −30°…+30° (§5.1, Fig. 3), which also knows the distance and angle to the
goal; six actions (turn left 15°, keep heading, turn right 15°, each with or without a forward move,
§5.2); a payoff only at the end of a trial (§5.2 "Goal", "Crash", "Safe").

No random numbers are drawn here: a room (the dict exported by the Rust side, or drawn by
``rooms.generate_room``) is given. A robot of radius 0 is a point: its swept disc is the move's
segment.

References
----------
Rummery & Niranjan (1994), §5.1 (room, sensors), §5.2 (actions, payoffs, coarse coding).
"""

from __future__ import annotations

import copy
import math
from collections.abc import Mapping, Sequence
from typing import Any, NamedTuple

import numpy as np

from onlineq.config import V0_1_WORLD

Config = dict[str, Any]
Room = Mapping[str, Any]
Vec = tuple[float, float]

#: Every world parameter, as version 0.1 set them (the named world "v0.1"), with the paper's
#: value where it gives one (§5.1–5.2): §5.1's five rays at −30°…+30° every 15° and its convex
#: polygonal obstacles, §5.2's turn of 15°, move d, 200-step timeout, goal payoff 1, crash payoff
#: 0.5·exp(−2 d_goal / L) and +0.3 "safe" bonus, and the coarse coding's centres. The *numbers*
#: are the core's preset (`onlineq.config.V0_1_WORLD`, read from `WorldConfig::v0_1()`): one
#: table, not a copy; the *physics* below is this module's own. The cross-checks pass every field
#: explicitly.
DEFAULT_CONFIG: Config = copy.deepcopy(V0_1_WORLD)

#: Outcome names, indexed by outcome code (World.step returns the code).
OUTCOMES = ("running", "goal", "crash", "timeout")
RUNNING, GOAL, CRASH, TIMEOUT = 0, 1, 2, 3

N_ACTIONS = 6
TWO_PI = 2.0 * math.pi


class Pose(NamedTuple):
    """Position (x, y) of the robot's centre and its heading in radians, in [0, 2π)."""

    x: float
    y: float
    heading: float


def make_config(overrides: Mapping[str, Any] | None = None) -> Config:
    """A full config: DEFAULT_CONFIG with `overrides` applied (the `coding` dict key by key; the
    `obstacles` dict as a whole, its overlap flags True unless given)."""
    cfg = copy.deepcopy(DEFAULT_CONFIG)
    for key, value in (overrides or {}).items():
        if key not in cfg:
            raise ValueError(f"config: unknown field {key!r}; allowed: {sorted(cfg)}")
        if key == "coding":
            for ckey, cvalue in value.items():
                if ckey not in cfg["coding"]:
                    raise ValueError(
                        f"config: unknown field coding.{ckey}; allowed: {sorted(cfg['coding'])}"
                    )
                cfg["coding"][ckey] = cvalue
        elif key == "obstacles":
            cfg["obstacles"] = {"overlap": True, "overlap_walls": True, **value}
        else:
            cfg[key] = value
    return cfg


def as_pose(pose: Pose | Mapping[str, float] | Sequence[float]) -> Pose:
    """Accept a Pose, a dict {"x", "y", "heading"} (the room's "start") or a 3-sequence."""
    if isinstance(pose, Mapping):
        return Pose(float(pose["x"]), float(pose["y"]), float(pose["heading"]))
    x, y, heading = pose
    return Pose(float(x), float(y), float(heading))


def sigmoid(z: float | np.ndarray) -> Any:
    """σ(z) = 1/(1 + e^−z); e^−z may overflow to inf for very negative z, giving exactly 0."""
    with np.errstate(over="ignore"):
        return 1.0 / (1.0 + np.exp(-np.asarray(z, dtype=float)))


def wrap_heading(h: float) -> float:
    """Heading wrapped to [0, 2π)."""
    h = h % TWO_PI
    if h >= TWO_PI:  # a tiny negative h rounds to exactly 2π
        h = 0.0
    return h


def wrap_angle(a: float) -> float:
    """Angle wrapped to (−π, π]; exactly −π maps to +π."""
    while a <= -math.pi:
        a += TWO_PI
    while a > math.pi:
        a -= TWO_PI
    return a


# --------------------------------------------------------------------------------------------
# Small 2-D helpers
# --------------------------------------------------------------------------------------------


def _cross(u: Vec, v: Vec) -> float:
    return u[0] * v[1] - u[1] * v[0]


def _dot(u: Vec, v: Vec) -> float:
    return u[0] * v[0] + u[1] * v[1]


def _sub(u: Vec, v: Vec) -> Vec:
    return (u[0] - v[0], u[1] - v[1])


def _vertices(obstacle: Mapping[str, Any]) -> list[Vec]:
    return [(float(v[0]), float(v[1])) for v in obstacle["vertices"]]


def _edges(obstacle: Mapping[str, Any]) -> list[tuple[Vec, Vec]]:
    """The edges (a, b) of a polygon, the last one closing back to the first vertex."""
    vs = _vertices(obstacle)
    return [(vs[i], vs[(i + 1) % len(vs)]) for i in range(len(vs))]


def _centre(obstacle: Mapping[str, Any]) -> Vec:
    return (float(obstacle["centre"][0]), float(obstacle["centre"][1]))


def _ray_segment(o: Vec, d: Vec, a: Vec, b: Vec) -> float | None:
    """Smallest t ≥ 0 with o + t·d on the segment [a, b] (None if parallel or missed).

    Solves o + t·d = a + s·(b − a) with Cramer's rule: t = (w×e)/(d×e), s = (w×d)/(d×e), w = a − o.
    """
    e = _sub(b, a)
    denom = _cross(d, e)
    if denom == 0.0:
        return None  # parallel (a ray grazing along an edge also meets the adjacent edges)
    w = _sub(a, o)
    t = _cross(w, e) / denom
    s = _cross(w, d) / denom
    if t >= 0.0 and 0.0 <= s <= 1.0:
        return t
    return None


def _ray_circle_roots(o: Vec, d: Vec, c: Vec, r: float) -> tuple[float, float] | None:
    """Both roots t1 ≤ t2 of |o + t·d − c|² = r² (None if the line misses the circle)."""
    f = _sub(o, c)
    qa = _dot(d, d)
    qb = _dot(f, d)
    qc = _dot(f, f) - r * r
    disc = qb * qb - qa * qc
    if disc < 0.0:
        return None
    root = math.sqrt(disc)
    return ((-qb - root) / qa, (-qb + root) / qa)


# --------------------------------------------------------------------------------------------
# Range finders (§5.1)
# --------------------------------------------------------------------------------------------


def _ray_to_walls(size: float, o: Vec, d: Vec) -> float:
    """Distance from o (inside [0, L]²) along d to the first wall."""
    best = math.inf
    for k in (0, 1):
        if d[k] > 0.0:
            best = min(best, (size - o[k]) / d[k])
        elif d[k] < 0.0:
            best = min(best, (0.0 - o[k]) / d[k])
    return best


def cast_ray(room: Room, origin: Sequence[float], angle: float, max_range: float) -> float:
    """Exact distance from `origin` along the absolute direction `angle` (radians) to the first
    wall of [0, L]² or obstacle boundary (polygon edges, circles), at most `max_range`.
    """
    o: Vec = (float(origin[0]), float(origin[1]))
    d: Vec = (math.cos(angle), math.sin(angle))
    best = min(float(max_range), _ray_to_walls(float(room["size"]), o, d))
    for obstacle in room["obstacles"]:
        if obstacle["kind"] == "polygon":
            for a, b in _edges(obstacle):
                t = _ray_segment(o, d, a, b)
                if t is not None:
                    best = min(best, t)
        elif obstacle["kind"] == "circle":
            roots = _ray_circle_roots(o, d, _centre(obstacle), float(obstacle["radius"]))
            if roots is not None:
                # the first boundary crossing ahead: the near root, or the far one from inside
                ahead = [t for t in roots if t >= 0.0]
                if ahead:
                    best = min(best, ahead[0])
        else:
            raise ValueError(f"obstacle kind {obstacle['kind']!r}; allowed: 'polygon', 'circle'")
    return best


def max_range_of(cfg: Config, room: Room) -> float:
    """The range finders' maximum range: cfg max_range, or the room diagonal L·√2 if None."""
    if cfg["max_range"] is None:
        return float(room["size"]) * math.sqrt(2.0)
    return float(cfg["max_range"])


def sense(cfg: Config, room: Room, pose: Pose | Mapping[str, float]) -> np.ndarray:
    """Raw sensor readings (§5.1): the ray ranges at heading + ray_angles (config order), then the
    goal distance, then the goal angle atan2(gy − y, gx − x) − heading wrapped to (−π, π].
    """
    p = as_pose(pose)
    rng_max = max_range_of(cfg, room)
    readings = [
        cast_ray(room, (p.x, p.y), p.heading + math.radians(deg), rng_max)
        for deg in cfg["ray_angles_deg"]
    ]
    gx, gy = float(room["goal"][0]), float(room["goal"][1])
    readings.append(math.hypot(gx - p.x, gy - p.y))
    readings.append(wrap_angle(math.atan2(gy - p.y, gx - p.x) - p.heading))
    return np.array(readings, dtype=float)


# --------------------------------------------------------------------------------------------
# Coarse coding (§5.2: 3 inputs per range, 5 for the goal distance, 6 for the goal angle)
# --------------------------------------------------------------------------------------------


def code(cfg: Config, raw: Sequence[float] | np.ndarray) -> np.ndarray:
    """Coarse-code the raw readings into network inputs in (0, 1) (§5.2).

    Per ray, per range centre c: σ((c − r)/(c·range_scale_ratio)) (rises as the range falls);
    per distance centre c: σ((c − d)/(c·distance_scale_ratio)); per angle centre c (radians):
    σ((θ − c)/s) with s = angle_scale_deg in radians. 3·5 + 5 + 6 = 26 values by default.
    """
    coding = cfg["coding"]
    raw = np.asarray(raw, dtype=float)
    n_rays = len(raw) - 2
    ranges, d_goal, theta = raw[:n_rays], raw[n_rays], raw[n_rays + 1]
    inputs: list[float] = []
    for r in ranges:
        for c in coding["range_centres"]:
            inputs.append(float(sigmoid((c - r) / (c * coding["range_scale_ratio"]))))
    for c in coding["distance_centres"]:
        inputs.append(float(sigmoid((c - d_goal) / (c * coding["distance_scale_ratio"]))))
    s = math.radians(coding["angle_scale_deg"])
    for c_deg in coding["angle_centres_deg"]:
        inputs.append(float(sigmoid((theta - math.radians(c_deg)) / s)))
    return np.array(inputs, dtype=float)


# --------------------------------------------------------------------------------------------
# Motion and collisions (§5.1 "until an action results in a collision with an obstacle")
# --------------------------------------------------------------------------------------------


def _point_segment_distance(p: Vec, a: Vec, b: Vec) -> float:
    e = _sub(b, a)
    ee = _dot(e, e)
    s = 0.0 if ee == 0.0 else min(1.0, max(0.0, _dot(_sub(p, a), e) / ee))
    return math.hypot(p[0] - (a[0] + s * e[0]), p[1] - (a[1] + s * e[1]))


def _inside_convex(p: Vec, vertices: list[Vec]) -> bool:
    """Is p inside (or on) the convex polygon? (p on the same side of every edge; any winding.)"""
    sides = [
        _cross(_sub(vertices[(i + 1) % len(vertices)], vertices[i]), _sub(p, vertices[i]))
        for i in range(len(vertices))
    ]
    return all(s >= 0.0 for s in sides) or all(s <= 0.0 for s in sides)


def distance_to_obstacle(p: Sequence[float], obstacle: Mapping[str, Any]) -> float:
    """Distance from the point p to the obstacle's region (0 on or inside it)."""
    c: Vec = (float(p[0]), float(p[1]))
    if obstacle["kind"] == "circle":
        return max(0.0, math.hypot(*_sub(c, _centre(obstacle))) - float(obstacle["radius"]))
    if _inside_convex(c, _vertices(obstacle)):
        return 0.0
    return min(_point_segment_distance(c, a, b) for a, b in _edges(obstacle))


def touches(room: Room, p: Sequence[float], radius: float) -> bool:
    """Does the disc of `radius` centred at p touch (distance ≤ radius) a wall or an obstacle?"""
    c: Vec = (float(p[0]), float(p[1]))
    size = float(room["size"])
    if not (radius < c[0] < size - radius and radius < c[1] < size - radius):
        return True  # the centre is outside the open square (radius, L − radius)²
    for obstacle in room["obstacles"]:
        if obstacle["kind"] == "polygon":
            if _inside_convex(c, _vertices(obstacle)):
                return True
            if any(_point_segment_distance(c, a, b) <= radius for a, b in _edges(obstacle)):
                return True
        elif math.hypot(*_sub(c, _centre(obstacle))) <= float(obstacle["radius"]) + radius:
            return True
    return False


def _sweep_times(room: Room, p: Vec, d: Vec, radius: float) -> list[float]:
    """Every t ≥ 0 at which the disc centred at p + t·d reaches the boundary of the region it may
    not enter (the disc starts outside it). The first such t is the first contact.
    """
    times: list[float] = []
    size = float(room["size"])
    # walls: the centre must stay in [radius, L − radius]²
    for k in (0, 1):
        if d[k] > 0.0:
            times.append((size - radius - p[k]) / d[k])
        elif d[k] < 0.0:
            times.append((radius - p[k]) / d[k])
    for obstacle in room["obstacles"]:
        if obstacle["kind"] == "circle":
            # disc vs circle = centre ray vs the circle of radius R + radius
            roots = _ray_circle_roots(p, d, _centre(obstacle), float(obstacle["radius"]) + radius)
            if roots is not None:
                times.append(roots[0])
            continue
        for a, b in _edges(obstacle):
            # disc vs segment = centre ray vs the segment's two end circles ...
            for end in (a, b):
                roots = _ray_circle_roots(p, d, end, radius)
                if roots is not None:
                    times.append(roots[0])
            # ... and vs the segment's two offset copies at distance ±radius
            e = _sub(b, a)
            length = math.hypot(e[0], e[1])
            n = (-e[1] / length, e[0] / length)
            for sign in (1.0, -1.0):
                a_off = (a[0] + sign * radius * n[0], a[1] + sign * radius * n[1])
                b_off = (b[0] + sign * radius * n[0], b[1] + sign * radius * n[1])
                t = _ray_segment(p, d, a_off, b_off)
                if t is not None:
                    times.append(t)
    return [t for t in times if t >= 0.0]


def first_contact(
    room: Room, p: Sequence[float], direction: Sequence[float], length: float, radius: float
) -> float | None:
    """Smallest t in [0, length] at which a disc of `radius` centred at p + t·direction touches an
    obstacle or a wall (its centre leaves [radius, L − radius]²); 0 if it touches at the start;
    None if the whole move is free. `direction` is a unit vector (dx, dy).
    """
    start: Vec = (float(p[0]), float(p[1]))
    d: Vec = (float(direction[0]), float(direction[1]))
    if touches(room, start, radius):
        return 0.0
    hits = [t for t in _sweep_times(room, start, d, radius) if t <= length]
    return min(hits) if hits else None


def check_action(action: Any, n_actions: int = N_ACTIONS) -> int:
    """The action as an int, or ValueError if it is not an integer in 0..n_actions−1."""
    ok = isinstance(action, (int, np.integer)) and not isinstance(action, (bool, np.bool_))
    if not ok or not 0 <= int(action) < n_actions:
        raise ValueError(f"action = {action!r}: must be an integer in 0..{n_actions - 1}")
    return int(action)


def step_pose(
    cfg: Config, room: Room, pose: Pose | Mapping[str, float], action: int
) -> tuple[Pose, bool]:
    """Apply an action (§5.2): turn [+turn_deg, 0, −turn_deg][a % 3] (+ = counter-clockwise), then
    move forward move_distance iff a < 3. A move that would touch an obstacle or wall is a crash:
    the robot stops at the contact position, heading kept. Returns (new pose, crashed).
    """
    a = check_action(action)
    p = as_pose(pose)
    turn = (cfg["turn_deg"], 0.0, -cfg["turn_deg"])[a % 3]
    heading = wrap_heading(p.heading + math.radians(turn))
    if a >= 3:
        return Pose(p.x, p.y, heading), False  # no move => no crash
    d = (math.cos(heading), math.sin(heading))
    t = first_contact(room, (p.x, p.y), d, cfg["move_distance"], cfg["robot_radius"])
    if t is None:
        t, crashed = cfg["move_distance"], False
    else:
        crashed = True
    return Pose(p.x + t * d[0], p.y + t * d[1], heading), crashed


def payoff(cfg: Config, outcome: str | int, d_goal: float) -> float:
    """The payoff of an outcome (§5.2): running 0; goal goal_payoff; crash
    crash_scale·exp(−crash_decay·d_goal/L) with L = cfg room_size; timeout crash payoff +
    timeout_bonus.
    """
    name = OUTCOMES[outcome] if isinstance(outcome, int) else outcome
    crash = cfg["crash_scale"] * math.exp(-cfg["crash_decay"] * d_goal / cfg["room_size"])
    if name == "running":
        return 0.0
    if name == "goal":
        return float(cfg["goal_payoff"])
    if name == "crash":
        return crash
    if name == "timeout":
        return crash + cfg["timeout_bonus"]
    raise ValueError(f"outcome = {outcome!r}: must be one of {OUTCOMES} or 0..3")


class World:
    """One trial in one room: the robot starts at room["start"] and steps until it reaches the
    goal, crashes or times out (§5.1).

    Attributes: `pose` (Pose), `steps` (actions taken), `outcome` (code: 0 running, 1 goal,
    2 crash, 3 timeout).
    """

    def __init__(self, cfg: Config, room: Room) -> None:
        if float(room["size"]) != float(cfg["room_size"]):
            raise ValueError(
                f"room.size = {room['size']}: must equal config room_size = {cfg['room_size']}"
            )
        self.cfg = cfg
        self.room = room
        self.reset()

    def reset(self) -> None:
        """Back to the start pose, no steps taken, running."""
        self.pose = as_pose(self.room["start"])
        self.steps = 0
        self.outcome = RUNNING

    def goal_distance(self) -> float:
        """Distance from the robot's centre to the goal."""
        gx, gy = float(self.room["goal"][0]), float(self.room["goal"][1])
        return math.hypot(gx - self.pose.x, gy - self.pose.y)

    def observe(self) -> np.ndarray:
        """The network inputs at the current pose: code(sense())."""
        return code(self.cfg, sense(self.cfg, self.room, self.pose))

    def step(self, action: int) -> tuple[int, float]:
        """Take one action; returns (outcome code, payoff)."""
        a = check_action(action)
        if self.outcome != RUNNING:
            raise RuntimeError(f"step after the trial ended ({OUTCOMES[self.outcome]})")
        self.pose, crashed = step_pose(self.cfg, self.room, self.pose, a)
        self.steps += 1
        if crashed:
            self.outcome = CRASH  # payoff from the contact position
        elif self.goal_distance() <= self.cfg["goal_radius"]:
            self.outcome = GOAL
        elif self.steps == self.cfg["max_steps"]:
            self.outcome = TIMEOUT  # payoff from the current position
        return self.outcome, payoff(self.cfg, self.outcome, self.goal_distance())
