"""A sweep: a typed, validated set of training runs, expanded into a deterministic run list.

A `SweepConfig` is a **grid** (a `base` `TrainConfig` and, per field, the values to try), an
explicit list of **cells**, or **experiments by name** from the registry (the paper's `figure_4`
... `figure_8`, `table_1` ... `table_3`, §5.3-§6, and any registered later), which declare their
own cells. It is validated once, when it is built, before anything runs or is written.

`SweepConfig.expand()` gives the ordered list of `RunSpec`s. Each run has

- a *cell*: the values that make it different from `base` (e.g. ``{"mode": "online", "rule":
  "mcql", "eta": 2.0, "lam": 0.25}``), and a *replicate* index ``0 .. seeds-1``;
- a stable, human-readable `run_id` made from them (``online-mcql-eta2-lam0.25-s0``);
- its own seed, `derive_seed(base.seed, cell, replicate)`: the first 63 bits of the BLAKE2b
  digest of the canonical JSON of ``{"base_seed", "cell", "replicate"}``. A run's seed depends on
  nothing but its own cell, so adding cells (or replicates) never changes an existing run.

This module imports no experiment and never matplotlib: the registry it reads is filled by the
experiment modules (``onlineq.experiments`` imports them all).

# References
Rummery & Niranjan (1994), §5.2-§5.3 (the η × λ grids of Figs. 4-5), §5.4 (Table 3), §6.1 (Fig. 8).
"""

from __future__ import annotations

import hashlib
import json
import math
import re
from typing import Annotated, Any, get_args

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    ValidationError,
    field_validator,
    model_validator,
)

from onlineq.config import TrainConfig, WorldConfig, world_from
from onlineq.experiments.sweeps.registry import REGISTRY

__all__ = [
    "FULL_TRIALS",
    "MAX_RUNS",
    "NAME_PATTERN",
    "QUICK_TRIALS",
    "WORLD_KEY",
    "RunSpec",
    "SweepConfig",
    "SweepConfigError",
    "derive_seed",
    "make_run_id",
]

FULL_TRIALS = 50_000
"""Trials per robot in the paper (§5.3)."""
QUICK_TRIALS = 300
"""Trials per robot in `quick` mode (the T schedule is scaled down in proportion)."""
MAX_RUNS = 10_000
"""Most runs in one sweep (cells x seeds), checked before any is built (issue 15: a 100,000-cell
grid took 2.2 GB before its first run)."""


def __getattr__(name: str) -> Any:
    """`EXPERIMENTS`, read from the registry when asked (it fills as experiments register)."""
    if name == "EXPERIMENTS":
        return tuple(_paper_names())
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def _paper_names() -> list[str]:
    """The paper's experiments with runs of their own, in registry order (``"all"``)."""
    return [e.name for e in REGISTRY.values() if e.group == "paper" and not e.derived]


_LEAD = ("world", "mode", "rule", "architecture")
"""Fields whose values lead a run id, bare (``online-mcql-...``; a cell's world preset first)."""
WORLD_KEY = "world"
"""A cell key whose value is a world preset name (`onlineq.config.world_from`): the run's world
starts from that preset, and the cell's ``world.<field>`` keys change it from there. This pins a
study to a named world (e.g. ``"v0.1"``) whatever the sweep's or the package's default world is."""
_FORBIDDEN_AXES = {"seed": "use `seeds` (replicates); run seeds are derived from the base seed"}
_ID_RE = re.compile(r"[^A-Za-z0-9._+-]")


NAME_PATTERN = r"^[A-Za-z0-9._,+=()/-][A-Za-z0-9 ._,+=()/-]*$"
"""A sweep's `name`: one line of safe characters (it is printed in the report's Markdown and
HTML; issue 33: a newline in it injected a heading)."""


class SweepConfigError(ValueError):
    """A sweep configuration that cannot run; the message names the field."""


def derive_seed(base_seed: int, cell: dict[str, Any], replicate: int) -> int:
    """Seed of one run: 63 bits of BLAKE2b(canonical JSON of base seed, cell, replicate).

    The cell's values must be JSON values as `TrainConfig.model_dump(mode="json")` gives them
    (so ``2`` and ``2.0`` for η are the same cell once validated).
    """
    payload = json.dumps(
        {"base_seed": int(base_seed), "cell": cell, "replicate": int(replicate)},
        sort_keys=True,
        separators=(",", ":"),
        allow_nan=False,
    )
    digest = hashlib.blake2b(payload.encode("utf-8"), digest_size=8).digest()
    return int.from_bytes(digest, "big") >> 1


def _fmt(value: Any) -> str:
    if isinstance(value, bool):
        return "T" if value else "F"
    if isinstance(value, float):
        text = repr(value)
        return text[:-2] if text.endswith(".0") else text
    return str(value)


def make_run_id(cell: dict[str, Any], replicate: int) -> str:
    """A stable, readable, path-safe id: lead values bare, then ``<field><value>``, then ``s<k>``.

    >>> make_run_id({"mode": "online", "rule": "mcql", "eta": 2.0, "lam": 0.25}, 0)
    'online-mcql-eta2-lam0.25-s0'
    """
    parts = [_fmt(cell[k]) for k in _LEAD if k in cell]
    for key, value in cell.items():
        if key in _LEAD:
            continue
        parts.append(f"{key.rsplit('.', 1)[-1]}{_fmt(value)}")
    parts.append(f"s{replicate}")
    return _ID_RE.sub("_", "-".join(parts))


class RunSpec(BaseModel):
    """One training run of a sweep: its id, cell, replicate, derived seed and full config."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    run_id: str
    cell: dict[str, Any]
    replicate: int = Field(ge=0)
    seed: int = Field(ge=0)
    config: TrainConfig


def _apply(base: dict[str, Any], cell: dict[str, Any]) -> dict[str, Any]:
    out = json.loads(json.dumps(base))
    for key, value in cell.items():
        target = out
        *path, leaf = key.split(".")
        for p in path:
            target = target[p]
        target[leaf] = value
    return out


def _check_axis(key: str, where: str = "grid") -> None:
    if key == WORLD_KEY:
        return  # a preset name, checked when the cell is applied
    if key in _FORBIDDEN_AXES:
        raise SweepConfigError(f"{where}.{key}: not a grid axis ({_FORBIDDEN_AXES[key]})")
    head, _, rest = key.partition(".")
    fields = TrainConfig.model_fields
    if head not in fields or (head == "world") != bool(rest):
        allowed = sorted(f for f in fields if f not in _FORBIDDEN_AXES and f != "world")
        raise SweepConfigError(
            f"{where}.{key}: unknown field; allowed: {', '.join(allowed)}, or world.<field>"
        )
    if rest:
        _check_world_path(key, rest.split("."), where)


def _models(annotation: Any) -> list[type[BaseModel]]:
    """The pydantic models a field's annotation allows (one, or the members of a union)."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return [annotation]
    return [a for a in get_args(annotation) if isinstance(a, type) and issubclass(a, BaseModel)]


def _check_world_path(key: str, path: list[str], where: str) -> None:
    """``world.<field>[.<sub-field>...]``: each step a field of the model (or union) before it."""
    models: list[type[BaseModel]] = [WorldConfig]
    for depth, name in enumerate(path):
        fields = {f: m.model_fields[f] for m in models for f in m.model_fields}
        if name not in fields:
            prefix = ".".join(["world", *path[:depth]])
            raise SweepConfigError(
                f"{where}.{key}: unknown field {name!r} of {prefix}; fields: {', '.join(fields)}"
            )
        models = _models(fields[name].annotation)
        if depth + 1 < len(path) and not models:
            raise SweepConfigError(f"{where}.{key}: {name!r} has no sub-fields")


def _cell_config(base: TrainConfig, cell: dict[str, Any], where: str) -> TrainConfig:
    dumped = base.model_dump(mode="json")
    if WORLD_KEY in cell:
        preset = cell[WORLD_KEY]
        if not isinstance(preset, str):
            raise SweepConfigError(
                f"{where} = {cell}: world: a world preset name (e.g. 'v0.1'), got {preset!r}; "
                "set single world fields with world.<field> keys"
            )
        try:
            dumped["world"] = world_from(preset).model_dump(mode="json")
        except ValueError as e:
            raise SweepConfigError(f"{where} = {cell}: world: {e}") from None
        cell = {k: v for k, v in cell.items() if k != WORLD_KEY}
    try:
        return TrainConfig.model_validate(_apply(dumped, cell))
    except ValidationError as e:
        msgs = "; ".join(
            f"{'.'.join(str(p) for p in err['loc'])}: {err['msg']}" for err in e.errors()
        )
        raise SweepConfigError(f"{where} = {cell}: {msgs}") from None


def _canonical_cell(cfg: TrainConfig, raw: dict[str, Any]) -> dict[str, Any]:
    dumped = cfg.model_dump(mode="json")
    cell = {}
    for key in raw:
        if key == WORLD_KEY:
            cell[key] = raw[key]  # the preset's name, as given
            continue
        value: Any = dumped
        for p in key.split("."):
            value = value[p]
        cell[key] = value
    return cell


class SweepConfig(BaseModel):
    """A sweep: a grid or a list of cells over `TrainConfig` fields, or experiments by name.

    Exactly one of `grid`, `cells` and `experiments` is given.

    - `grid`: ``{field: [values, ...]}``; the runs are the Cartesian product in the given order
      (the first key varies slowest). Fields are `TrainConfig` fields, or ``world.<field>``;
      ``seed`` is not an axis (use `seeds`).
    - `cells`: an explicit list of cells, each a dict of such fields and values.
    - `experiments`: names from the registry (`onlineq.experiments.sweeps.registry`), or ``["all"]``
      (the paper's); the union of the cells they declare, without duplicates (Table 1 reuses
      Fig. 4's runs, Table 3 one of Fig. 5's, ...), each with at least the replicates its
      experiment asks for.
    - `quick`: the reduced experiments: their quick cells, `QUICK_TRIALS` trials, the T schedule
      scaled by the same factor. Only with `experiments`.
    - `seeds`: independent robots per cell (replicates), each with its own derived seed.
    - `experiment_seeds`: ``{experiment: replicates}`` instead of `seeds` for the cells of a
      named experiment (e.g. the paper's at ``seeds = 10`` beside ``{"robustness": 5}``); a cell
      that several experiments need gets the most any of them asks for. Only with
      `experiments`.
    - `world`: a named world preset (`onlineq.config.world_from`, e.g. ``"circle"``) used as
      every run's world; then `base` keeps the default world.
    """

    model_config = ConfigDict(extra="forbid", frozen=True, strict=True)
    name: str = Field(
        "sweep",
        min_length=1,
        max_length=200,
        description="a label: one line of letters, digits, spaces and . , _ + - = ( ) /",
    )
    base: TrainConfig = Field(default_factory=TrainConfig, description="settings of every run")
    grid: dict[str, list[Any]] | None = Field(None, description="field -> values to sweep")
    cells: list[dict[str, Any]] | None = Field(None, description="explicit cells to run")
    experiments: list[str] | None = Field(None, description="experiments by name")
    quick: bool = Field(False, description="reduced experiments (smoke tests)")
    seeds: int = Field(1, ge=1, le=10_000, description="independent robots per cell")
    experiment_seeds: dict[str, Annotated[int, Field(ge=1, le=10_000)]] = Field(
        default_factory=dict, description="experiment -> robots per cell, instead of seeds"
    )
    world: str | None = Field(None, min_length=1, description="named world preset of every run")

    @field_validator("name")
    @classmethod
    def _safe_name(cls, name: str) -> str:
        if not re.fullmatch(NAME_PATTERN, name):
            bad = next((c for c in name if not re.fullmatch(r"[A-Za-z0-9 ._,+=()/-]", c)), name[:1])
            raise ValueError(
                f"{bad!r} not allowed: a sweep name is one line of letters, digits, spaces and "
                ". , _ + - = ( ) /, not starting with a space"
            )
        return name

    @model_validator(mode="after")
    def _check(self) -> SweepConfig:
        given = [k for k in ("grid", "cells", "experiments") if getattr(self, k) is not None]
        if len(given) != 1:
            raise SweepConfigError("grid / cells / experiments: give exactly one of them")
        if self.quick and self.experiments is None:
            raise SweepConfigError("quick: only for experiments, not a grid or cells")
        if self.experiment_seeds and self.experiments is None:
            raise SweepConfigError("experiment_seeds: only for experiments, not a grid or cells")
        if self.world is not None:
            if self.base.world != WorldConfig():
                raise SweepConfigError("world: give a world preset or base.world, not both")
            try:
                world_from(self.world)
            except ValueError as e:
                raise SweepConfigError(f"world: {e}") from None
        if self.grid is not None:
            if not self.grid:
                raise SweepConfigError("grid: empty; give at least one field with values")
            for key, values in self.grid.items():
                _check_axis(key)
                if not values:
                    raise SweepConfigError(f"grid.{key}: empty list of values")
        elif self.cells is not None:
            if not self.cells:
                raise SweepConfigError("cells: empty; give at least one cell")
            for cell in self.cells:
                for key in cell:
                    _check_axis(key, where="cells")
        else:
            assert self.experiments is not None
            if not self.experiments:
                raise SweepConfigError("experiments: empty; name at least one (or 'all')")
            for name in self.experiments:
                if name != "all" and name not in REGISTRY:
                    raise SweepConfigError(
                        f"experiments: unknown experiment {name!r}; "
                        f"known: {', '.join(REGISTRY)} (or 'all')"
                    )
            listed = self.experiment_names
            for name in self.experiment_seeds:
                if name not in listed:
                    raise SweepConfigError(
                        f"experiment_seeds: {name!r} is not an experiment of this sweep; "
                        f"give one of {', '.join(listed)}"
                    )
        runs = self._count_runs()
        if runs > MAX_RUNS:  # checked before the runs are built: each costs ~20 KB
            raise SweepConfigError(
                f"{given[0]}: {runs} runs (cells x seeds); a sweep has at most {MAX_RUNS}: "
                "split it into several sweeps"
            )
        self.expand()  # every cell validates now, before anything runs
        return self

    def _count_runs(self) -> int:
        """The number of runs `expand` would give, without building them."""
        if self.grid is not None:
            return math.prod(len(v) for v in self.grid.values()) * self.seeds
        if self.cells is not None:
            return len(self.cells) * self.seeds
        return sum(seeds for _, seeds in self._cells_seeds())

    @property
    def experiment_names(self) -> list[str]:
        """The named experiments, with ``all`` expanded, in registry order."""
        if self.experiments is None:
            return []
        wanted = set(self.experiments)
        if "all" in wanted:
            wanted |= set(_paper_names())
        return [n for n in REGISTRY if n in wanted]

    def run_base(self) -> TrainConfig:
        """`base`, with the world preset and the quick reductions applied."""
        base = self.base
        if self.world is not None:
            base = base.model_copy(update={"world": world_from(self.world)})
        if not self.quick:
            return base
        scale = QUICK_TRIALS / base.trials
        return base.model_copy(
            update={"trials": QUICK_TRIALS, "t_trials": round(base.t_trials * scale)}
        )

    def _cells_seeds(self) -> list[tuple[dict[str, Any], int]]:
        """(cell, replicates) in run order, without duplicate cells."""
        if self.grid is not None:
            cells: list[dict[str, Any]] = [{}]
            for key in self.grid:
                cells = [{**c, key: v} for c in cells for v in self.grid[key]]
            return [(c, self.seeds) for c in cells]
        if self.cells is not None:
            return [(dict(c), self.seeds) for c in self.cells]
        out: dict[str, tuple[dict[str, Any], int]] = {}
        for name in self.experiment_names:
            exp = REGISTRY[name]
            wanted = self.experiment_seeds.get(name, self.seeds)
            for cell, least in exp.cell_seeds(self.quick):
                key = json.dumps(cell, sort_keys=True)
                seeds = max(wanted, least, out.get(key, (cell, 0))[1])
                out[key] = (out.get(key, (cell, 0))[0], seeds)
        return list(out.values())

    def seeds_raised(self) -> dict[str, tuple[int, int]]:
        """``{experiment: (asked, given)}`` for the experiments of `experiment_seeds` asked fewer
        replicates than their design needs for some cell; `given` is the most any of its cells
        needs (a design may need more for some cells: `Runs.more_seeds`), and each such cell gets
        its design's count instead (`expand`)."""
        out: dict[str, tuple[int, int]] = {}
        for name, asked in self.experiment_seeds.items():
            least = max((n for _, n in REGISTRY[name].cell_seeds(self.quick)), default=0)
            if least > asked:
                out[name] = (asked, least)
        return out

    def cells_to_run(self) -> list[dict[str, Any]]:
        """The cells (dicts of varying values, as given), in run order, without duplicates."""
        return [c for c, _ in self._cells_seeds()]

    def expand(self) -> list[RunSpec]:
        """The ordered run list: cells in order, replicates innermost."""
        base = self.run_base()
        where = "grid" if self.grid is not None else "cells" if self.cells else "experiments cell"
        runs: list[RunSpec] = []
        seen: dict[str, dict[str, Any]] = {}
        for raw, seeds in self._cells_seeds():
            cfg = _cell_config(base, raw, where)
            cell = _canonical_cell(cfg, raw)
            for rep in range(seeds):
                seed = derive_seed(base.seed, cell, rep)
                run_id = make_run_id(cell, rep)
                if run_id in seen:
                    if seen[run_id] == cell:
                        raise SweepConfigError(f"{where}: duplicate cell {cell}")
                    digest = hashlib.blake2b(
                        json.dumps(cell, sort_keys=True).encode(), digest_size=4
                    ).hexdigest()
                    run_id = f"{run_id}-{digest}"
                seen[run_id] = cell
                runs.append(
                    RunSpec(
                        run_id=run_id,
                        cell=cell,
                        replicate=rep,
                        seed=seed,
                        config=cfg.model_copy(update={"seed": seed}),
                    )
                )
        return runs

    def canonical(self) -> dict[str, Any]:
        """The config as JSON values (what the store's manifest records and compares)."""
        return self.model_dump(mode="json")
