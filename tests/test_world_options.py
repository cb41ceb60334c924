"""The world's named presets and its new options at the Python edge: one table (the core's), Rust
and Python defaults in sync, "v0.1" frozen, names in errors; every new field refused with a clear
error naming it, by Python and by Rust alike (Hypothesis: both accept exactly the same configs)."""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pydantic import ValidationError

import onlineq
from onlineq import _core
from onlineq.config import WORLD_PRESETS, world_from
from onlineq.reference import world as ref_world

BASELINE = json.loads((Path(__file__).parent / "data" / "world_baseline.json").read_text())


def _subset(now: Any, stored: Any, path: str) -> None:
    if isinstance(stored, dict):
        for k, v in stored.items():
            _subset(now[k], v, f"{path}.{k}")
    else:
        assert now == stored, f"{path} changed"


def test_python_defaults_are_the_cores_paper_world():
    """Python's defaults are read from the core's presets (`WorldConfig::paper()`): every field
    default of the models is the core's (a default written in Python that differs fails)."""
    assert tuple(_core.world_preset_names()) == WORLD_PRESETS
    core = json.loads(_core.default_world_config())
    assert json.loads(onlineq.WorldConfig().to_core_json()) == core
    assert json.loads(_core.world_preset("paper")) == core
    assert onlineq.WorldConfig() == onlineq.WorldConfig.preset("paper") == world_from(None)
    # Sub-config defaults follow the same table.
    assert onlineq.PolygonsConfig().model_dump() == core["obstacles"]
    assert onlineq.CodingConfig().model_dump() == core["coding"]


def test_v0_1_is_frozen_and_the_reference_uses_it():
    v01 = onlineq.WorldConfig.preset("v0.1").model_dump(mode="json")
    _subset(v01, BASELINE["worlds"]["v0.1"]["config"], "v0.1")
    assert (v01["start_clearance"], v01["goal_clearance"]) == (0.0, None)
    assert v01["obstacles"]["overlap"] and v01["obstacles"]["overlap_walls"]
    _subset(
        onlineq.WorldConfig.preset("circle-v0.1").model_dump(mode="json"),
        BASELINE["worlds"]["circle"]["config"],
        "circle-v0.1",
    )
    assert ref_world.make_config() == ref_world.make_config(v01)


@pytest.mark.parametrize("name", WORLD_PRESETS)
def test_every_preset_is_the_same_on_both_sides(name):
    w = onlineq.WorldConfig.preset(name)
    assert json.loads(w.to_core_json()) == json.loads(_core.world_preset(name))
    assert world_from(name) == w
    json.loads(_core.generate_room(w.to_core_json(), 0))


def test_circle_world_is_built_on_the_paper_world():
    p, c = onlineq.WorldConfig.paper(), onlineq.WorldConfig.circle_world()
    assert c.room_size == 2.5 * p.room_size
    assert c.obstacles.kind == "circles"
    same = {k for k in type(p).model_fields if k not in ("room_size", "obstacles")}
    assert {k: getattr(c, k) for k in same} == {k: getattr(p, k) for k in same}


@pytest.mark.parametrize(
    "call",
    [
        lambda: world_from("v9.9"),
        lambda: onlineq.WorldConfig.preset("v9.9"),
        lambda: onlineq.evaluate(onlineq.Agent(), rooms=1, world="v9.9"),
        lambda: onlineq.trajectory(onlineq.Agent(), world="v9.9"),
    ],
)
def test_unknown_names_list_the_known_ones(call):
    listed = ", ".join(repr(n) for n in WORLD_PRESETS)  # every name, in order
    assert "'v0.1', 'v0.2'" in listed
    with pytest.raises(ValueError, match=re.escape(listed)):
        call()


BAD = [
    ({"robot_radius": -0.2}, "robot_radius"),
    ({"robot_radius": 5.0}, "robot_radius"),
    ({"goal_radius": 5.0}, "goal_radius"),
    ({"start_clearance": -0.1}, "start_clearance"),
    ({"start_clearance": 4.8}, "start_clearance"),
    ({"start_clearance": float("inf")}, "start_clearance"),
    ({"goal_clearance": -1.0}, "goal_clearance"),
    ({"goal_clearance": 5.0}, "goal_clearance"),
    ({"min_start_goal": 13.2}, "min_start_goal"),
    ({"robot_radius": 4.99, "goal_radius": 4.99}, "min_start_goal"),
    ({"obstacles": {"kind": "polygons", "overlap": False, "count_max": 1001}}, "count_max"),
    (
        {
            "obstacles": {
                "kind": "circles",
                "overlap_walls": False,
                "radius_min": 5.0,
                "radius_max": 6.0,
            }
        },
        "radius_min",
    ),
    ({"obstacles": {"kind": "polygons", "overlap": "no"}}, "overlap"),
    ({"obstacles": {"kind": "polygons", "radius_max": 2e6}}, "radius_max"),
]


@pytest.mark.parametrize(("fields", "name"), BAD)
def test_bad_new_fields_are_refused_by_python_and_by_rust(fields, name):
    """Python names the field; so does Rust's own validation (a value of the wrong JSON type,
    or one JSON cannot carry, is refused by the parser with its position instead)."""
    # the limits are those of v0.1's room (10 x 10) and robot (radius 0.2)
    v01 = world_from("v0.1").model_dump(mode="json")
    with pytest.raises(ValidationError, match=name):
        onlineq.WorldConfig(**{**v01, **fields})
    raw = {**v01, **fields}
    if "obstacles" in fields:
        raw["obstacles"] = {**v01["obstacles"], **fields["obstacles"]}
        if fields["obstacles"]["kind"] == "circles":
            raw["obstacles"].pop("points")
    wrong_type = any(
        isinstance(v, str)
        for v in fields.get("obstacles", {}).values()
        if v != "circles" and v != "polygons"
    )
    unrepresentable = any(v in (float("inf"), float("-inf")) for v in fields.values())
    match = "invalid world config" if wrong_type or unrepresentable else name
    with pytest.raises(ValueError, match=match):
        _core.World(json.dumps(raw), 0)


def test_point_robot_and_clearances_are_accepted():
    w = onlineq.WorldConfig(robot_radius=0, start_clearance=0.5, goal_clearance=0.0)
    room = json.loads(_core.generate_room(w.to_core_json(), 3))
    assert room["start"]["x"] >= 0.5 and room["goal"][0] >= 0.0
    assert onlineq.WorldConfig(goal_clearance=None).effective_goal_clearance == 0.5


def _world_fields() -> st.SearchStrategy[dict[str, Any]]:
    return st.fixed_dictionaries(
        {
            "room_size": st.floats(2.0, 20.0),
            "robot_radius": st.one_of(st.just(0.0), st.floats(-0.5, 6.0)),
            "goal_radius": st.floats(0.05, 6.0),
            "min_start_goal": st.floats(0.0, 25.0),
            "start_clearance": st.one_of(st.just(0.0), st.floats(-0.5, 6.0)),
            "goal_clearance": st.one_of(st.none(), st.floats(-0.5, 6.0)),
            "obstacles": st.fixed_dictionaries(
                {
                    "kind": st.just("circles"),
                    "count_min": st.integers(0, 3),
                    "count_max": st.integers(3, 1500),
                    "radius_min": st.floats(0.1, 6.0),
                    "radius_max": st.just(12.0),
                    "overlap": st.booleans(),
                    "overlap_walls": st.booleans(),
                }
            ),
            "room_tries": st.just(2),
            "placement_tries": st.just(5),
        }
    )


@settings(max_examples=300, deadline=None)
@given(_world_fields())
def test_python_and_rust_accept_exactly_the_same_worlds(fields):
    try:
        onlineq.WorldConfig(**fields)
        python_ok = True
    except ValidationError:
        python_ok = False
    raw = json.dumps({**onlineq.WorldConfig().model_dump(mode="json"), **fields})
    try:
        _core.generate_room(raw, 0)
        rust_ok = True
    except onlineq.GenerationError:
        rust_ok = True  # valid, but too dense to place a start and a goal
    except ValueError:
        rust_ok = False
    assert python_ok == rust_ok, fields
