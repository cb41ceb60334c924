"""Crash and time-out anatomy: why a frozen robot fails in its test rooms (issue 10).

`anatomy(agent, ...)` tests the agent without learning exactly as `onlineq.evaluate` does (the
same "test-rooms" stream, the same exploration stream, so the same outcomes) and classifies every
trial in Rust during the rollout. `format_anatomy` prints the table.

Every failure has one kind and two flags (definitions and reasons in `docs/world.md`):

- crash, **head_on**: a ray cast from the last sensed pose saw the object the robot then hit;
- crash, **outside_arc**: unseen, and the contact point's bearing lies outside the rays' arc;
- crash, **between_rays**: unseen, the contact point inside the arc (between two rays);
- flags of a crash: **wall** (the object hit is a wall), **early** (within `early_steps` steps);
- time-out, **loop**: the final pose revisits an earlier pose (within `loop_distance`, default half
  a move, and `loop_heading_deg`, default half a turn: the same heading index); **no_loop**.

>>> import onlineq
>>> agent = onlineq.train(onlineq.TrainConfig(trials=5, seed=1)).agent
>>> a = onlineq.anatomy(agent, rooms=20)
>>> a.counts["goal"] + a.counts["crash"] + a.counts["timeout"]
20
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from . import _core
from .agent import Agent
from .agent_ref import as_agent, tested_world
from .config import WorldConfig

__all__ = ["KINDS", "Anatomy", "anatomy", "format_anatomy"]

KINDS: tuple[str, ...] = tuple(_core.anatomy_kinds())
"""Kind names by code: goal, head_on, outside_arc, between_rays, loop, no_loop."""

_LABELS = {
    "head_on": "crash, head-on (a ray saw what it hit)",
    "outside_arc": "crash, unseen, contact outside the rays' arc",
    "between_rays": "crash, unseen, contact between two rays",
    "loop": "time-out in a loop (a pose revisited)",
    "no_loop": "time-out without a loop",
}


@dataclass
class Anatomy:
    """Per-room classes of a frozen robot's trials, with their counts."""

    outcome: np.ndarray
    """Outcome code per room: 1 goal, 2 crash, 3 time-out (uint8)."""
    steps: np.ndarray
    """Steps per room (uint32)."""
    payoff: np.ndarray
    """Final payoff per room (float64)."""
    kind: np.ndarray
    """Kind code per room, an index into `KINDS` (uint8)."""
    wall: np.ndarray
    """Crash into a wall (bool)."""
    early: np.ndarray
    """Crash within the first `early_steps` steps (bool)."""
    bearing: np.ndarray
    """A crash's contact bearing from the last sensed pose, radians relative to its heading, in
    (-pi, pi]; NaN for other outcomes (float64)."""
    seen_by: np.ndarray
    """The first ray (config order) that saw the object hit; -1 for none (int32)."""
    loop_period: np.ndarray
    """Steps back to the revisited pose of a loop; 0 otherwise (uint32)."""
    world: WorldConfig
    temperature: float
    early_steps: int
    loop_distance: float
    """Position tolerance of a revisit (room units)."""
    loop_heading_deg: float
    """Heading tolerance of a revisit (degrees)."""

    @property
    def rooms(self) -> int:
        """Rooms tested."""
        return len(self.outcome)

    @property
    def kinds(self) -> list[str]:
        """The kind name of every room."""
        return [KINDS[k] for k in self.kind]

    @property
    def counts(self) -> dict[str, int]:
        """Rooms per outcome (goal, crash, timeout), per kind, and per crash flag
        (wall, early), plus the walls and early crashes of each crash kind
        (e.g. ``head_on.wall``)."""
        out = {
            "goal": int(np.sum(self.outcome == 1)),
            "crash": int(np.sum(self.outcome == 2)),
            "timeout": int(np.sum(self.outcome == 3)),
            "wall": int(np.sum(self.wall)),
            "early": int(np.sum(self.early)),
        }
        for code, name in enumerate(KINDS):
            if name == "goal":
                continue
            of_kind = self.kind == code
            out[name] = int(np.sum(of_kind))
            if code <= 3:
                out[f"{name}.wall"] = int(np.sum(of_kind & self.wall))
                out[f"{name}.early"] = int(np.sum(of_kind & self.early))
        return out

    def table(self) -> str:
        """The Markdown table of `format_anatomy`."""
        return format_anatomy(self)


def _rooms_argument(rooms: int | Sequence[Mapping[str, object]]) -> tuple[int, str | None]:
    if isinstance(rooms, bool):
        raise ValueError(f"rooms = {rooms!r}: must be an integer >= 1 or a list of rooms")
    if isinstance(rooms, int):
        if rooms < 1:
            raise ValueError(f"rooms = {rooms}: must be an integer >= 1 or a list of rooms")
        return rooms, None
    if isinstance(rooms, Sequence) and not isinstance(rooms, str):
        if not rooms:
            raise ValueError("rooms = []: must hold at least one room")
        return len(rooms), json.dumps(list(rooms))
    raise ValueError(f"rooms = {rooms!r}: must be an integer >= 1 or a list of rooms")


def anatomy(
    agent: Agent | str | os.PathLike[str],
    rooms: int | Sequence[Mapping[str, object]] = 1000,
    max_steps: int | None = None,
    temperature: float = 0.0,
    world: str | WorldConfig | Mapping[str, object] | None = None,
    seed: int = 0,
    early_steps: int = 2,
    loop_distance: float | None = None,
    loop_heading_deg: float | None = None,
) -> Anatomy:
    """Tests `agent` without learning and classifies every trial (see the module docs).

    Args:
        rooms: how many rooms of the "test-rooms" stream of `seed` (as `onlineq.evaluate`), or a
            list of rooms (dicts as `RobotNavEnv.room` gives them), tested in order.
        max_steps: the time-out, replacing the world's.
        temperature: Boltzmann temperature, 0 = greedy.
        agent: an `Agent` or the path of an agent file.
        world: a named world, a dict or a `WorldConfig`; None: the agent's own (the world it
            was trained in, `Agent.world`), else "paper" (as `onlineq.evaluate`).
        early_steps: a crash at step <= this is `early`.
        loop_distance: position tolerance of a revisit; None = half the move distance.
        loop_heading_deg: heading tolerance of a revisit; None = half the turn.
    """
    agent = as_agent(agent)
    count, room_list = _rooms_argument(rooms)
    if not np.isfinite(temperature) or temperature < 0:
        raise ValueError(f"temperature = {temperature}: must be >= 0")
    if isinstance(early_steps, bool) or not isinstance(early_steps, int) or early_steps < 0:
        raise ValueError(f"early_steps = {early_steps!r}: must be an integer >= 0")
    if loop_distance is not None and not (np.isfinite(loop_distance) and loop_distance >= 0):
        raise ValueError(f"loop_distance = {loop_distance}: must be finite and >= 0 (or None)")
    if loop_heading_deg is not None and not (
        np.isfinite(loop_heading_deg) and 0 <= loop_heading_deg <= 180
    ):
        raise ValueError(f"loop_heading_deg = {loop_heading_deg}: must be in [0, 180] (or None)")
    w, _ = tested_world(agent, world, max_steps)
    acfg = {
        "early_steps": early_steps,
        "loop_distance": loop_distance,
        "loop_heading_deg": loop_heading_deg,
    }
    out = _core.anatomy(
        agent._core,
        w.to_core_json(),
        count,
        room_list,
        int(seed),
        float(temperature),
        json.dumps(acfg),
    )
    return Anatomy(
        outcome=out["outcome"],
        steps=out["steps"],
        payoff=out["payoff"],
        kind=out["kind"],
        wall=out["wall"],
        early=out["early"],
        bearing=out["bearing"],
        seen_by=out["seen_by"],
        loop_period=out["loop_period"],
        world=w,
        temperature=float(temperature),
        early_steps=early_steps,
        loop_distance=w.move_distance / 2 if loop_distance is None else float(loop_distance),
        loop_heading_deg=w.turn_deg / 2 if loop_heading_deg is None else float(loop_heading_deg),
    )


def _share(n: int, total: int) -> str:
    return f"{100 * n / total:.1f}%" if total else "-"


def format_anatomy(a: Anatomy) -> str:
    """A Markdown table of the failures: one row per kind with its count, its share of the
    rooms, and (crashes) how many were into a wall and within the first `early_steps` steps;
    loops also list their most common periods."""
    c = a.counts
    lines = [
        f"Failure anatomy of {a.rooms} rooms ({a.world.max_steps} steps, T = "
        f"{a.temperature:g}): {c['goal']} goal, {c['crash']} crash, {c['timeout']} time-out.",
        "",
        f"| failure | rooms | share | into a wall | within {a.early_steps} steps |",
        "|---|---:|---:|---:|---:|",
    ]
    for name, label in _LABELS.items():
        if name in ("loop", "no_loop"):
            wall = early = "-"
        else:
            wall, early = str(c[f"{name}.wall"]), str(c[f"{name}.early"])
        if name == "loop" and c["loop"]:
            periods, counts = np.unique(
                a.loop_period[a.kind == KINDS.index("loop")], return_counts=True
            )
            top = sorted(zip(counts, periods, strict=True), key=lambda t: (-t[0], t[1]))[:3]
            label += " - periods " + ", ".join(f"{p} ({n}x)" for n, p in top)
        lines.append(f"| {label} | {c[name]} | {_share(c[name], a.rooms)} | {wall} | {early} |")
    lines.append(
        f"| all crashes | {c['crash']} | {_share(c['crash'], a.rooms)} | {c['wall']} | "
        f"{c['early']} |"
    )
    return "\n".join(lines)
