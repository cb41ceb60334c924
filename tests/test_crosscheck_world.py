"""Rust world vs the NumPy reference: same sensor readings, coding and step outcomes on the same
rooms and action sequences (hundreds of random ones), for the paper and the circle world."""

from __future__ import annotations

import json

import numpy as np
import pytest

import onlineq
from onlineq import _core
from onlineq.reference import world as ref

REF_KEYS = set(ref.DEFAULT_CONFIG)


def ref_config(w: onlineq.WorldConfig) -> dict:
    d = w.model_dump(mode="json")
    return ref.make_config({k: v for k, v in d.items() if k in REF_KEYS})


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
    ],
    ids=["paper", "circle", "odd"],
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
    w = onlineq.WorldConfig(move_distance=1.0, robot_radius=0.05)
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
