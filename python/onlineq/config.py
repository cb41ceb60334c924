"""Typed, validated configuration: one model per concept, checked once at the edge.

`WorldConfig` mirrors `onlineq_core::world::WorldConfig`, `TrainConfig` mirrors
`onlineq_core::train::TrainConfig` (agent fields flattened in). Both forbid unknown keys, so a typo
is an error, never silently ignored. Every default is the paper's value where the paper gives one
(§5.2), and otherwise the default named in the issue; see `docs/world.md` and `docs/algorithms.md`.

The Rust side validates again (defence in depth); the JSON produced by `to_core_json()` is what
crosses the boundary, once per training run.
"""

from __future__ import annotations

import json
import math
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

__all__ = [
    "CirclesConfig",
    "CodingConfig",
    "PolygonsConfig",
    "TrainConfig",
    "WorldConfig",
]

_STRICT = ConfigDict(
    extra="forbid", frozen=True, validate_default=True, allow_inf_nan=False, strict=True
)
"""Unknown keys, NaN/inf and values of the wrong type (``"2"`` or ``True`` for a number, ``"yes"``
for a flag) are errors: a config is never silently coerced (ints are accepted for floats)."""

MAX_OBSTACLES = 100_000
"""Most obstacles per room (as `onlineq_core::world::config::MAX_OBSTACLES`)."""
MAX_POLYGON_POINTS = 1_000
"""Most points per polygon obstacle (as `onlineq_core::world::config::MAX_POLYGON_POINTS`)."""
MAX_ROOM_SIZE = 1e6
"""Largest room side (as the core's `MAX_ROOM_SIZE`): beyond it the geometry overflows."""
MIN_POLYGON_RADIUS = 1e-9
"""Smallest polygon radius relative to the room (as the core's `MIN_POLYGON_RADIUS`)."""
MAX_PARAMS = 1 << 27
"""Most network parameters (as `onlineq_core::learn::config::MAX_PARAMS`)."""

PosFloat = Annotated[float, Field(gt=0)]


class PolygonsConfig(BaseModel):
    """Random convex obstacles: hulls of `points` points uniform in a disc of radius U[min, max]."""

    model_config = _STRICT
    kind: Literal["polygons"] = "polygons"
    count_min: int = Field(3, ge=0, le=MAX_OBSTACLES, description="fewest obstacles per room")
    count_max: int = Field(5, ge=0, le=MAX_OBSTACLES, description="most obstacles per room")
    points: int = Field(
        6, ge=3, le=MAX_POLYGON_POINTS, description="points whose convex hull is one obstacle"
    )
    radius_min: PosFloat = Field(0.5, description="smallest radius of the disc the points lie in")
    radius_max: PosFloat = Field(1.5, description="largest radius of the disc the points lie in")

    @model_validator(mode="after")
    def _ordered(self) -> PolygonsConfig:
        _check_ordered("obstacles.count", self.count_min, self.count_max)
        _check_ordered("obstacles.radius", self.radius_min, self.radius_max)
        return self


class CirclesConfig(BaseModel):
    """Circular obstacles (the circle world of Fig. 7, right)."""

    model_config = _STRICT
    kind: Literal["circles"] = "circles"
    count_min: int = Field(10, ge=0, le=MAX_OBSTACLES, description="fewest circles per room")
    count_max: int = Field(20, ge=0, le=MAX_OBSTACLES, description="most circles per room")
    radius_min: PosFloat = Field(0.5, description="smallest circle radius")
    radius_max: PosFloat = Field(1.5, description="largest circle radius")

    @model_validator(mode="after")
    def _ordered(self) -> CirclesConfig:
        _check_ordered("obstacles.count", self.count_min, self.count_max)
        _check_ordered("obstacles.radius", self.radius_min, self.radius_max)
        return self


def _check_ordered(name: str, lo: float, hi: float) -> None:
    if lo > hi:
        raise ValueError(f"{name}_min = {lo} must be <= {name}_max = {hi}")


class CodingConfig(BaseModel):
    """Coarse coding of the 7 sensor values into 26 inputs in [0, 1] (§5.2).

    Ranges and goal distance: sigma((c - v) / (c * ratio)); goal angle: sigma((theta - c) / s).
    """

    model_config = _STRICT
    range_centres: list[PosFloat] = Field([0.5, 1.0, 2.0], min_length=1)
    range_scale_ratio: PosFloat = 0.25
    distance_centres: list[PosFloat] = Field([0.5, 1.0, 2.0, 4.0, 8.0], min_length=1)
    distance_scale_ratio: PosFloat = 0.25
    angle_centres_deg: list[float] = Field([-120.0, -60.0, -20.0, 20.0, 60.0, 120.0], min_length=1)
    angle_scale_deg: PosFloat = 10.0


class WorldConfig(BaseModel):
    """The robot world of §5.1-5.2. Defaults: the paper's room (see docs/world.md)."""

    model_config = _STRICT
    room_size: PosFloat = Field(
        10.0, le=MAX_ROOM_SIZE, description="side L of the square walled room"
    )
    robot_radius: PosFloat = Field(0.2, description="radius of the robot's disc")
    goal_radius: PosFloat = Field(0.5, description="the goal is reached within this distance")
    min_start_goal: float = Field(2.0, ge=0, description="least distance from start to goal")
    turn_deg: float = Field(15.0, ge=0, le=180, description="turn of the left/right actions")
    move_distance: PosFloat = Field(0.25, description="forward move d of the moving actions")
    max_steps: int = Field(200, ge=1, le=1_000_000, description="timeout: steps per trial")
    ray_angles_deg: list[float] = Field([-30.0, -15.0, 0.0, 15.0, 30.0], min_length=1)
    max_range: PosFloat | None = Field(None, description="range finder cap; None = diagonal")
    obstacles: PolygonsConfig | CirclesConfig = Field(
        default_factory=PolygonsConfig, discriminator="kind"
    )
    coding: CodingConfig = Field(default_factory=CodingConfig)
    goal_payoff: float = 1.0
    crash_scale: float = Field(0.5, ge=0)
    crash_decay: float = Field(2.0, ge=0)
    timeout_bonus: float = 0.3
    placement_tries: int = Field(1000, ge=1, le=10_000_000)
    room_tries: int = Field(100, ge=1, le=1_000_000)

    @model_validator(mode="after")
    def _fits(self) -> WorldConfig:
        for name in ("robot_radius", "goal_radius"):
            r = getattr(self, name)
            if 2 * r >= self.room_size:
                raise ValueError(
                    f"{name} = {r} must be < room_size/2 = {self.room_size / 2} "
                    "(the disc must fit in the room)"
                )
        diag = self.room_size * math.sqrt(2)
        if self.min_start_goal >= diag:
            raise ValueError(f"min_start_goal = {self.min_start_goal} must be < {diag:.3f}")
        least = MIN_POLYGON_RADIUS * self.room_size
        if isinstance(self.obstacles, PolygonsConfig) and self.obstacles.radius_min < least:
            raise ValueError(
                f"obstacles.radius_min = {self.obstacles.radius_min} must be >= "
                f"{MIN_POLYGON_RADIUS:g} * room_size = {least:g} (smaller polygons collapse to "
                "zero area)"
            )
        if not math.isfinite(self.crash_scale + abs(self.timeout_bonus)):
            raise ValueError(
                f"timeout_bonus = {self.timeout_bonus}: crash_scale + |timeout_bonus| must be "
                "finite (the timeout payoff would overflow)"
            )
        return self

    @classmethod
    def paper(cls) -> WorldConfig:
        """The paper's training room (the default)."""
        return cls()

    @classmethod
    def circle_world(cls) -> WorldConfig:
        """The novel world of Fig. 7 (right): 2.5 times larger, circular obstacles."""
        return cls(room_size=25.0, obstacles=CirclesConfig())

    @property
    def n_inputs(self) -> int:
        """Number of coded inputs (26 by default)."""
        c = self.coding
        return (
            len(self.ray_angles_deg) * len(c.range_centres)
            + len(c.distance_centres)
            + len(c.angle_centres_deg)
        )

    @property
    def n_raw(self) -> int:
        """Number of raw sensor values (5 ranges + goal distance + goal angle)."""
        return len(self.ray_angles_deg) + 2

    def to_core_json(self) -> str:
        """The JSON the Rust core parses."""
        return json.dumps(self.model_dump(mode="json"))


def world_from(
    world: str | WorldConfig | dict[str, Any] | None, max_steps: int | None = None
) -> WorldConfig:
    """A WorldConfig from a name (`"paper"`, `"circle"`), a dict, or a config; `max_steps`, if
    given, replaces its timeout (validated like every field)."""
    w = _world_base(world)
    if max_steps is None:
        return w
    return WorldConfig.model_validate({**w.model_dump(), "max_steps": max_steps})


def _world_base(world: str | WorldConfig | dict[str, Any] | None) -> WorldConfig:
    if world is None or world == "paper":
        return WorldConfig()
    if world == "circle":
        return WorldConfig.circle_world()
    if isinstance(world, WorldConfig):
        return world
    if isinstance(world, dict):
        return WorldConfig.model_validate(world)
    raise ValueError(f"world = {world!r}: expected 'paper', 'circle', a dict or a WorldConfig")


Rule = Literal["standard", "mcql", "qlambda"]
Mode = Literal["online", "replay"]
Architecture = Literal["separate", "shared"]


class TrainConfig(BaseModel):
    """One training run: N trials, each in a fresh room (§5.3). Defaults: the paper's."""

    model_config = _STRICT
    rule: Rule = Field("mcql", description="update rule: standard (eq. 5), mcql (eq. 9), qlambda")
    mode: Mode = Field("online", description="online (Fig. 1/2) or replay (Lin, eqs. 6-7)")
    architecture: Architecture = Field("separate", description="one net per action, or shared")
    eta: float = Field(1.0, gt=0, le=1e6, description="learning rate eta")
    lam: float = Field(0.5, ge=0, le=1, description="TD parameter lambda")
    gamma: float = Field(0.99, ge=0, le=1, description="discount factor gamma")
    n_hidden: int = Field(3, ge=1, le=4096, description="hidden units per network")
    init_range: float = Field(0.1, ge=0, le=100, description="initial weights U(-r, r)")
    trials: int = Field(50_000, ge=1, le=100_000_000, description="number of trials (rooms)")
    seed: int = Field(0, ge=0, lt=2**64, description="run seed; every stream derives from it")
    t_start: float = Field(0.05, ge=0, description="Boltzmann temperature at trial 0 (eq. 15)")
    t_end: float = Field(0.01, ge=0, description="temperature after t_trials trials")
    t_trials: int = Field(20_000, ge=0, description="trials over which T falls linearly")
    bootstrap_timeout: bool = Field(False, description="bootstrap from the last state on timeout")
    world: WorldConfig = Field(default_factory=WorldConfig)

    @field_validator("rule", "mode", "architecture", mode="before")
    @classmethod
    def _lower(cls, v: Any) -> Any:
        return v.lower() if isinstance(v, str) else v

    @model_validator(mode="after")
    def _net_size(self) -> TrainConfig:
        nets = 6 if self.architecture == "separate" else 1
        n = nets * self.n_hidden * (self.world.n_inputs + 1) + 6 * (self.n_hidden + 1)
        if n > MAX_PARAMS:
            raise ValueError(
                f"n_hidden = {self.n_hidden}: network too large ({n} parameters with "
                f"{self.world.n_inputs} inputs); the number of parameters must be <= {MAX_PARAMS}"
            )
        return self

    def temperature(self, trial: int) -> float:
        """T of the schedule at `trial` (linear from t_start to t_end, then constant)."""
        if self.t_trials == 0 or trial >= self.t_trials:
            return self.t_end
        return self.t_start + (self.t_end - self.t_start) * trial / self.t_trials

    def to_core_json(self) -> str:
        """The JSON the Rust core parses (`onlineq_core::train::TrainConfig`)."""
        d = self.model_dump(mode="json")
        return json.dumps(d)
