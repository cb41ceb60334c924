"""Hand-computed checks of the reference world (§5.1–5.2): rays, sensing, coding, motion, payoff."""

import math

import numpy as np
import pytest

import reference as ref
from reference import anatomy as ref_anatomy
from reference import continuing as ref_continuing
from reference import rooms, world

CFG = ref.make_config()
SQUARE = {  # the square [4, 6]², CCW
    "kind": "polygon",
    "vertices": [[4.0, 4.0], [6.0, 4.0], [6.0, 6.0], [4.0, 6.0]],
    "centre": [5.0, 5.0],
    "bound_radius": math.sqrt(2.0),
}
CIRCLE = {"kind": "circle", "centre": [5.0, 5.0], "radius": 1.0}


def room(*obstacles, goal=(8.0, 8.0), start=(1.0, 1.0, 0.0)):
    return {
        "size": 10.0,
        "goal": list(goal),
        "start": {"x": start[0], "y": start[1], "heading": start[2]},
        "obstacles": list(obstacles),
    }


# ------------------------------------------------------------------------------- rays


@pytest.mark.parametrize(
    ("origin", "angle", "expected"),
    [
        ((2.0, 3.0), 0.0, 8.0),
        ((2.0, 3.0), math.pi / 2, 7.0),
        ((2.0, 3.0), math.pi, 2.0),
        ((2.0, 3.0), -math.pi / 2, 3.0),
        ((5.0, 5.0), math.pi / 4, 5.0 * math.sqrt(2.0)),  # into the corner (10, 10)
        ((2.0, 3.0), math.atan2(7.0, 1.0), math.hypot(1.0, 7.0)),  # wall y = 10 at x = 3
    ],
)
def test_ray_at_wall(origin, angle, expected):
    assert ref.cast_ray(room(), origin, angle, 100.0) == pytest.approx(expected, rel=1e-12)


def test_ray_clamped_to_max_range():
    assert ref.cast_ray(room(), (2.0, 3.0), 0.0, 1.5) == 1.5


@pytest.mark.parametrize(
    ("origin", "angle", "expected"),
    [
        ((1.0, 5.0), 0.0, 3.0),  # face x = 4
        ((5.0, 1.0), math.pi / 2, 3.0),  # face y = 4
        ((9.0, 5.0), math.pi, 3.0),  # face x = 6
        ((1.0, 1.0), math.pi / 4, 3.0 * math.sqrt(2.0)),  # corner (4, 4)
        ((1.0, 5.0), math.atan2(0.5, 3.0), math.hypot(3.0, 0.5)),  # x = 4 at y = 5.5
        ((1.0, 7.0), 0.0, 9.0),  # passes above the square to the wall
    ],
)
def test_ray_at_square_obstacle(origin, angle, expected):
    got = ref.cast_ray(room(SQUARE), origin, angle, 100.0)
    assert got == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize(
    ("origin", "angle", "expected"),
    [
        ((1.0, 5.0), 0.0, 3.0),
        ((1.0, 5.6), 0.0, 4.0 - 0.8),  # chord: sqrt(1 − 0.6²) = 0.8
        ((1.0, 6.5), 0.0, 9.0),  # misses the circle
        ((5.0, 1.0), math.pi / 2, 3.0),
    ],
)
def test_ray_at_circle(origin, angle, expected):
    got = ref.cast_ray(room(CIRCLE), origin, angle, 100.0)
    assert got == pytest.approx(expected, rel=1e-12)


def test_sense_rays_and_goal():
    r = room(SQUARE, goal=(1.0, 9.0))
    raw = ref.sense(CFG, r, ref.Pose(1.0, 5.0, 0.0))
    slant = 3.0 / math.cos(math.radians(15.0))  # ±15° rays hit the face x = 4 (|y − 5| < 1)
    # ±30° rays pass the square and reach the walls y = 0 / y = 10 at distance 5/sin 30° = 10
    expected = [10.0, slant, 3.0, slant, 10.0, 4.0, math.pi / 2]
    np.testing.assert_allclose(raw, expected, rtol=1e-12)


def test_goal_angle_wraps_to_plus_pi():
    # goal straight below while facing up: atan2(−1, 0) − π/2 = −π exactly, which maps to +π
    r = room(goal=(5.0, 3.0))
    raw = ref.sense(CFG, r, ref.Pose(5.0, 5.0, math.pi / 2))
    assert raw[-1] == math.pi
    # goal to the right while facing 350°: the angle is +10°, not −350°
    raw = ref.sense(CFG, room(goal=(7.0, 5.0)), ref.Pose(5.0, 5.0, math.radians(350.0)))
    assert raw[-1] == pytest.approx(math.radians(10.0), rel=1e-12)


def test_default_max_range_is_diagonal():
    cfg = ref.make_config({"ray_angles_deg": [45.0]})
    raw = ref.sense(cfg, room(), ref.Pose(0.0, 0.0, 0.0))
    assert raw[0] == pytest.approx(10.0 * math.sqrt(2.0), rel=1e-12)
    cfg = ref.make_config({"ray_angles_deg": [45.0], "max_range": 2.0})
    assert ref.sense(cfg, room(), ref.Pose(0.0, 0.0, 0.0))[0] == 2.0


# ------------------------------------------------------------------------------- coding


def test_coding_is_half_at_each_centre():
    # every ray at range 1 (the 2nd range centre), distance 4 (4th centre), angle 20° (4th)
    raw = [1.0] * 5 + [4.0, math.radians(20.0)]
    x = ref.code(CFG, raw)
    assert x.shape == (26,)
    assert [x[3 * k + 1] for k in range(5)] == pytest.approx([0.5] * 5, abs=1e-15)
    assert x[15 + 3] == pytest.approx(0.5, abs=1e-15)
    assert x[20 + 3] == pytest.approx(0.5, abs=1e-15)
    # one scale away from a centre: σ(±1)
    assert x[0] == pytest.approx(1.0 / (1.0 + math.exp((1.0 - 0.5) / (0.5 * 0.25))))
    assert x[20 + 2] == pytest.approx(1.0 / (1.0 + math.exp(-4.0)))  # (20° − (−20°))/10° = 4


def test_range_inputs_turn_on_as_range_falls():
    near = ref.code(CFG, [0.05] * 5 + [1.0, 0.0])
    far = ref.code(CFG, [9.0] * 5 + [1.0, 0.0])
    assert np.all(near[:15] > 0.97)
    assert np.all(far[:15] < 1e-6)


# ------------------------------------------------------------------------------- motion


def test_actions_turn_then_move():
    r = room()
    p0 = ref.Pose(5.0, 5.0, 0.0)
    left, crashed = ref.step_pose(CFG, r, p0, 0)
    h = math.radians(15.0)
    assert not crashed
    assert left == pytest.approx((5.0 + 0.25 * math.cos(h), 5.0 + 0.25 * math.sin(h), h))
    assert ref.step_pose(CFG, r, p0, 1)[0] == pytest.approx((5.25, 5.0, 0.0))
    right, _ = ref.step_pose(CFG, r, p0, 2)
    assert right.heading == pytest.approx(2 * math.pi - h)  # wrapped into [0, 2π)
    assert right.y < 5.0
    assert ref.step_pose(CFG, r, p0, 3)[0] == pytest.approx((5.0, 5.0, h))
    assert ref.step_pose(CFG, r, p0, 4)[0] == (5.0, 5.0, 0.0)
    assert ref.step_pose(CFG, r, p0, 5)[0] == pytest.approx((5.0, 5.0, 2 * math.pi - h))


@pytest.mark.parametrize("bad", [-1, 6, 1.0, True, "1", None])
def test_invalid_action(bad):
    with pytest.raises(ValueError, match=r"action.*0\.\.5"):
        ref.step_pose(CFG, room(), ref.Pose(5.0, 5.0, 0.0), bad)


THIN = {  # a thin wall x ∈ [5.1, 5.12], y ∈ [4, 6]
    "kind": "polygon",
    "vertices": [[5.1, 4.0], [5.12, 4.0], [5.12, 6.0], [5.1, 6.0]],
    "centre": [5.11, 5.0],
    "bound_radius": 1.0,
}


def test_swept_crash_into_thin_obstacle():
    cfg = ref.make_config({"move_distance": 1.0})
    r = room(THIN)
    # the end point (5.8, 5) is clear of the wall (5.8 − 0.2 > 5.12), but the move passes it
    assert not world.touches(r, (5.8, 5.0), 0.2)
    pose, crashed = ref.step_pose(cfg, r, ref.Pose(4.8, 5.0, 0.0), 1)
    assert crashed
    assert pose == pytest.approx((5.1 - 0.2, 5.0, 0.0), abs=1e-12)


def test_first_contact_at_a_vertex():
    # moving along y = 6.1, the disc (r = 0.2) first touches the corner (5.1, 6) when
    # (5.1 − x)² + 0.1² = 0.2²
    t = ref.first_contact(room(THIN), (4.0, 6.1), (1.0, 0.0), 3.0, 0.2)
    assert t == pytest.approx(1.1 - math.sqrt(0.03), rel=1e-12)
    # just above the reach of the corner: free
    assert ref.first_contact(room(THIN), (4.0, 6.21), (1.0, 0.0), 3.0, 0.2) is None


def test_first_contact_circle_wall_and_start():
    r = room({"kind": "circle", "centre": [5.0, 5.0], "radius": 0.5})
    assert ref.first_contact(r, (3.0, 5.0), (1.0, 0.0), 2.0, 0.2) == pytest.approx(1.3)
    assert ref.first_contact(r, (3.0, 5.0), (1.0, 0.0), 1.2, 0.2) is None
    assert ref.first_contact(r, (9.5, 2.0), (1.0, 0.0), 1.0, 0.2) == pytest.approx(0.3)
    assert ref.first_contact(r, (9.5, 2.0), (1.0, 0.0), 0.2, 0.2) is None
    assert ref.first_contact(r, (9.5, 2.0), (-1.0, 0.0), 1.0, 0.2) is None
    assert ref.first_contact(r, (5.0, 5.69), (0.0, 1.0), 1.0, 0.2) == 0.0  # touching at start
    assert ref.first_contact(r, (0.2, 2.0), (1.0, 0.0), 1.0, 0.2) == 0.0  # on the wall limit


def test_first_contact_matches_brute_force_march():
    """Random moves near a random convex polygon: no touch before t, a touch at t."""
    gen = np.random.default_rng(7)
    for _ in range(60):
        n = int(gen.integers(3, 7))
        angles = np.sort(gen.uniform(0.0, 2 * math.pi, n))
        radii = gen.uniform(0.5, 1.5, n)
        verts = [
            [5 + rr * math.cos(a), 5 + rr * math.sin(a)]
            for a, rr in zip(angles, radii, strict=True)
        ]
        poly = {"kind": "polygon", "vertices": verts, "centre": [5, 5], "bound_radius": 1.5}
        r = room(poly)
        p = gen.uniform(2.0, 8.0, 2)
        if world.touches(r, p, 0.2):
            continue
        heading = gen.uniform(0.0, 2 * math.pi)
        d = (math.cos(heading), math.sin(heading))
        t = ref.first_contact(r, p, d, 3.0, 0.2)
        ts = np.linspace(0.0, 3.0 if t is None else t, 300)[:-1]
        assert not any(world.touches(r, p + s * np.array(d), 0.2) for s in ts)
        if t is not None:
            assert world.touches(r, p + (t + 1e-9) * np.array(d), 0.2)


# ------------------------------------------------------------------------------- payoff, World


def test_payoff_values():
    crash = 0.5 * math.exp(-2.0 * 3.0 / 10.0)
    assert ref.payoff(CFG, "running", 3.0) == 0.0
    assert ref.payoff(CFG, "goal", 3.0) == 1.0
    assert ref.payoff(CFG, "crash", 3.0) == pytest.approx(crash, rel=1e-15)
    assert ref.payoff(CFG, "timeout", 3.0) == pytest.approx(crash + 0.3, rel=1e-15)


def test_world_reaches_goal():
    w = ref.World(CFG, room(goal=(5.0, 5.0), start=(2.0, 5.0, 0.0)))
    results = [w.step(1) for _ in range(10)]  # 2 + 10·0.25 = 4.5: distance 0.5 = goal_radius
    assert results[:9] == [(ref.RUNNING, 0.0)] * 9
    assert results[9] == (ref.GOAL, 1.0)
    assert w.steps == 10
    with pytest.raises(RuntimeError):
        w.step(1)


def test_world_crash_payoff_from_contact_position():
    w = ref.World(CFG, room(goal=(5.0, 5.0), start=(9.7, 5.0, 0.0)))
    outcome, r = w.step(1)  # the move of 0.25 is cut at x = 10 − 0.2
    assert outcome == ref.CRASH
    assert w.pose == pytest.approx((9.8, 5.0, 0.0))
    assert r == pytest.approx(0.5 * math.exp(-2.0 * 4.8 / 10.0), rel=1e-12)


def test_world_timeout():
    cfg = ref.make_config({"max_steps": 3})
    w = ref.World(cfg, room(goal=(5.0, 2.0), start=(5.0, 5.0, 0.0)))
    assert w.step(4) == (ref.RUNNING, 0.0)
    assert w.step(3) == (ref.RUNNING, 0.0)
    outcome, r = w.step(5)
    assert outcome == ref.TIMEOUT
    assert r == pytest.approx(0.5 * math.exp(-2.0 * 3.0 / 10.0) + 0.3, rel=1e-12)
    np.testing.assert_array_equal(w.observe(), ref.code(cfg, ref.sense(cfg, w.room, w.pose)))


def test_world_rejects_bad_action_without_stepping():
    w = ref.World(CFG, room(goal=(5.0, 5.0), start=(2.0, 5.0, 0.0)))
    with pytest.raises(ValueError, match="action"):
        w.step(7)
    assert w.steps == 0
    assert w.pose == (2.0, 5.0, 0.0)


# ------------------------------------------------------------------ a point robot (radius 0)


def test_point_robot_stops_on_the_boundary_of_a_sliver():
    cfg = ref.make_config({"robot_radius": 0.0, "move_distance": 1.0})
    sliver = {
        "kind": "polygon",
        "vertices": [[5.3, 4.0], [5.31, 4.0], [5.31, 6.0], [5.3, 6.0]],
        "centre": [5.305, 5.0],
        "bound_radius": 1.0001,
    }
    pose, crashed = ref.step_pose(cfg, room(sliver), (5.0, 5.0, 0.0), 1)
    assert crashed and pose.x == pytest.approx(5.3, abs=1e-12) and pose.y == 5.0
    pose, crashed = ref.step_pose(cfg, room(sliver), (5.0, 6.5, 0.0), 1)
    assert not crashed and pose.x == pytest.approx(6.0)


# ------------------------------------------------------------------ rooms: streams and rules


def test_streams_reference_values():
    # SplitMix64's published first output from state 0, and FNV-1a of the empty string.
    assert rooms.splitmix64(0)[1] == 0xE220A8397B1DCDAF
    assert rooms.fnv1a("") == 0xCBF29CE484222325
    r = rooms.Rng(1)
    u = [r.uniform() for _ in range(2000)]
    assert all(0.0 <= x < 1.0 for x in u) and abs(sum(u) / 2000 - 0.5) < 0.03
    assert {r.int_inclusive(3, 5) for _ in range(200)} == {3, 4, 5}
    assert rooms.derive_seed(7, "rooms") != rooms.derive_seed(7, "test-rooms")


def test_convex_hull_drops_interior_and_collinear_points():
    pts = [(0.0, 0.0), (2.0, 0.0), (1.0, 0.0), (2.0, 2.0), (0.0, 2.0), (1.0, 1.0), (2.0, 2.0)]
    assert rooms.convex_hull(pts) == [(0.0, 0.0), (2.0, 0.0), (2.0, 2.0), (0.0, 2.0)]


def _square(x0, y0, x1, y1):
    return {
        "kind": "polygon",
        "vertices": [[x0, y0], [x1, y0], [x1, y1], [x0, y1]],
        "centre": [(x0 + x1) / 2, (y0 + y1) / 2],
        "bound_radius": math.hypot(x1 - x0, y1 - y0) / 2,
    }


def test_overlap_and_inside_room():
    a = _square(1, 1, 2, 2)
    assert rooms.overlap(a, _square(2, 1.5, 3, 2.5))  # touching
    assert rooms.overlap(a, _square(1.2, 1.2, 1.4, 1.4))  # contained
    assert not rooms.overlap(a, _square(2.1, 2.1, 3, 3))
    c = {"kind": "circle", "centre": [2.5, 1.5], "radius": 0.5}
    assert rooms.overlap(a, c) and rooms.overlap(c, a)
    assert not rooms.overlap(a, {"kind": "circle", "centre": [2.6, 1.5], "radius": 0.5})
    assert rooms.inside_room(a, 10.0) and not rooms.inside_room(_square(-0.1, 0, 1, 1), 10.0)
    assert rooms.inside_room(c, 3.0) and not rooms.inside_room(c, 2.9)


@pytest.mark.parametrize(
    "overrides",
    [
        {},
        {"start_clearance": 0.6, "goal_clearance": 0.0, "robot_radius": 0.0},
        {
            "obstacles": {
                "kind": "polygons",
                "count_min": 6,
                "count_max": 8,
                "overlap": False,
                "overlap_walls": False,
                "points": 6,
                "radius_min": 0.5,
                "radius_max": 1.5,
            }
        },
        {
            "obstacles": {
                "kind": "circles",
                "count_min": 8,
                "count_max": 12,
                "overlap": False,
                "radius_min": 0.5,
                "radius_max": 1.5,
            }
        },
    ],
)
def test_generated_rooms_obey_the_rules(overrides):
    cfg = ref.make_config(overrides)
    s, q = rooms.start_clearance(cfg), rooms.goal_clearance(cfg)
    for k in range(30):
        r = rooms.stream_room(cfg, 1, "rooms", k)
        start = (r["start"]["x"], r["start"]["y"])
        assert all(s <= v <= 10 - s for v in start) and all(q <= v <= 10 - q for v in r["goal"])
        assert all(world.distance_to_obstacle(start, o) > s for o in r["obstacles"])
        assert all(world.distance_to_obstacle(r["goal"], o) > q for o in r["obstacles"])
        assert math.dist(start, r["goal"]) >= cfg["min_start_goal"]
        obs = r["obstacles"]
        if not cfg["obstacles"]["overlap"]:
            assert not any(rooms.overlap(a, b) for i, a in enumerate(obs) for b in obs[i + 1 :])
        if not cfg["obstacles"]["overlap_walls"]:
            assert all(rooms.inside_room(o, 10.0) for o in obs)


# ------------------------------------------------------------------ anatomy, continuing


def test_anatomy_of_a_wall_dead_ahead_and_a_spin():
    r = room(start=(9.5, 5.0, 0.0))
    w = ref.World(CFG, r)
    poses = [w.pose]
    while not w.outcome:
        w.step(1)
        poses.append(w.pose)
    got = ref_anatomy.classify(CFG, r, poses, w.outcome)
    assert (got["kind"], got["wall"], got["early"], got["seen_by"]) == ("head_on", True, True, 0)
    assert got["bearing"] == pytest.approx(0.0, abs=1e-12)
    spin = [(5.0, 5.0, world.wrap_heading(0.3 + k * math.radians(15))) for k in range(31)]
    got = ref_anatomy.classify(CFG, room(), spin, ref.TIMEOUT)
    assert (got["kind"], got["loop_period"]) == ("loop", 24)
    line = [(1.0 + 0.25 * k, 5.0, 0.0) for k in range(20)]
    assert ref_anatomy.classify(CFG, room(), line, ref.TIMEOUT)["kind"] == "no_loop"


def test_continuing_world_carries_on_after_a_goal_and_relocates_after_a_crash():
    cfg = ref.make_config({"goal_radius": 1.0, "max_steps": 1000})
    w = ref_continuing.ContinuingWorld(cfg, {"goals_per_room": 2}, 3)
    first = w.room
    w.room = {**first, "obstacles": [], "goal": [w.world.pose.x + 0.5, w.world.pose.y]}
    w.world = ref.World(cfg, w.room)
    before = w.world.pose
    event, payoff, new_room = w.step(4)  # stay: already within the goal radius
    assert (event, payoff, new_room) == (ref.GOAL, 1.0, False)
    assert w.world.pose == before and w.room["goal"] != first["goal"]
    assert math.dist((before.x, before.y), w.room["goal"]) >= cfg["min_start_goal"]
    # Straight into the nearest wall: a crash pays the crash payoff and moves on to room 1.
    w.world.pose = ref.Pose(9.7, 5.0, 0.0)
    event, payoff, new_room = w.step(1)
    assert (event, new_room, w.room_index) == (ref.CRASH, True, 1)
    assert 0 < payoff <= 0.5
    assert w.room == rooms.stream_room(cfg, 3, "continuing-rooms", 1)
