"""Typed, validated configuration: one model per concept, checked once at the edge.

`WorldConfig` mirrors `onlineq_core::world::WorldConfig`, `TrainConfig` mirrors
`onlineq_core::train::TrainConfig` (a `LearnerConfig` and the run's fields, flattened). All
forbid unknown keys, so a typo is an error, never silently ignored. Every default is the paper's
value where the paper gives one (§5.2), and otherwise the default named in the issue; see
`docs/world.md` and `docs/algorithms.md`.

**Stated once, in the core.** The learner's fields (their names, types, defaults, limits and help)
are the core's table `AGENT_FIELDS` (`crates/onlineq-core/src/learn/config.rs`), read here through
`_core.learner_fields_json()` (`LEARNER_FIELDS`): `LearnerConfig` (and so `TrainConfig`,
`onlineq.Agent`, the command line's options and the docs' table) is built from it, and its
cross-field rules are the core's (`check_learner`, `_core.check_agent_config`). The limits
(`MAX_TRIALS`, `MAX_PARAMS`, the world's `MAX_*`) are the core's constants
(`_core.limits_json()`), the run's defaults the core's `TrainConfig::default()`, the named worlds
(`WORLD_PRESETS`: `"paper"`, the default; the frozen `"v0.1"` and `"v0.2"`; Fig. 7's `"circle"`
and `"circle-v0.1"`) the core's presets (`crates/onlineq-core/src/world/presets.rs`,
`_core.world_preset`), and the linear schedule the core's (`_core.linear_schedule`).
`V0_1_WORLD`, `V0_2_CHANGES` and `PAPER_CHANGES` are read from those presets; every field default
of `WorldConfig` and its sub-configs is the `"paper"` preset's.

The Rust side validates again (defence in depth); the JSON produced by `to_core_json()` is what
crosses the boundary, once per training run.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from typing import Annotated, Any, ClassVar, Literal

from pydantic import BaseModel, ConfigDict, Field, create_model, field_validator, model_validator
from pydantic.fields import FieldInfo

from . import _core
from .config_errors import ConfigError, OneLineErrors, models_of, suggest_choice

__all__ = [
    "LEARNER_FIELDS",
    "PAPER_CHANGES",
    "V0_1_WORLD",
    "V0_2_CHANGES",
    "WORLD_PRESETS",
    "CirclesConfig",
    "CodingConfig",
    "ConfigError",
    "LearnerConfig",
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

_LIMITS: dict[str, Any] = json.loads(_core.limits_json())

MAX_OBSTACLES: int = _LIMITS["MAX_OBSTACLES"]
"""Most obstacles per room (the core's `onlineq_core::world::config::MAX_OBSTACLES`)."""
MAX_SEPARATE_OBSTACLES: int = _LIMITS["MAX_SEPARATE_OBSTACLES"]
"""Most obstacles per room when they may not overlap (the core's `MAX_SEPARATE_OBSTACLES`)."""
MAX_POLYGON_POINTS: int = _LIMITS["MAX_POLYGON_POINTS"]
"""Most points per polygon obstacle (the core's `MAX_POLYGON_POINTS`)."""
MAX_ROOM_SIZE: float = _LIMITS["MAX_ROOM_SIZE"]
"""Largest room side (the core's `MAX_ROOM_SIZE`): beyond it the geometry overflows."""
MIN_POLYGON_RADIUS: float = _LIMITS["MIN_POLYGON_RADIUS"]
"""Smallest polygon radius relative to the room (the core's `MIN_POLYGON_RADIUS`)."""
MAX_PARAMS: int = _LIMITS["MAX_PARAMS"]
"""Most network parameters (the core's `onlineq_core::learn::config::MAX_PARAMS`)."""
MAX_TRIALS: int = _LIMITS["MAX_TRIALS"]
"""Most trials of a run, and the longest temperature schedule (the core's `MAX_TRIALS`)."""
MAX_TEMPERATURE: float = _LIMITS["MAX_TEMPERATURE"]
"""Highest Boltzmann temperature (the core's `onlineq_core::train::MAX_TEMPERATURE`): far above
any Q scale (eq. 15 is uniform there), and with `MAX_TRIALS` it keeps the schedule's arithmetic
finite."""
MAX_STEPS: int = _LIMITS["MAX_STEPS"]
"""Most steps of a trial, `max_steps` (the core's `MAX_STEPS`)."""
MAX_PLACEMENT_TRIES: int = _LIMITS["MAX_PLACEMENT_TRIES"]
"""Most start/goal draws per room layout (the core's `MAX_PLACEMENT_TRIES`)."""
MAX_ROOM_TRIES: int = _LIMITS["MAX_ROOM_TRIES"]
"""Most room layouts drawn per room (the core's `MAX_ROOM_TRIES`)."""
MAX_ROOM_DRAWS: int = _LIMITS["MAX_ROOM_DRAWS"]
"""Most start/goal draws per room, `placement_tries` x `room_tries` (the core's
`MAX_ROOM_DRAWS`): 100 times the default, about 10 s of a failing generator."""
CIRCLE_ROOM_SCALE: float = _LIMITS["CIRCLE_ROOM_SCALE"]
"""Fig. 7: the circle world's room is "2.5 times larger" than the training room (the core's)."""

_PRESETS: dict[str, dict[str, Any]] = {
    name: json.loads(_core.world_preset(name)) for name in _core.world_preset_names()
}
WORLD_PRESETS: tuple[str, ...] = tuple(_PRESETS)
"""The named worlds, the default first: "paper", "v0.1" and "v0.2" (frozen), "circle",
"circle-v0.1" (the core's `PRESET_NAMES`)."""


def _changes(world: dict[str, Any], base: dict[str, Any]) -> dict[str, Any]:
    """The fields of `world` that differ from `base` (`coding`, and `obstacles` of the same kind,
    key by key)."""
    out: dict[str, Any] = {}
    for key, value in world.items():
        old = base[key]
        if isinstance(value, dict) and (key == "coding" or value.get("kind") == old.get("kind")):
            sub = {k: v for k, v in value.items() if old.get(k) != v}
            if sub:
                out[key] = sub
        elif value != old:
            out[key] = value
    return out


V0_1_WORLD: dict[str, Any] = _PRESETS["v0.1"]
"""Version 0.1's world, every field written out (the core's `WorldConfig::v0_1()`): frozen
forever (old stores load and re-run)."""

V0_2_CHANGES: dict[str, Any] = _changes(_PRESETS["v0.2"], V0_1_WORLD)
"""Version 0.2's world, frozen, as its changes from `V0_1_WORLD` (the core's
`WorldConfig::v0_2()`): the world calibrated on the paper's task observables (trial length, the
Table 3 robot's failures; docs/calibration.md §1 rule, §4 choice): a point robot (crashes when
its centre, where the rays start, enters an obstacle or leaves the room) in a 15 x 15 room."""

PAPER_CHANGES: dict[str, Any] = _changes(_PRESETS["paper"], V0_1_WORLD)
"""The default world `"paper"` as the fields in which it differs from `V0_1_WORLD` (read from the
core's `WorldConfig::paper()`, **the one table** of the default world); today version 0.2's
calibrated world."""

_PAPER = _PRESETS["paper"]


def _known_worlds(name: object = None) -> str:
    """The preset names, and a "did you mean" for `name` if one is close."""
    return ", ".join(repr(n) for n in WORLD_PRESETS) + suggest_choice("world", name, WORLD_PRESETS)


_POLYGONS = next(
    o["obstacles"] for o in (_PAPER, V0_1_WORLD) if o["obstacles"]["kind"] == "polygons"
)
_CIRCLES = _PRESETS["circle"]["obstacles"]

PosFloat = Annotated[float, Field(gt=0)]


class PolygonsConfig(OneLineErrors):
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


class CirclesConfig(OneLineErrors):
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


class CodingConfig(OneLineErrors):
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


class WorldConfig(OneLineErrors):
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
        _PAPER["max_steps"], ge=1, le=MAX_STEPS, description="timeout: steps per trial"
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
    placement_tries: int = Field(_PAPER["placement_tries"], ge=1, le=MAX_PLACEMENT_TRIES)
    room_tries: int = Field(_PAPER["room_tries"], ge=1, le=MAX_ROOM_TRIES)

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
            raise ValueError(f"world = {name!r}: expected {_known_worlds(name)}")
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


def preset_name(world: WorldConfig) -> str | None:
    """The name of the preset `world` is (the first of `WORLD_PRESETS` with the same fields:
    ``"paper"`` before the frozen ``"v0.2"`` it equals today), or None for another world."""
    mine = world.model_dump(mode="json")
    return next(
        (n for n in WORLD_PRESETS if WorldConfig.preset(n).model_dump(mode="json") == mine), None
    )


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
                + suggest_choice("world", world, WORLD_PRESETS)
            )
        return WorldConfig.preset(world)
    if isinstance(world, WorldConfig):
        return world
    if isinstance(world, Mapping):
        return WorldConfig.model_validate(dict(world))
    raise ValueError(f"world = {world!r}: expected {_known_worlds()}, a dict or a WorldConfig")


LEARNER_FIELDS: tuple[dict[str, Any], ...] = tuple(json.loads(_core.learner_fields_json()))
"""The learner's fields, the core's one table (`AGENT_FIELDS` in
`crates/onlineq-core/src/learn/config.rs`), in its order: each a dict of `name`, `type`
(``"choice"``, ``"float"``, ``"int"``, ``"bool"``), `default`, `choices`, `min`, `min_inclusive`,
`max`, `max_inclusive`, `train` (False for the network's shape, `n_inputs` and `n_actions`, which a
run takes from its world) and `help`."""

_SPECS: dict[str, dict[str, Any]] = {f["name"]: f for f in LEARNER_FIELDS}
_RUN_DEFAULTS: dict[str, Any] = json.loads(_core.default_train_config_json())
"""The core's `TrainConfig::default()`: the defaults of the run's own fields."""


def _choices(name: str) -> Any:
    """The `Literal` of a choice field's names, as the core lists them."""
    return Literal[tuple(_SPECS[name]["choices"])]


Rule = _choices("rule")
Mode = _choices("mode")
Architecture = _choices("architecture")
Output = _choices("output")
StepSize = _choices("step_size")
PrevQ = _choices("prev_q")
ReplayTargets = _choices("replay_targets")
Exploration = Literal["boltzmann", "epsilon"]

DEFAULT_KAPPA: float = _SPECS["kappa"]["default"]
"""κ of the ObGD step (the core's `onlineq_core::learn::config::DEFAULT_KAPPA`; Elsayed et al.
2024)."""


def field_annotation(spec: Mapping[str, Any]) -> Any:
    """The Python type of a field of `LEARNER_FIELDS`."""
    kind = spec["type"]
    if kind == "choice":
        return Literal[tuple(spec["choices"])]
    return {"float": float, "int": int, "bool": bool}[kind]


def field_info(spec: Mapping[str, Any]) -> FieldInfo:
    """The pydantic field of a field of `LEARNER_FIELDS`: its default, limits and help."""
    bounds: dict[str, Any] = {}
    for end, (inclusive, exclusive) in (("min", ("ge", "gt")), ("max", ("le", "lt"))):
        value = spec[end]
        if value is not None:
            value = int(value) if spec["type"] == "int" else float(value)
            bounds[inclusive if spec[f"{end}_inclusive"] else exclusive] = value
    info: FieldInfo = Field(spec["default"], description=spec["help"], **bounds)
    return info


def check_learner(options: Mapping[str, object], n_inputs: int, n_actions: int) -> None:
    """The core's checks of a learner (`AgentConfig::validate`: every field's range, the
    cross-field rules, the network's size) on `options` (fields of `LearnerConfig`) with the
    network's shape; `ValueError` ``"<field> = <value>: <why>"`` otherwise."""
    cfg = {**options, "n_inputs": n_inputs, "n_actions": n_actions}
    try:
        _core.check_agent_config(json.dumps(cfg))
    except ValueError as e:
        msg = str(e).removeprefix("invalid config: ").removeprefix("agent.")
        raise ValueError(msg) from None


def check_learner_options(
    rule: str, mode: str, momentum: float, step_size: str, prev_q: str, replay_targets: str
) -> None:
    """The combinations the learner options are defined for, as the core states them
    (`AgentConfig::validate_options`): an option that has no effect in the chosen mode must stay
    at its default, and ObGD needs a single trace. (Kept for its callers: `check_learner` checks
    every field.)"""
    options = {
        "rule": rule,
        "mode": mode,
        "momentum": momentum,
        "step_size": step_size,
        "prev_q": prev_q,
        "replay_targets": replay_targets,
    }
    check_learner(options, _SPECS["n_inputs"]["default"], _SPECS["n_actions"]["default"])


class _Names(OneLineErrors):
    """Names (of the choice fields) are case-insensitive: ``"MCQL"`` is ``"mcql"``."""

    model_config = _STRICT
    _named: ClassVar[frozenset[str]] = frozenset(
        f["name"] for f in LEARNER_FIELDS if f["type"] == "choice"
    )

    @model_validator(mode="before")
    @classmethod
    def _lower(cls, data: Any) -> Any:
        if not isinstance(data, dict):
            return data
        return {
            k: v.lower() if isinstance(v, str) and k in cls._named else v for k, v in data.items()
        }

    def _shape(self) -> tuple[int, int]:
        """(n_inputs, n_actions) of the network these options are checked for."""
        return _SPECS["n_inputs"]["default"], _SPECS["n_actions"]["default"]

    def learner_options(self) -> dict[str, object]:
        """The learner's fields (those of `LearnerConfig`) and their values, in the table's
        order."""
        return {name: getattr(self, name) for name in LearnerConfig.model_fields}

    @model_validator(mode="after")
    def _cross_field_rules(self) -> Any:
        check_learner(self.learner_options(), *self._shape())
        return self


LearnerConfig = create_model(
    "LearnerConfig",
    __base__=_Names,
    __module__=__name__,
    __doc__="""The learner's options: every field of the core's table `LEARNER_FIELDS` that a
    training run sets (all but the network's shape), with its default, limits and help, and the
    core's cross-field rules. `TrainConfig` is a `LearnerConfig` plus the run's fields;
    `onlineq.Agent` takes the same keywords (plus `n_inputs`, `n_actions`, `seed`).""",
    **{f["name"]: (field_annotation(f), field_info(f)) for f in LEARNER_FIELDS if f["train"]},
)


class TrainConfig(LearnerConfig):  # type: ignore[valid-type,misc]
    """One training run: N trials, each in a fresh room (§5.3). Defaults: the paper's.

    The learner's fields come first (`LearnerConfig`, from the core's table), then the run's."""

    model_config = _STRICT
    _named: ClassVar[frozenset[str]] = _Names._named | {"exploration"}
    trials: int = Field(
        _RUN_DEFAULTS["trials"], ge=1, le=MAX_TRIALS, description="number of trials (rooms)"
    )
    seed: int = Field(
        _RUN_DEFAULTS["seed"], ge=0, lt=2**64, description="run seed; every stream derives from it"
    )
    t_start: float = Field(
        _RUN_DEFAULTS["t_start"],
        ge=0,
        le=MAX_TEMPERATURE,
        description="Boltzmann temperature at trial 0 (eq. 15)",
    )
    t_end: float = Field(
        _RUN_DEFAULTS["t_end"],
        ge=0,
        le=MAX_TEMPERATURE,
        description="temperature after t_trials trials",
    )
    t_trials: int = Field(
        _RUN_DEFAULTS["t_trials"],
        ge=0,
        le=MAX_TRIALS,
        description="trials over which T falls linearly",
    )
    exploration: Exploration = Field(
        _RUN_DEFAULTS["exploration"],
        description="boltzmann (eq. 15, the t_* schedule) or epsilon (epsilon-greedy, the "
        "epsilon_* schedule)",
    )
    epsilon_start: float = Field(
        _RUN_DEFAULTS["epsilon_start"], ge=0, le=1, description="epsilon at trial 0"
    )
    epsilon_end: float = Field(
        _RUN_DEFAULTS["epsilon_end"], ge=0, le=1, description="epsilon after epsilon_trials"
    )
    epsilon_trials: int = Field(
        _RUN_DEFAULTS["epsilon_trials"],
        ge=0,
        le=MAX_TRIALS,
        description="trials over which epsilon falls linearly",
    )
    bootstrap_timeout: bool = Field(
        _RUN_DEFAULTS["bootstrap_timeout"], description="bootstrap from the last state on timeout"
    )
    world: WorldConfig = Field(
        default_factory=WorldConfig,
        description='the world: a preset name (one of WORLD_PRESETS, e.g. "circle"), a table '
        "of WorldConfig's fields, or a WorldConfig",
    )

    @field_validator("world", mode="before")
    @classmethod
    def _preset(cls, value: Any) -> Any:
        """A preset name is its world (``world="circle"``, as in TOML and ``--world``)."""
        if isinstance(value, str):
            return WorldConfig.preset(value)
        return value

    def _shape(self) -> tuple[int, int]:
        return self.world.n_inputs, _core.N_ACTIONS

    def temperature(self, trial: int) -> float:
        """T of the schedule at `trial` (linear from t_start to t_end, then constant; the core's
        schedule)."""
        return _core.linear_schedule(self.t_start, self.t_end, self.t_trials, trial)

    def epsilon(self, trial: int) -> float:
        """ε of the schedule at `trial` (linear from epsilon_start to epsilon_end, then
        constant; the core's schedule)."""
        return _core.linear_schedule(
            self.epsilon_start, self.epsilon_end, self.epsilon_trials, trial
        )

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


# --- the run's config as TOML --------------------------------------------------------------------
def _toml_value(value: Any) -> str:
    """One TOML value: `repr` for floats (round-trip exact), JSON's escapes for strings (they are
    TOML's basic-string escapes)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int | float):
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, list):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    raise TypeError(f"no TOML value for {value!r}")  # pragma: no cover - configs hold none


def _toml_table(model: type[BaseModel], data: dict[str, Any], name: str, out: list[str]) -> None:
    """`data` (`model` dumped as JSON values) as TOML: its values under ``[name]``, then its
    sub-tables. A None is left out (TOML has no null): that is only exact where the field's
    default is None, so any other None is an error here, never a silently changed config."""
    tables = []
    lines = [f"[{name}]"] if name else []
    for key, value in data.items():
        field = model.model_fields[key]
        if isinstance(value, dict):
            tables.append((key, value, field))
        elif value is None:
            if field.get_default(call_default_factory=True) is not None:
                raise ValueError(f"{name or 'config'}.{key} = None: not expressible in TOML")
        else:
            lines.append(f"{key} = {_toml_value(value)}")
    out += [*lines, ""] if lines else []
    for key, value, field in tables:
        sub = _sub_model(field.annotation, value)
        _toml_table(sub, value, f"{name}.{key}" if name else key, out)


def _sub_model(annotation: Any, value: dict[str, Any]) -> type[BaseModel]:
    """The model of a nested table (of a union, the member its ``kind`` names)."""
    models = models_of(annotation)
    kinds = [m for m in models if "kind" in m.model_fields]
    chosen = [m for m in kinds if m.model_fields["kind"].default == value.get("kind")]
    return (chosen or models)[0]


def config_toml(config: TrainConfig, header: str = "") -> str:
    """`config` as a TOML document that ``onlineq train --config FILE`` (and
    ``TrainConfig.model_validate(tomllib.loads(text))``) reads back as `config`, exactly: every
    field written out, floats round-trip exact. `header` (comment lines) goes first."""
    out = [f"# {line}" if line else "#" for line in header.splitlines()]
    out += [""] if out else []
    _toml_table(TrainConfig, config.model_dump(mode="json"), "", out)
    return "\n".join(out).rstrip("\n") + "\n"
