"""The room record: a room as the core writes it (JSON), typed.

A room (§5.1) is a square of side `size` with convex obstacles, the robot's start pose and the
goal. `RobotNavEnv.room`, `Trajectory.room` and `onlineq._core.generate_room` (parsed) are this
record; `RobotNavEnv.reset(options={"room": room})` takes one back.
"""

from __future__ import annotations

from typing import Literal, TypedDict

__all__ = ["Circle", "Polygon", "Room", "StartPose"]


class Polygon(TypedDict):
    """A convex polygon obstacle: its vertices (x, y) and a circle around them."""

    kind: Literal["polygon"]
    vertices: list[list[float]]
    centre: list[float]
    bound_radius: float


class Circle(TypedDict):
    """A circular obstacle (the circle world of Fig. 7)."""

    kind: Literal["circle"]
    centre: list[float]
    radius: float


class StartPose(TypedDict):
    """The robot's start: position and heading (radians)."""

    x: float
    y: float
    heading: float


class Room(TypedDict):
    """One room: side `size`, `obstacles`, the `start` pose and the `goal` position (x, y)."""

    size: float
    obstacles: list[Polygon | Circle]
    start: StartPose
    goal: list[float]
