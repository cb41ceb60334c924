"""A sweep: a typed, validated set of training runs, expanded into a deterministic run list.

A `SweepConfig` is either a **grid** (a `base` `TrainConfig` and, per field, the values to try) or
the paper's **experiments by name** (`figure_4` ... `figure_8`, `table_1` ... `table_3`, §5.3-§6).
It is validated once, when it is built, before anything runs or is written.

`SweepConfig.expand()` gives the ordered list of `RunSpec`s. Each run has

- a *cell*: the values that make it different from `base` (e.g. ``{"mode": "online", "rule":
  "mcql", "eta": 2.0, "lam": 0.25}``), and a *replicate* index ``0 .. seeds-1``;
- a stable, human-readable `run_id` made from them (``online-mcql-eta2-lam0.25-s0``);
- its own seed, `derive_seed(base.seed, cell, replicate)`: the first 63 bits of the BLAKE2b
  digest of the canonical JSON of ``{"base_seed", "cell", "replicate"}``. A run's seed depends on
  nothing but its own cell, so adding cells (or replicates) never changes an existing run.

# References
Rummery & Niranjan (1994), §5.2-§5.3 (the η × λ grids of Figs. 4-5), §5.4 (Table 3), §6.1 (Fig. 8).
"""

from __future__ import annotations

import hashlib
import json
import re
from collections.abc import Iterable
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from onlineq.config import TrainConfig

__all__ = [
    "EXPERIMENTS",
    "FIG8_CELL",
    "FULL_TRIALS",
    "PAPER_ETAS",
    "PAPER_LAMS",
    "QUICK_ETAS",
    "QUICK_LAMS",
    "QUICK_TRIALS",
    "RULES",
    "TABLE3_CELL",
    "RunSpec",
    "SweepConfig",
    "SweepConfigError",
    "derive_seed",
    "make_run_id",
    "paper_cells",
]

EXPERIMENTS: tuple[str, ...] = (
    "figure_4",
    "figure_5",
    "table_1",
    "table_2",
    "figure_6",
    "table_3",
    "figure_7",
    "figure_8",
)
"""The paper's experiments, in the order of the paper."""

RULES: tuple[str, ...] = ("standard", "qlambda", "mcql")
"""The three update rules, in the order of Tables 1 and 2."""

PAPER_ETAS: tuple[float, ...] = (0.1, 0.5, 1.0, 2.0, 3.0, 4.0)
"""η values of the contour plots of Figs. 4-6 (§5.3)."""
PAPER_LAMS: tuple[float, ...] = (0.0, 0.25, 0.5, 0.75, 0.85, 1.0)
"""λ values of the contour plots of Figs. 4-6 (§5.3)."""
QUICK_ETAS: tuple[float, ...] = (0.5, 2.0, 4.0)
"""η values of the `quick` 3 × 3 sub-grid."""
QUICK_LAMS: tuple[float, ...] = (0.0, 0.5, 1.0)
"""λ values of the `quick` 3 × 3 sub-grid."""
FULL_TRIALS = 50_000
"""Trials per robot in the paper (§5.3)."""
QUICK_TRIALS = 300
"""Trials per robot in `quick` mode (the T schedule is scaled down in proportion)."""

TABLE3_CELL: dict[str, Any] = {"mode": "online", "rule": "mcql", "eta": 2.0, "lam": 0.25}
"""The robot of Table 3 and Fig. 7 (§5.4): on-line MCQ-L, η = 2.0, λ = 0.25."""
FIG8_CELL: dict[str, Any] = {"mode": "online", "rule": "mcql", "eta": 1.0, "lam": 0.5}
"""The robots of Fig. 8 (§6.1): MCQ-L, η = 1.0, λ = 0.5 (on-line: the paper's preferred mode),
with the base γ = 0.99 and with γ = 1.0 (the latter's cell adds ``"gamma": 1.0``)."""

_LEAD = ("mode", "rule", "architecture")
"""Fields whose values lead a run id, bare (``online-mcql-...``)."""
_FORBIDDEN_AXES = {"seed": "use `seeds` (replicates); run seeds are derived from the base seed"}
_ID_RE = re.compile(r"[^A-Za-z0-9._+-]")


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


def _check_axis(key: str) -> None:
    if key in _FORBIDDEN_AXES:
        raise SweepConfigError(f"grid.{key}: not a grid axis ({_FORBIDDEN_AXES[key]})")
    head, _, rest = key.partition(".")
    fields = TrainConfig.model_fields
    if head not in fields or (head == "world") != bool(rest):
        allowed = sorted(f for f in fields if f not in _FORBIDDEN_AXES and f != "world")
        raise SweepConfigError(
            f"grid.{key}: unknown field; allowed: {', '.join(allowed)}, or world.<field>"
        )
    if rest:
        from onlineq.config import WorldConfig

        if "." in rest or rest not in WorldConfig.model_fields:
            raise SweepConfigError(
                f"grid.{key}: unknown field; world fields: {', '.join(WorldConfig.model_fields)}"
            )


def _cell_config(base: TrainConfig, cell: dict[str, Any], where: str) -> TrainConfig:
    try:
        return TrainConfig.model_validate(_apply(base.model_dump(mode="json"), cell))
    except ValidationError as e:
        msgs = "; ".join(
            f"{'.'.join(str(p) for p in err['loc'])}: {err['msg']}" for err in e.errors()
        )
        raise SweepConfigError(f"{where} = {cell}: {msgs}") from None


def _canonical_cell(cfg: TrainConfig, keys: Iterable[str]) -> dict[str, Any]:
    dumped = cfg.model_dump(mode="json")
    cell = {}
    for key in keys:
        value: Any = dumped
        for p in key.split("."):
            value = value[p]
        cell[key] = value
    return cell


def paper_cells(experiment: str, quick: bool = False) -> list[dict[str, Any]]:
    """The cells an experiment needs (before replicates), in a fixed order.

    Figures 4 and 5 (and Tables 1, 2, Fig. 6 which are read from them) are the η × λ grid for
    each rule, replay and on-line; Table 3 / Fig. 7 need `TABLE3_CELL`; Fig. 8 `FIG8_CELL` with
    γ = 0.99 (the base) and γ = 1.0.
    """
    etas, lams = (QUICK_ETAS, QUICK_LAMS) if quick else (PAPER_ETAS, PAPER_LAMS)

    def grid(mode: str) -> list[dict[str, Any]]:
        return [
            {"mode": mode, "rule": rule, "eta": eta, "lam": lam}
            for rule in RULES
            for lam in lams
            for eta in etas
        ]

    if experiment in ("figure_4", "table_1"):
        return grid("replay")
    if experiment in ("figure_5", "table_2", "figure_6"):
        return grid("online")
    if experiment in ("table_3", "figure_7"):
        return [dict(TABLE3_CELL)]
    if experiment == "figure_8":
        return [dict(FIG8_CELL), {**FIG8_CELL, "gamma": 1.0}]
    raise SweepConfigError(
        f"experiments: unknown experiment {experiment!r}; known: {', '.join(EXPERIMENTS)}"
    )


class SweepConfig(BaseModel):
    """A sweep: a grid over `TrainConfig` fields, or the paper's experiments by name.

    Exactly one of `grid` and `experiments` is given.

    - `grid`: ``{field: [values, ...]}``; the runs are the Cartesian product in the given order
      (the first key varies slowest). Fields are `TrainConfig` fields, or ``world.<field>``;
      ``seed`` is not an axis (use `seeds`).
    - `experiments`: names from `EXPERIMENTS` (or ``["all"]``); the union of the runs they need,
      without duplicates (Table 1 reuses Fig. 4's runs, Table 3 one of Fig. 5's, ...).
    - `quick`: the reduced paper experiments: the 3 × 3 sub-grid, `QUICK_TRIALS` trials, the T
      schedule scaled by the same factor. Only with `experiments`.
    - `seeds`: independent robots per cell (replicates), each with its own derived seed.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)
    name: str = Field("sweep", min_length=1, max_length=200, description="a label")
    base: TrainConfig = Field(default_factory=TrainConfig, description="settings of every run")
    grid: dict[str, list[Any]] | None = Field(None, description="field -> values to sweep")
    experiments: list[str] | None = Field(None, description="the paper's experiments by name")
    quick: bool = Field(False, description="reduced paper experiments (smoke tests)")
    seeds: int = Field(1, ge=1, le=10_000, description="independent robots per cell")

    @model_validator(mode="after")
    def _check(self) -> SweepConfig:
        if (self.grid is None) == (self.experiments is None):
            raise SweepConfigError("grid / experiments: give exactly one of them")
        if self.grid is not None:
            if self.quick:
                raise SweepConfigError("quick: only for the paper's experiments, not a grid")
            if not self.grid:
                raise SweepConfigError("grid: empty; give at least one field with values")
            for key, values in self.grid.items():
                _check_axis(key)
                if not values:
                    raise SweepConfigError(f"grid.{key}: empty list of values")
        else:
            assert self.experiments is not None
            if not self.experiments:
                raise SweepConfigError("experiments: empty; name at least one (or 'all')")
            for name in self.experiments:
                if name != "all" and name not in EXPERIMENTS:
                    raise SweepConfigError(
                        f"experiments: unknown experiment {name!r}; "
                        f"known: {', '.join(EXPERIMENTS)} (or 'all')"
                    )
        self.expand()  # every cell validates now, before anything runs
        return self

    @property
    def experiment_names(self) -> list[str]:
        """The named experiments, with ``all`` expanded, in the paper's order."""
        if self.experiments is None:
            return []
        if "all" in self.experiments:
            return list(EXPERIMENTS)
        return [e for e in EXPERIMENTS if e in self.experiments]

    def run_base(self) -> TrainConfig:
        """`base`, with the quick reductions applied when `quick`."""
        if not self.quick:
            return self.base
        scale = QUICK_TRIALS / self.base.trials
        return self.base.model_copy(
            update={"trials": QUICK_TRIALS, "t_trials": round(self.base.t_trials * scale)}
        )

    def cells(self) -> list[dict[str, Any]]:
        """The cells (dicts of varying values, as given), in run order, without duplicates."""
        if self.grid is not None:
            keys = list(self.grid)
            cells: list[dict[str, Any]] = [{}]
            for key in keys:
                cells = [{**c, key: v} for c in cells for v in self.grid[key]]
            return cells
        out: list[dict[str, Any]] = []
        for name in self.experiment_names:
            for cell in paper_cells(name, self.quick):
                if cell not in out:
                    out.append(cell)
        return out

    def expand(self) -> list[RunSpec]:
        """The ordered run list: cells in order, replicates innermost."""
        base = self.run_base()
        runs: list[RunSpec] = []
        seen: dict[str, dict[str, Any]] = {}
        for raw in self.cells():
            where = "grid" if self.grid is not None else "experiments cell"
            cfg = _cell_config(base, raw, where)
            cell = _canonical_cell(cfg, raw)
            for rep in range(self.seeds):
                seed = derive_seed(base.seed, cell, rep)
                run_id = make_run_id(cell, rep)
                if run_id in seen:
                    if seen[run_id] == cell:
                        raise SweepConfigError(f"grid: duplicate cell {cell}")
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
