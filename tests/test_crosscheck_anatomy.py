"""`onlineq.anatomy` against the NumPy reference classifier: the same classes on the trajectories
of a trained robot in its test rooms, and on hand-built rooms where the class is known (a wall
dead ahead, an obstacle just outside the arc, a sliver between two rays, a loop by construction
with hand-set weights). Plus the table and bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest

import onlineq
from onlineq.anatomy import KINDS
from onlineq.reference import anatomy as ref
from onlineq.reference import world as ref_world


def _v01(**changes: object) -> onlineq.WorldConfig:
    """Version 0.1's world with `changes`: the hand-built rooms below are 10 x 10 rooms for its
    0.2 disc."""
    return onlineq.WorldConfig(**{**onlineq.WorldConfig.preset("v0.1").model_dump(), **changes})


def _ref_config(w: onlineq.WorldConfig) -> dict:
    return ref_world.make_config(w.model_dump(mode="json"))


@pytest.fixture(scope="module")
def trained() -> onlineq.Agent:
    """A half-trained robot: it reaches some goals, crashes in several ways and loops."""
    return onlineq.train(onlineq.TrainConfig(trials=300, seed=1)).agent


WORLDS = {
    "paper": onlineq.WorldConfig(),
    "point": onlineq.WorldConfig(robot_radius=0.0, turn_deg=22.5),
    "sparse-rays-small-circles": onlineq.WorldConfig(
        robot_radius=0.3,
        ray_angles_deg=[-80.0, -40.0, 0.0, 40.0, 80.0],
        obstacles={
            "kind": "circles",
            "count_min": 10,
            "count_max": 20,
            "radius_min": 0.1,
            "radius_max": 0.4,
        },
    ),
    "fat-narrow": onlineq.WorldConfig(
        robot_radius=0.35, ray_angles_deg=[-10.0, -5.0, 0.0, 5.0, 10.0]
    ),
}


@pytest.mark.parametrize("name", list(WORLDS))
def test_classes_match_the_reference_on_test_room_trajectories(trained, name):
    world = WORLDS[name]
    a = onlineq.anatomy(trained, rooms=120, world=world, seed=5)
    rcfg = _ref_config(world)
    kinds = set()
    for k in range(a.rooms):
        tr = onlineq.trajectory(trained, world=world, seed=5, index=k, max_steps=world.max_steps)
        assert tr.outcome == a.outcome[k], k
        got = ref.classify(rcfg, tr.room, tr.poses, int(tr.outcome))
        assert KINDS[a.kind[k]] == got["kind"], (k, got)
        assert (bool(a.wall[k]), bool(a.early[k])) == (got["wall"], got["early"]), k
        assert a.seen_by[k] == got["seen_by"] and a.loop_period[k] == got["loop_period"], k
        if got["kind"] in ("head_on", "outside_arc", "between_rays"):
            assert a.bearing[k] == pytest.approx(got["bearing"], abs=1e-9), k
        else:
            assert math.isnan(a.bearing[k])
        kinds.add(got["kind"])
    assert len(kinds) >= 3, f"only {kinds}: the check must see several classes"
    assert "head_on" in kinds and ("loop" in kinds or "no_loop" in kinds)
    if name == "sparse-rays-small-circles":
        assert "between_rays" in kinds
    if name == "fat-narrow":
        assert "outside_arc" in kinds


def _forced(action: int) -> onlineq.Agent:
    """An agent whose greedy action is always `action`: all weights 0, its output bias 5."""
    agent = onlineq.Agent(seed=0)
    w = {k: np.zeros_like(v) for k, v in agent.weights.items()}
    w["b_out"][action] = 5.0
    agent.set_weights(w)
    return agent


def _room(obstacles: list[dict], x: float, y: float, heading: float = 0.0) -> dict:
    return {
        "size": 10.0,
        "obstacles": obstacles,
        "start": {"x": x, "y": y, "heading": heading},
        "goal": [1.0, 9.0],
    }


def _circle(x: float, y: float, r: float) -> dict:
    return {"kind": "circle", "centre": [x, y], "radius": r}


B = math.radians(7.5)
HAND_BUILT = [
    # (room, forced action, kind, wall, early, loop period)
    (_room([], 9.5, 5.0), 1, "head_on", True, True, 0),  # a wall dead ahead
    (_room([_circle(5.2, 5.22, 0.05)], 4.5, 5.0), 1, "outside_arc", False, False, 0),
    (_room([_circle(5.2, 4.78, 0.05)], 5.0, 5.0), 1, "outside_arc", False, True, 0),
    (
        _room([_circle(5 + 0.35 * math.cos(B), 5 + 0.35 * math.sin(B), 0.02)], 5.0, 5.0),
        1,
        "between_rays",
        False,
        True,
        0,
    ),
    (_room([_circle(5.35, 5.0, 0.02)], 5.0, 5.0), 1, "head_on", False, True, 0),
    (_room([], 5.0, 5.0, 0.3), 3, "loop", False, False, 24),  # spinning in place
    (_room([], 5.0, 5.0, 0.3), 4, "loop", False, False, 1),  # standing still
    (_room([], 5.0, 5.0, 0.3), 0, "loop", False, False, 24),  # driving a 24-gon
]


@pytest.mark.parametrize(("room", "action", "kind", "wall", "early", "period"), HAND_BUILT)
def test_hand_built_rooms_get_their_known_class(room, action, kind, wall, early, period):
    world = _v01(max_steps=60)
    a = onlineq.anatomy(_forced(action), rooms=[room], world=world)
    assert a.kinds == [kind]
    assert (bool(a.wall[0]), bool(a.early[0]), int(a.loop_period[0])) == (wall, early, period)
    # The reference agrees, on the poses the reference world itself produces.
    rcfg = _ref_config(world)
    w = ref_world.World(rcfg, room)
    poses = [w.pose]
    while True:
        outcome, _ = w.step(action)
        poses.append(w.pose)
        if outcome:
            break
    got = ref.classify(rcfg, room, poses, outcome)
    assert (got["kind"], got["wall"], got["early"], got["loop_period"]) == (
        kind,
        wall,
        early,
        period,
    )


def test_counts_and_table_add_up(trained):
    a = onlineq.anatomy(trained, rooms=150, seed=1)
    c = a.counts
    assert c["goal"] + c["crash"] + c["timeout"] == 150
    assert c["head_on"] + c["outside_arc"] + c["between_rays"] == c["crash"]
    assert c["loop"] + c["no_loop"] == c["timeout"]
    assert c["wall"] == sum(c[f"{k}.wall"] for k in ("head_on", "outside_arc", "between_rays"))
    ev = onlineq.evaluate(trained, rooms=150, seed=1)
    np.testing.assert_array_equal(a.outcome, ev.outcome)
    np.testing.assert_array_equal(a.steps, ev.steps)
    table = onlineq.format_anatomy(a)
    rows = [line.split("|") for line in table.splitlines() if line.startswith("| ")][1:]
    counted = {r[1].strip(): int(r[2]) for r in rows}
    assert sum(v for k, v in counted.items() if k != "all crashes") == c["crash"] + c["timeout"]
    assert counted["all crashes"] == c["crash"]
    assert f"{c['goal']} goal" in table.splitlines()[0]


def test_tolerances_change_what_counts_as_a_loop():
    room = _room([], 5.0, 5.0, 0.3)
    spin = _forced(3)
    world = _v01(max_steps=60)
    assert onlineq.anatomy(spin, rooms=[room], world=world).loop_period[0] == 24
    # A heading tolerance of a full turn makes the previous pose a revisit.
    a = onlineq.anatomy(spin, rooms=[room], world=world, loop_heading_deg=20.0)
    assert a.loop_period[0] == 1
    # Driving ahead until the time-out: no revisit, unless the distance tolerance spans a move.
    ahead = _v01(max_steps=10)
    start = _room([], 1.0, 5.0)
    assert onlineq.anatomy(_forced(1), rooms=[start], world=ahead).kinds == ["no_loop"]
    a = onlineq.anatomy(_forced(1), rooms=[start], world=ahead, loop_distance=0.3)
    assert a.kinds == ["loop"] and a.loop_period[0] == 1


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"rooms": 0}, "rooms"),
        ({"rooms": []}, "rooms"),
        ({"rooms": True}, "rooms"),
        ({"rooms": [_room([], 20.0, 5.0)]}, r"rooms\[0\]"),
        ({"temperature": -1.0}, "temperature"),
        ({"early_steps": -1}, "early_steps"),
        ({"loop_distance": float("nan")}, "loop_distance"),
        ({"loop_heading_deg": 200.0}, "loop_heading_deg"),
        ({"world": "papr"}, "'paper', 'v0.1'"),
    ],
)
def test_bad_input_names_the_argument(kwargs, match):
    with pytest.raises(ValueError, match=match):
        onlineq.anatomy(_forced(1), **kwargs)
