"""The continuing world of §7, written plainly (the NumPy oracle of its event logic).

One endless stream of steps: at the goal the robot is paid the goal payoff and a new goal is
placed in the same room (after `goals_per_room` goals it moves on to the next room); at a crash it
is paid the crash payoff and relocated; after `max_steps` steps without a goal or a crash (a
time-out) it is relocated, paid 0 unless `timeout_payoff`. Relocation: the next room's start
("new_room") or a new free pose in the same room ("same_room"); when no new goal or pose can be
placed, the next room. Room k is room k of the stream "continuing-rooms"; the placements in room
k come from the generator of item k of the stream "continuing-placements".

References
----------
Rummery & Niranjan (1994), §7 ("continuously operating systems where no end of trial conditions
occur"), §5.2 (payoffs).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from .rooms import Rng, derive_index, derive_seed, place_goal, place_start, stream_room
from .world import CRASH, GOAL, TIMEOUT, Config, World

#: The rules, as `onlineq.ContinuingConfig` defaults them.
DEFAULT_RULES: dict[str, Any] = {
    "goals_per_room": 5,
    "relocation": "new_room",
    "timeout_payoff": False,
}


class ContinuingWorld:
    """The continuing world of `seed`; `step(action)` returns (event, payoff, new_room)."""

    def __init__(self, cfg: Config, rules: Mapping[str, Any] | None, seed: int) -> None:
        self.cfg = cfg
        self.rules = {**DEFAULT_RULES, **(rules or {})}
        self.seed = seed
        self.placement_seed = derive_seed(seed, "continuing-placements")
        self._enter(0)

    def _enter(self, index: int) -> None:
        self.room = stream_room(self.cfg, self.seed, "continuing-rooms", index)
        self.world = World(self.cfg, self.room)
        self.placements = Rng(derive_index(self.placement_seed, index))
        self.room_index = index
        self.goals_in_room = 0

    def _restart(self, start: Mapping[str, float], goal: list[float]) -> None:
        """A new trial in the same room from `start` towards `goal`."""
        self.room = {**self.room, "start": dict(start), "goal": goal}
        self.world = World(self.cfg, self.room)

    def _relocate(self) -> None:
        if self.rules["relocation"] == "same_room":
            pose = place_start(self.cfg, self.room, self.placements)
            if pose is not None:
                self._restart(pose, self.room["goal"])
                return
        self._enter(self.room_index + 1)

    def step(self, action: int) -> tuple[int, float, bool]:
        event, payoff = self.world.step(action)
        before = self.room_index
        if event == GOAL:
            self.goals_in_room += 1
            if self.goals_in_room >= self.rules["goals_per_room"]:
                self._enter(self.room_index + 1)
            else:
                p = self.world.pose
                goal = place_goal(self.cfg, self.room, (p.x, p.y), self.placements)
                if goal is None:
                    self._enter(self.room_index + 1)
                else:
                    self._restart({"x": p.x, "y": p.y, "heading": p.heading}, goal)
        elif event == CRASH:
            self._relocate()
        elif event == TIMEOUT:
            self._relocate()
            if not self.rules["timeout_payoff"]:
                payoff = 0.0
        return event, payoff, self.room_index != before
