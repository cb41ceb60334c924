"""Rust world vs the NumPy reference: same rooms from the same named streams (every generation
option), and the same sensor readings, coding and step outcomes on the same rooms and action
sequences (hundreds of random ones), for the paper, the circle world, a point robot and odd
worlds."""

from __future__ import annotations

import json

import numpy as np
import pytest

import onlineq
from onlineq import _core
from onlineq.reference import rooms as ref_rooms
from onlineq.reference import world as ref


def ref_config(w: onlineq.WorldConfig) -> dict:
    """The reference config of `w`: every field, explicitly."""
    d = w.model_dump(mode="json")
    assert set(d) == set(ref.DEFAULT_CONFIG), "the reference knows every world field"
    return ref.make_config(d)


def assert_same_room(a: dict, b: dict, what: str) -> None:
    """Same structure and draws; floats equal up to a few ulps (libm's hypot vs Python's in the
    bounding radius)."""
    assert a.keys() == b.keys() and len(a["obstacles"]) == len(b["obstacles"]), what
    for oa, ob in zip(a["obstacles"], b["obstacles"], strict=True):
        assert oa.keys() == ob.keys() and oa["kind"] == ob["kind"], what
        for key in oa:
            if key != "kind":
                np.testing.assert_allclose(oa[key], ob[key], rtol=1e-14, atol=0, err_msg=what)
    for key in ("goal",):
        np.testing.assert_allclose(a[key], b[key], rtol=1e-15, atol=0, err_msg=what)
    assert a["start"] == pytest.approx(b["start"], rel=1e-15), what


GENERATION_WORLDS = {
    "paper": onlineq.WorldConfig(),
    "circle": onlineq.WorldConfig.circle_world(),
    "point-clear": onlineq.WorldConfig(
        robot_radius=0.0, start_clearance=0.4, goal_clearance=0.0, min_start_goal=4.0
    ),
    "apart": onlineq.WorldConfig(
        obstacles={"kind": "polygons", "count_min": 4, "count_max": 9, "overlap": False},
        goal_clearance=1.0,
    ),
    "inside": onlineq.WorldConfig(
        room_size=8.0,
        obstacles={"kind": "polygons", "points": 4, "overlap_walls": False, "radius_max": 2.5},
    ),
    "circles-apart-inside": onlineq.WorldConfig(
        obstacles={
            "kind": "circles",
            "count_min": 6,
            "count_max": 12,
            "overlap": False,
            "overlap_walls": False,
        },
        start_clearance=0.2,
    ),
}


@pytest.mark.parametrize("name", list(GENERATION_WORLDS))
@pytest.mark.parametrize("stream", ["rooms", "test-rooms", "continuing-rooms"])
def test_generated_rooms_match_the_reference_generator(name, stream):
    """The documented draw order, the named streams and every placement and overlap rule,
    re-implemented in NumPy-free Python, give the same rooms as the core."""
    world = GENERATION_WORLDS[name]
    rcfg = ref_config(world)
    for k in range(40):
        core = json.loads(_core.generate_room(world.to_core_json(), 11, k, stream))
        oracle = ref_rooms.stream_room(rcfg, 11, stream, k)
        assert_same_room(core, oracle, f"{name} {stream} room {k}")


@pytest.mark.parametrize(
    "world",
    [
        onlineq.WorldConfig(),
        onlineq.WorldConfig.circle_world(),
        onlineq.WorldConfig(
            robot_radius=0.35,
            move_distance=0.6,
            turn_deg=40,
            max_steps=60,
            ray_angles_deg=[-90, -10, 0, 45],
            max_range=4.0,
        ),
        onlineq.WorldConfig(robot_radius=0.0),
        onlineq.WorldConfig(
            robot_radius=0.0,
            move_distance=0.5,
            obstacles={"kind": "polygons", "count_min": 5, "count_max": 7, "radius_min": 0.05},
        ),
        onlineq.WorldConfig(
            coding={
                "range_centres": [0.25, 1.5, 3.0, 6.0],
                "range_scale_ratio": 0.6,
                "distance_centres": [1.0, 3.0],
                "distance_scale_ratio": 0.1,
                "angle_centres_deg": [-90.0, 0.0, 45.0],
                "angle_scale_deg": 33.0,
            },
            start_clearance=0.3,
            obstacles={"kind": "circles", "overlap": False, "overlap_walls": False},
        ),
    ],
    ids=["paper", "circle", "odd", "point", "point-slivers", "coding-and-options"],
)
def test_sensors_coding_and_steps_match_reference(world):
    cfg_json = world.to_core_json()
    rcfg = ref_config(world)
    rng = np.random.default_rng(123)
    rooms, steps_checked, outcomes = 120, 0, set()
    for k in range(rooms):
        room = json.loads(_core.generate_room(cfg_json, 7, k))
        core = _core.World(cfg_json, 0)
        core.set_room(json.dumps(room))
        oracle = ref.World(rcfg, room)
        for _ in range(world.max_steps):
            np.testing.assert_allclose(
                core.sense(), ref.sense(rcfg, room, oracle.pose), rtol=0, atol=1e-9
            )
            np.testing.assert_allclose(core.observe(), oracle.observe(), rtol=0, atol=1e-9)
            a = int(rng.choice(6, p=[0.3, 0.3, 0.3, 0.04, 0.02, 0.04]))
            out_c, pay_c = core.step(a)
            out_r, pay_r = oracle.step(a)
            steps_checked += 1
            assert out_c == out_r, (k, a)
            assert pay_c == pytest.approx(pay_r, abs=1e-12)
            np.testing.assert_allclose(core.pose, tuple(oracle.pose), rtol=0, atol=1e-9)
            if out_c != 0:
                outcomes.add(out_c)
                break
    assert steps_checked > 5 * rooms
    assert 2 in outcomes  # crashes were exercised


def test_reference_and_rust_agree_on_hand_placed_thin_obstacle():
    """A sliver thinner than one move: the swept test must crash in both implementations."""
    room = {
        "size": 10.0,
        "goal": [9.0, 5.0],
        "start": {"x": 5.0, "y": 5.0, "heading": 0.0},
        "obstacles": [
            {
                "kind": "polygon",
                "vertices": [[5.3, 4.0], [5.32, 4.0], [5.32, 6.0], [5.3, 6.0]],
                "centre": [5.31, 5.0],
                "bound_radius": 1.0001,
            },
        ],
    }
    w = onlineq.WorldConfig(move_distance=1.0, robot_radius=0.05, room_size=10.0)  # the room's
    core = _core.World(w.to_core_json(), 0)
    core.set_room(json.dumps(room))
    oracle = ref.World(ref_config(w), room)
    assert core.step(1)[0] == 2 and oracle.step(1)[0] == 2
    np.testing.assert_allclose(core.pose, tuple(oracle.pose), atol=1e-12)
    assert core.pose[0] == pytest.approx(5.3 - 0.05)


def test_bad_room_is_rejected_and_world_unchanged():
    core = _core.World(onlineq.WorldConfig().to_core_json(), 0)
    before = core.room_json()
    room = json.loads(before)
    room["start"]["x"] = -3.0
    with pytest.raises(ValueError, match="start"):
        core.set_room(json.dumps(room))
    assert core.room_json() == before
