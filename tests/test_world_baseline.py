"""Bit-for-bit baseline of the world: the rooms and rollouts of version 0.1, frozen.

`tests/data/world_baseline.json` was written by this file (``python tests/test_world_baseline.py
--write``) *before* the world's open choices became options (issue 10). It holds, for three worlds
with every field written out (the paper world of v0.1, its circle world and an odd world), digests
of the first rooms of two streams and of rollouts with fixed action sequences (every reading, coded
input, pose, outcome and payoff, as exact float bits). The test regenerates them with today's code,
the worlds pinned to the stored values on top of the frozen ``"v0.1"`` preset: any change to the
rooms or trajectories of an old world fails here, naming the world, the stream and the room.
"""

from __future__ import annotations

import hashlib
import json
import sys
from pathlib import Path
from typing import Any

import pytest

from onlineq import _core

DATA = Path(__file__).parent / "data" / "world_baseline.json"
ROOMS = 300
ROLLOUTS = 100
SEED = 2024


def _digest(value: Any) -> str:
    """sha256 (first 16 hex digits) of a value, floats as their exact hex bits."""

    def canon(v: Any) -> Any:
        if isinstance(v, float):
            return v.hex()
        if isinstance(v, dict):
            return {k: canon(v[k]) for k in sorted(v)}
        if isinstance(v, (list, tuple)):
            return [canon(x) for x in v]
        return v

    text = json.dumps(canon(value), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _action(room: int, step: int) -> int:
    """A fixed action sequence, the same forever: mostly forward moves, some turns and stays."""
    h = hashlib.sha256(f"{room}:{step}".encode()).digest()[0]
    return 1 if h < 110 else h % 6


def room_digests(world_json: str, stream: str) -> list[str]:
    return [
        _digest(json.loads(_core.generate_room(world_json, SEED, k, stream))) for k in range(ROOMS)
    ]


def rollout_digests(world_json: str) -> list[str]:
    out = []
    core = _core.World(world_json, SEED, "rooms")
    for k in range(ROLLOUTS):
        if k > 0:
            core.reset()
        record: list[Any] = [core.sense().tolist(), core.observe().tolist(), list(core.pose)]
        step = 0
        while True:
            outcome, payoff = core.step(_action(k, step))
            step += 1
            record.append(
                [outcome, payoff, list(core.pose), core.sense().tolist(), core.observe().tolist()]
            )
            if outcome != 0:
                break
        out.append(_digest(record))
    return out


def compute(world: dict[str, Any]) -> dict[str, list[str]]:
    world_json = json.dumps(world)
    return {
        "rooms": room_digests(world_json, "rooms"),
        "test-rooms": room_digests(world_json, "test-rooms"),
        "rollouts": rollout_digests(world_json),
    }


def _write() -> None:  # pragma: no cover - run once, by hand
    import onlineq

    worlds = {
        "v0.1": onlineq.WorldConfig().model_dump(mode="json"),
        "circle": onlineq.WorldConfig.circle_world().model_dump(mode="json"),
        "odd": onlineq.WorldConfig(
            room_size=7.0,
            robot_radius=0.35,
            goal_radius=0.3,
            min_start_goal=1.0,
            move_distance=0.6,
            turn_deg=40,
            max_steps=60,
            ray_angles_deg=[-90, -10, 0, 45],
            max_range=4.0,
            obstacles={"kind": "polygons", "count_min": 1, "count_max": 7, "points": 4},
            coding={"range_centres": [0.3, 3.0], "angle_centres_deg": [-45, 0, 45]},
        ).model_dump(mode="json"),
    }
    data = {
        "about": "written by tests/test_world_baseline.py --write before issue 10's world options",
        "seed": SEED,
        "worlds": {name: {"config": cfg, **compute(cfg)} for name, cfg in worlds.items()},
    }
    DATA.write_text(json.dumps(data, indent=1) + "\n")


def _baseline() -> dict[str, Any]:
    data: dict[str, Any] = json.loads(DATA.read_text())
    return data


@pytest.mark.parametrize("name", ["v0.1", "circle", "odd"])
def test_rooms_and_rollouts_are_those_of_v0_1(name):
    stored = _baseline()["worlds"][name]
    got = compute(stored["config"])
    for key in ("rooms", "test-rooms", "rollouts"):
        bad = [i for i, (a, b) in enumerate(zip(got[key], stored[key], strict=True)) if a != b]
        assert not bad, f"world {name!r}, {key}: items {bad[:10]} differ from version 0.1"


if __name__ == "__main__":  # pragma: no cover
    if sys.argv[1:] == ["--write"]:
        _write()
