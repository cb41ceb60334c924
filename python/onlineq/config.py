"""Typed, validated configuration: one model per concept, checked once at the edge.

`WorldConfig` mirrors `onlineq_core::world::WorldConfig`, `TrainConfig` mirrors
`onlineq_core::train::TrainConfig` (agent fields flattened in). Both forbid unknown keys, so a typo
is an error, never silently ignored. Every default is the paper's value where the paper gives one
(§5.2), and otherwise the default named in the issue; see `docs/world.md` and `docs/algorithms.md`.

The named worlds (`WORLD_PRESETS`: `"paper"`, the default; the frozen `"v0.1"` and `"v0.2"`; Fig.
7's `"circle"` and `"circle-v0.1"`) are defined once here: `V0_1_WORLD` (frozen), `V0_2_CHANGES`
(frozen: the world calibrated in docs/calibration.md, as changes from v0.1) and `PAPER_CHANGES`,
**the one table** of the default world (today `V0_2_CHANGES`). Every
field default of `WorldConfig` and its sub-configs is read from them. Rust's mirror
(`WorldConfig::paper()` in `crates/onlineq-core/src/world/presets.rs`) is kept equal by
`tests/test_world_options.py`. `world_from(name)` and `WorldConfig.preset(name)` know every name.

The Rust side validates again (defence in depth); the JSON produced by `to_core_json()` is what
crosses the boundary, once per training run.
"""

from __future__ import annotations

import copy
import json
import math
from collections.abc import Mapping
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

__all__ = [
    "PAPER_CHANGES",
    "V0_1_WORLD",
    "V0_2_CHANGES",
    "WORLD_PRESETS",
    "CirclesConfig",
    "CodingConfig",
    "PolygonsConfig",
    "TrainConfig",
    "WorldConfig",
    "world_from",
]

_STRICT = ConfigDict(
    extra="forbid", frozen=True, validate_default=True, allow_inf_nan=False, strict=True
)
"""Unknown keys, NaN/inf and values of the wrong type (``"2"`` or ``True`` for a number, ``"yes"``
for a flag) are errors: a config is never silently coerced (ints are accepted for floats)."""

MAX_OBSTACLES = 100_000
"""Most obstacles per room (as `onlineq_core::world::config::MAX_OBSTACLES`)."""
MAX_SEPARATE_OBSTACLES = 1_000
"""Most obstacles per room when they may not overlap (as the core's `MAX_SEPARATE_OBSTACLES`)."""
MAX_POLYGON_POINTS = 1_000
"""Most points per polygon obstacle (as `onlineq_core::world::config::MAX_POLYGON_POINTS`)."""
MAX_ROOM_SIZE = 1e6
"""Largest room side (as the core's `MAX_ROOM_SIZE`): beyond it the geometry overflows."""
MIN_POLYGON_RADIUS = 1e-9
"""Smallest polygon radius relative to the room (as the core's `MIN_POLYGON_RADIUS`)."""
MAX_PARAMS = 1 << 27
"""Most network parameters (as `onlineq_core::learn::config::MAX_PARAMS`)."""
MAX_TRIALS = 100_000_000
"""Most trials of a run, and the longest temperature schedule (as the core's `MAX_TRIALS`)."""
MAX_TEMPERATURE = 1e6
"""Highest Boltzmann temperature (as `onlineq_core::train::MAX_TEMPERATURE`): far above any Q scale
(eq. 15 is uniform there), and with `MAX_TRIALS` it keeps the schedule's arithmetic finite."""
MAX_ROOM_DRAWS = 10_000_000
"""Most start/goal draws per room, `placement_tries` x `room_tries` (as the core's
`MAX_ROOM_DRAWS`): 100 times the default, about 10 s of a failing generator."""

V0_1_WORLD: dict[str, Any] = {
    "room_size": 10.0,
    "robot_radius": 0.2,
    "goal_radius": 0.5,
    "min_start_goal": 2.0,
    "start_clearance": 0.0,
    "goal_clearance": None,
    "turn_deg": 15.0,
    "move_distance": 0.25,
    "max_steps": 200,
    "ray_angles_deg": [-30.0, -15.0, 0.0, 15.0, 30.0],
    "max_range": None,
    "obstacles": {
        "kind": "polygons",
        "count_min": 3,
        "count_max": 5,
        "points": 6,
        "radius_min": 0.5,
        "radius_max": 1.5,
        "overlap": True,
        "overlap_walls": True,
    },
    "coding": {
        "range_centres": [0.5, 1.0, 2.0],
        "range_scale_ratio": 0.25,
        "distance_centres": [0.5, 1.0, 2.0, 4.0, 8.0],
        "distance_scale_ratio": 0.25,
        "angle_centres_deg": [-120.0, -60.0, -20.0, 20.0, 60.0, 120.0],
        "angle_scale_deg": 10.0,
    },
    "goal_payoff": 1.0,
    "crash_scale": 0.5,
    "crash_decay": 2.0,
    "timeout_bonus": 0.3,
    "placement_tries": 1000,
    "room_tries": 100,
}
"""Version 0.1's world, every field written out: frozen forever (old stores load and re-run)."""

V0_2_CHANGES: dict[str, Any] = {"robot_radius": 0.0, "room_size": 15.0}
"""Version 0.2's world, frozen: the world calibrated on the paper's task observables (trial
length, the Table 3 robot's failures; docs/calibration.md §1 rule, §4 choice) as its changes from
`V0_1_WORLD`: a point robot (crashes when its centre, where the rays start, enters an obstacle or
leaves the room) in a 15 × 15 room."""

PAPER_CHANGES: dict[str, Any] = V0_2_CHANGES
"""**The one table** of the default world `"paper"`: the fields in which it differs from
`V0_1_WORLD` (sub-configs `obstacles` and `coding` key by key); today version 0.2's calibrated
world. Rust's `WorldConfig::paper()` mirrors it (`tests/test_world_options.py`)."""

CIRCLE_ROOM_SCALE = 2.5
"""Fig. 7: the circle world's room is "2.5 times larger" than the training room."""

_CIRCLE_OBSTACLES: dict[str, Any] = {
    "kind": "circles",
    "count_min": 10,
    "count_max": 20,
    "radius_min": 0.5,
    "radius_max": 1.5,
}


def _merged(base: dict[str, Any], changes: dict[str, Any]) -> dict[str, Any]:
    """`base` with `changes`: `coding`, and `obstacles` of the same kind, merged key by key."""
    out = copy.deepcopy(base)
    for key, value in changes.items():
        kind = out["obstacles"]["kind"]
        if key == "coding" or (key == "obstacles" and value.get("kind", kind) == kind):
            out[key] = {**out[key], **value}
        else:
            out[key] = value
    return out


def _circle_of(base: dict[str, Any]) -> dict[str, Any]:
    flags = {k: base["obstacles"][k] for k in ("overlap", "overlap_walls")}
    return {
        **base,
        "room_size": CIRCLE_ROOM_SCALE * base["room_size"],
        "obstacles": {**_CIRCLE_OBSTACLES, **flags},
    }


_PAPER = _merged(V0_1_WORLD, PAPER_CHANGES)
_PRESETS: dict[str, dict[str, Any]] = {
    "paper": _PAPER,
    "v0.1": V0_1_WORLD,
    "v0.2": _merged(V0_1_WORLD, V0_2_CHANGES),
    "circle": _circle_of(_PAPER),
    "circle-v0.1": _circle_of(V0_1_WORLD),
}
WORLD_PRESETS: tuple[str, ...] = tuple(_PRESETS)
"""The named worlds, the default first: "paper", "v0.1" and "v0.2" (frozen), "circle",
"circle-v0.1"."""


def _known_worlds() -> str:
    return ", ".join(repr(n) for n in WORLD_PRESETS)


_POLYGONS = next(
    o["obstacles"] for o in (_PAPER, V0_1_WORLD) if o["obstacles"]["kind"] == "polygons"
)
_CIRCLES = _PRESETS["circle"]["obstacles"]

PosFloat = Annotated[float, Field(gt=0)]


class PolygonsConfig(BaseModel):
    """Random convex obstacles: hulls of `points` points uniform in a disc of radius U[min, max]."""

    model_config = _STRICT
    kind: Literal["polygons"] = "polygons"
    count_min: int = Field(
        _POLYGONS["count_min"], ge=0, le=MAX_OBSTACLES, description="fewest obstacles per room"
    )
    count_max: int = Field(
        _POLYGONS["count_max"], ge=0, le=MAX_OBSTACLES, description="most obstacles per room"
    )
    points: int = Field(
        _POLYGONS["points"],
        ge=3,
        le=MAX_POLYGON_POINTS,
        description="points whose convex hull is one obstacle",
    )
    radius_min: PosFloat = Field(
        _POLYGONS["radius_min"], description="smallest radius of the disc the points lie in"
    )
    radius_max: PosFloat = Field(
        _POLYGONS["radius_max"],
        le=MAX_ROOM_SIZE,
        description="largest radius of the disc the points lie in",
    )
    overlap: bool = Field(
        _POLYGONS["overlap"], description="obstacles may overlap each other (else redrawn)"
    )
    overlap_walls: bool = Field(
        _POLYGONS["overlap_walls"], description="obstacles may extend past the walls"
    )

    @model_validator(mode="after")
    def _ordered(self) -> PolygonsConfig:
        _check_obstacles(self)
        return self


class CirclesConfig(BaseModel):
    """Circular obstacles (the circle world of Fig. 7, right)."""

    model_config = _STRICT
    kind: Literal["circles"] = "circles"
    count_min: int = Field(
        _CIRCLES["count_min"], ge=0, le=MAX_OBSTACLES, description="fewest circles per room"
    )
    count_max: int = Field(
        _CIRCLES["count_max"], ge=0, le=MAX_OBSTACLES, description="most circles per room"
    )
    radius_min: PosFloat = Field(_CIRCLES["radius_min"], description="smallest circle radius")
    radius_max: PosFloat = Field(
        _CIRCLES["radius_max"], le=MAX_ROOM_SIZE, description="largest circle radius"
    )
    overlap: bool = Field(
        _CIRCLES["overlap"], description="circles may overlap each other (else redrawn)"
    )
    overlap_walls: bool = Field(
        _CIRCLES["overlap_walls"], description="circles may extend past the walls"
    )

    @model_validator(mode="after")
    def _ordered(self) -> CirclesConfig:
        _check_obstacles(self)
        return self


def _check_obstacles(o: PolygonsConfig | CirclesConfig) -> None:
    _check_ordered("obstacles.count", o.count_min, o.count_max)
    _check_ordered("obstacles.radius", o.radius_min, o.radius_max)
    if not o.overlap and o.count_max > MAX_SEPARATE_OBSTACLES:
        raise ValueError(
            f"obstacles.count_max = {o.count_max} must be <= {MAX_SEPARATE_OBSTACLES} when "
            "obstacles.overlap is false (each draw is tested against every obstacle placed "
            "before it)"
        )


def _check_ordered(name: str, lo: float, hi: float) -> None:
    if lo > hi:
        raise ValueError(f"{name}_min = {lo} must be <= {name}_max = {hi}")


_CODING = _PAPER["coding"]


class CodingConfig(BaseModel):
    """Coarse coding of the 7 sensor values into 26 inputs in [0, 1] (§5.2).

    Ranges and goal distance: sigma((c - v) / (c * ratio)); goal angle: sigma((theta - c) / s).
    """

    model_config = _STRICT
    range_centres: list[PosFloat] = Field(list(_CODING["range_centres"]), min_length=1)
    range_scale_ratio: PosFloat = _CODING["range_scale_ratio"]
    distance_centres: list[PosFloat] = Field(list(_CODING["distance_centres"]), min_length=1)
    distance_scale_ratio: PosFloat = _CODING["distance_scale_ratio"]
    angle_centres_deg: list[float] = Field(list(_CODING["angle_centres_deg"]), min_length=1)
    angle_scale_deg: PosFloat = _CODING["angle_scale_deg"]


def _default_obstacles() -> PolygonsConfig | CirclesConfig:
    o = _PAPER["obstacles"]
    return PolygonsConfig(**o) if o["kind"] == "polygons" else CirclesConfig(**o)


class WorldConfig(BaseModel):
    """The robot world of §5.1-5.2. Defaults: the named world "paper" (see docs/world.md)."""

    model_config = _STRICT
    room_size: PosFloat = Field(
        _PAPER["room_size"], le=MAX_ROOM_SIZE, description="side L of the square walled room"
    )
    robot_radius: float = Field(
        _PAPER["robot_radius"], ge=0, description="radius of the robot's disc; 0 = a point robot"
    )
    goal_radius: PosFloat = Field(
        _PAPER["goal_radius"], description="the goal is reached within this distance"
    )
    min_start_goal: float = Field(
        _PAPER["min_start_goal"], ge=0, description="least distance from start to goal"
    )
    start_clearance: float = Field(
        _PAPER["start_clearance"],
        ge=0,
        description="free distance around a generated start beyond the robot's radius "
        "(from obstacles and walls)",
    )
    goal_clearance: float | None = Field(
        _PAPER["goal_clearance"],
        ge=0,
        description="free radius around a generated goal (from obstacles and walls); "
        "None = goal_radius",
    )
    turn_deg: float = Field(
        _PAPER["turn_deg"], ge=0, le=180, description="turn of the left/right actions"
    )
    move_distance: PosFloat = Field(
        _PAPER["move_distance"], description="forward move d of the moving actions"
    )
    max_steps: int = Field(
        _PAPER["max_steps"], ge=1, le=1_000_000, description="timeout: steps per trial"
    )
    ray_angles_deg: list[float] = Field(list(_PAPER["ray_angles_deg"]), min_length=1)
    max_range: PosFloat | None = Field(
        _PAPER["max_range"], description="range finder cap; None = diagonal"
    )
    obstacles: PolygonsConfig | CirclesConfig = Field(
        default_factory=_default_obstacles, discriminator="kind"
    )
    coding: CodingConfig = Field(default_factory=CodingConfig)
    goal_payoff: float = _PAPER["goal_payoff"]
    crash_scale: float = Field(_PAPER["crash_scale"], ge=0)
    crash_decay: float = Field(_PAPER["crash_decay"], ge=0)
    timeout_bonus: float = _PAPER["timeout_bonus"]
    placement_tries: int = Field(_PAPER["placement_tries"], ge=1, le=10_000_000)
    room_tries: int = Field(_PAPER["room_tries"], ge=1, le=1_000_000)

    @model_validator(mode="after")
    def _fits(self) -> WorldConfig:
        half = self.room_size / 2
        for name in ("robot_radius", "goal_radius"):
            r = getattr(self, name)
            if 2 * r >= self.room_size:
                raise ValueError(
                    f"{name} = {r} must be < room_size/2 = {half} (the disc must fit in the room)"
                )
        s = self.robot_radius + self.start_clearance
        if 2 * s >= self.room_size:
            raise ValueError(
                f"start_clearance = {self.start_clearance} must be < room_size/2 - robot_radius "
                f"= {half - self.robot_radius} (the start disc and its clearance must fit in the "
                "room)"
            )
        if self.goal_clearance is not None and 2 * self.goal_clearance >= self.room_size:
            raise ValueError(
                f"goal_clearance = {self.goal_clearance} must be < room_size/2 = {half}"
            )
        reach = math.sqrt(2) * (self.room_size - s - self.effective_goal_clearance)
        if self.min_start_goal >= reach:
            raise ValueError(
                f"min_start_goal = {self.min_start_goal} must be < {reach:.6g}: a start at least "
                "robot_radius + start_clearance from the walls and a goal at least the goal "
                "clearance from them are at most sqrt(2)*(room_size - both) apart"
            )
        obstacles = self.obstacles
        least = MIN_POLYGON_RADIUS * self.room_size
        if isinstance(obstacles, PolygonsConfig) and obstacles.radius_min < least:
            raise ValueError(
                f"obstacles.radius_min = {obstacles.radius_min} must be >= "
                f"{MIN_POLYGON_RADIUS:g} * room_size = {least:g} (smaller polygons collapse to "
                "zero area)"
            )
        if (
            isinstance(obstacles, CirclesConfig)
            and not obstacles.overlap_walls
            and 2 * obstacles.radius_min >= self.room_size
        ):
            raise ValueError(
                f"obstacles.radius_min = {obstacles.radius_min} must be < room_size/2 = {half} "
                "when obstacles.overlap_walls is false (the circle must fit in the room)"
            )
        if self.placement_tries * self.room_tries > MAX_ROOM_DRAWS:
            raise ValueError(
                f"room_tries = {self.room_tries}: placement_tries x room_tries = "
                f"{self.placement_tries * self.room_tries} must be <= {MAX_ROOM_DRAWS} "
                "(start/goal draws per room)"
            )
        if not math.isfinite(self.crash_scale + abs(self.timeout_bonus)):
            raise ValueError(
                f"timeout_bonus = {self.timeout_bonus}: crash_scale + |timeout_bonus| must be "
                "finite (the timeout payoff would overflow)"
            )
        return self

    @classmethod
    def preset(cls, name: str) -> WorldConfig:
        """The named world `name`, one of `WORLD_PRESETS`."""
        if name not in _PRESETS:
            raise ValueError(f"world = {name!r}: expected {_known_worlds()}")
        return cls.model_validate(_PRESETS[name])

    @classmethod
    def paper(cls) -> WorldConfig:
        """The paper's training room (the default, the named world "paper")."""
        return cls.preset("paper")

    @classmethod
    def circle_world(cls) -> WorldConfig:
        """The novel world of Fig. 7 (right) on the paper's world: 2.5 times larger, circles."""
        return cls.preset("circle")

    @property
    def effective_goal_clearance(self) -> float:
        """The free radius around a generated goal: `goal_clearance`, or `goal_radius`."""
        return self.goal_radius if self.goal_clearance is None else self.goal_clearance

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
    world: str | WorldConfig | Mapping[str, object] | None, max_steps: int | None = None
) -> WorldConfig:
    """A WorldConfig from a name (one of `WORLD_PRESETS`; None is "paper"), a dict, or a config;
    `max_steps`, if given, replaces its timeout (validated like every field)."""
    w = _world_base(world)
    if max_steps is None:
        return w
    return WorldConfig.model_validate({**w.model_dump(), "max_steps": max_steps})


def _world_base(world: str | WorldConfig | Mapping[str, object] | None) -> WorldConfig:
    if world is None:
        return WorldConfig()
    if isinstance(world, str):
        if world not in _PRESETS:
            raise ValueError(
                f"world = {world!r}: expected {_known_worlds()}, a dict or a WorldConfig"
            )
        return WorldConfig.preset(world)
    if isinstance(world, WorldConfig):
        return world
    if isinstance(world, Mapping):
        return WorldConfig.model_validate(dict(world))
    raise ValueError(f"world = {world!r}: expected {_known_worlds()}, a dict or a WorldConfig")


Rule = Literal["standard", "mcql", "qlambda", "expected"]
Mode = Literal["online", "replay"]
Architecture = Literal["separate", "shared", "linear"]
Output = Literal["sigmoid", "linear"]
StepSize = Literal["fixed", "obgd"]
PrevQ = Literal["selection", "updated"]
ReplayTargets = Literal["current", "frozen"]
Exploration = Literal["boltzmann", "epsilon"]

DEFAULT_KAPPA = 2.0
"""κ of the ObGD step (as `onlineq_core::learn::config::DEFAULT_KAPPA`; Elsayed et al. 2024)."""


def check_learner_options(
    rule: str, mode: str, momentum: float, step_size: str, prev_q: str, replay_targets: str
) -> None:
    """The combinations the learner options are defined for (as the core's
    `AgentConfig::validate_options`): an option that has no effect in the chosen mode must stay
    at its default, and ObGD needs a single trace."""
    online = mode == "online"
    if momentum != 0.0 and online:
        raise ValueError(
            f"momentum = {momentum}: momentum applies to the replayed updates (mode = replay); "
            "it must be 0 on-line"
        )
    if replay_targets != "current" and online:
        raise ValueError(
            f"replay_targets = {replay_targets!r}: applies to backward replay (mode = replay); "
            "it must be 'current' on-line"
        )
    if prev_q != "selection" and not online:
        raise ValueError(
            f"prev_q = {prev_q!r}: applies to the on-line algorithms (mode = online); replay "
            "recomputes Q_t (eq. 6), so it must be 'selection'"
        )
    if step_size == "obgd" and not online:
        raise ValueError(
            "step_size = 'obgd': bounds the on-line step of Fig. 1 (mode = online); replay takes "
            "'fixed'"
        )
    if step_size == "obgd" and rule == "qlambda":
        raise ValueError(
            "step_size = 'obgd': defined for the single-trace rules (standard, mcql, expected); "
            "Q(lambda)'s update has two error terms (eq. 12): use 'fixed'"
        )


def _linear(start: float, end: float, trials: int, trial: int) -> float:
    """`start` moving linearly to `end` over `trials` trials, then `end` (§5.2's schedule)."""
    if trials == 0 or trial >= trials:
        return end
    return start + (end - start) * trial / trials


class TrainConfig(BaseModel):
    """One training run: N trials, each in a fresh room (§5.3). Defaults: the paper's."""

    model_config = _STRICT
    rule: Rule = Field(
        "mcql",
        description="update rule: standard (eq. 5), mcql (eq. 9), qlambda (eq. 12), expected "
        "(Expected SARSA(lambda))",
    )
    mode: Mode = Field("online", description="online (Fig. 1/2) or replay (Lin, eqs. 6-7)")
    architecture: Architecture = Field(
        "separate", description="one net per action, one shared net, or linear (no hidden layer)"
    )
    eta: float = Field(1.0, gt=0, le=1e6, description="learning rate eta")
    lam: float = Field(0.5, ge=0, le=1, description="TD parameter lambda")
    gamma: float = Field(0.99, ge=0, le=1, description="discount factor gamma")
    n_hidden: int = Field(3, ge=1, le=4096, description="hidden units per network")
    init_range: float = Field(0.1, ge=0, le=100, description="initial weights U(-r, r)")
    output: Output = Field(
        "sigmoid", description="output unit: sigmoid (the paper's, Q in (0, 1)) or linear"
    )
    bias: bool = Field(True, description="every unit has a bias weight")
    momentum: float = Field(
        0.0, ge=0, lt=1, description="momentum mu of the replayed updates (replay only, 6.2)"
    )
    step_size: StepSize = Field(
        "fixed",
        description="on-line step: fixed eta, or obgd (overshooting-bounded, Elsayed et al. "
        "2024; standard/mcql/expected)",
    )
    kappa: float = Field(DEFAULT_KAPPA, gt=0, le=1e12, description="kappa of the obgd step")
    prev_q: PrevQ = Field(
        "selection",
        description="Q_{t-1} in Fig. 1/2 step 4: as stored at selection, or updated (recomputed "
        "with w_{t-1}); on-line only",
    )
    replay_targets: ReplayTargets = Field(
        "current",
        description="eq. 7's values from the replay's current weights, or frozen at the trial's "
        "end; replay only",
    )
    trials: int = Field(50_000, ge=1, le=MAX_TRIALS, description="number of trials (rooms)")
    seed: int = Field(0, ge=0, lt=2**64, description="run seed; every stream derives from it")
    t_start: float = Field(
        0.05, ge=0, le=MAX_TEMPERATURE, description="Boltzmann temperature at trial 0 (eq. 15)"
    )
    t_end: float = Field(
        0.01, ge=0, le=MAX_TEMPERATURE, description="temperature after t_trials trials"
    )
    t_trials: int = Field(
        20_000, ge=0, le=MAX_TRIALS, description="trials over which T falls linearly"
    )
    exploration: Exploration = Field(
        "boltzmann",
        description="boltzmann (eq. 15, the t_* schedule) or epsilon (epsilon-greedy, the "
        "epsilon_* schedule)",
    )
    epsilon_start: float = Field(0.1, ge=0, le=1, description="epsilon at trial 0")
    epsilon_end: float = Field(0.01, ge=0, le=1, description="epsilon after epsilon_trials")
    epsilon_trials: int = Field(
        20_000, ge=0, le=MAX_TRIALS, description="trials over which epsilon falls linearly"
    )
    bootstrap_timeout: bool = Field(False, description="bootstrap from the last state on timeout")
    world: WorldConfig = Field(default_factory=WorldConfig)

    @field_validator(
        "rule",
        "mode",
        "architecture",
        "output",
        "step_size",
        "prev_q",
        "replay_targets",
        "exploration",
        mode="before",
    )
    @classmethod
    def _lower(cls, v: Any) -> Any:
        return v.lower() if isinstance(v, str) else v

    @model_validator(mode="after")
    def _net_size(self) -> TrainConfig:
        b = int(self.bias)
        i = self.world.n_inputs
        if self.architecture == "linear":
            n = 6 * (i + b)
        else:
            nets = 6 if self.architecture == "separate" else 1
            n = nets * self.n_hidden * (i + b) + 6 * (self.n_hidden + b)
        if n > MAX_PARAMS:
            raise ValueError(
                f"n_hidden = {self.n_hidden}: network too large ({n} parameters with "
                f"{self.world.n_inputs} inputs); the number of parameters must be <= {MAX_PARAMS}"
            )
        return self

    @model_validator(mode="after")
    def _options(self) -> TrainConfig:
        check_learner_options(
            self.rule, self.mode, self.momentum, self.step_size, self.prev_q, self.replay_targets
        )
        return self

    def temperature(self, trial: int) -> float:
        """T of the schedule at `trial` (linear from t_start to t_end, then constant)."""
        return _linear(self.t_start, self.t_end, self.t_trials, trial)

    def epsilon(self, trial: int) -> float:
        """ε of the schedule at `trial` (linear from epsilon_start to epsilon_end, then
        constant)."""
        return _linear(self.epsilon_start, self.epsilon_end, self.epsilon_trials, trial)

    def exploration_value(self, trial: int) -> float:
        """The exploration parameter of `trial`: T (boltzmann) or ε (epsilon); the per-trial
        `temperature` column of a run's log holds this value."""
        if self.exploration == "epsilon":
            return self.epsilon(trial)
        return self.temperature(trial)

    def to_core_json(self) -> str:
        """The JSON the Rust core parses (`onlineq_core::train::TrainConfig`)."""
        d = self.model_dump(mode="json")
        return json.dumps(d)
