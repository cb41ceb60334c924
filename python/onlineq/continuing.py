"""The continuing world of §7 (issue 12): learning with no trial end.

"On-line learning also has the advantage that it could be used in continuously operating systems
where no end of trial conditions occur" (§7). In the continuing world the robot reaches a goal, is
given a new goal in the same room and carries on (after `goals_per_room` goals it moves on to the
next room of the stream); after a crash, or `max_steps` steps without a goal or a crash (a
time-out), it is put back at a free pose (the next room's start, or a new pose in the same room).
The payoffs of §5.2 are given at the events (the goal payoff at a goal, the crash payoff at a
crash; a time-out pays 0 unless `timeout_payoff`), 0 on every other step. There is no trial end, so
the on-line learner's eligibility traces never reset, and backward replay cannot run at all.

`train` learns for a number of steps (Rust's `Agent::begin` once, then `Agent::step` for ever) and
`evaluate` runs a frozen agent on the same stream; both count goals, crashes and time-outs per
window of steps (1,000 by default). The rules are documented in `docs/world.md`.

>>> import onlineq
>>> from onlineq import continuing
>>> res = continuing.train(onlineq.TrainConfig(seed=1), steps=3000)
>>> res.goals_per_1000.shape
(3,)
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from . import _core
from .agent import Agent
from .config import TrainConfig, WorldConfig, world_from
from .training import _config as _train_config

__all__ = ["EVENTS", "ContinuingConfig", "ContinuingResult", "evaluate", "train"]

EVENTS = {0: "none", 1: "goal", 2: "crash", 3: "timeout"}
"""Event codes of a continuing step."""

_MAX_WINDOW = 2**32 - 1


class ContinuingConfig(BaseModel):
    """The rules of the continuing world (the room, robot and payoffs are the `WorldConfig`'s)."""

    model_config = ConfigDict(
        extra="forbid", frozen=True, validate_default=True, allow_inf_nan=False, strict=True
    )
    goals_per_room: int = Field(
        5, ge=1, le=1_000_000_000, description="goals reached in a room before the next room"
    )
    relocation: Literal["new_room", "same_room"] = Field(
        "new_room",
        description="after a crash or a time-out: the next room's start, or a new free pose in "
        "the same room",
    )
    timeout_payoff: bool = Field(
        False, description="a time-out pays §5.2's time-out payoff (else 0)"
    )

    def to_core_json(self) -> str:
        """The JSON the Rust core parses (`onlineq_core::world::ContinuingConfig`)."""
        return json.dumps(self.model_dump(mode="json"))


@dataclass
class ContinuingResult:
    """Event counts per window of a continuing run (arrays of one entry per window)."""

    window: int
    """Steps per window (the last window may be shorter, see `window_steps`)."""
    window_steps: np.ndarray
    """Steps in each window (uint32)."""
    goals: np.ndarray
    """Goals reached in each window (uint32)."""
    crashes: np.ndarray
    """Crashes in each window (uint32)."""
    timeouts: np.ndarray
    """Time-outs (`max_steps` steps without a goal or a crash) in each window (uint32)."""
    rooms: np.ndarray
    """Rooms entered in each window (uint32)."""
    payoff: np.ndarray
    """Sum of the payoffs received in each window (float64)."""
    updates: np.ndarray
    """Weight updates in each window (uint64; 0 for a frozen agent)."""
    temperature: np.ndarray
    """Temperature at each window's first step (float64)."""
    world: WorldConfig
    continuing: ContinuingConfig
    seed: int
    """Seed of the stream (rooms and placements)."""
    config: TrainConfig | None = None
    """The learner's config (None for a frozen agent)."""
    agent: Agent | None = None
    """The agent after learning (None for a frozen agent)."""
    wall_time: float = 0.0
    diverged_at: int | None = None
    """Step at the end of which a weight was NaN or inf (the run stopped there), else None."""
    completed: bool = True

    @property
    def steps(self) -> int:
        """Steps run."""
        return int(self.window_steps.sum(dtype=np.int64))

    def _per_1000(self, counts: np.ndarray) -> np.ndarray:
        return counts.astype(np.float64) * 1000.0 / np.maximum(self.window_steps, 1)

    @property
    def goals_per_1000(self) -> np.ndarray:
        """Goals per 1,000 steps in each window."""
        return self._per_1000(self.goals)

    @property
    def crashes_per_1000(self) -> np.ndarray:
        """Crashes per 1,000 steps in each window."""
        return self._per_1000(self.crashes)

    @property
    def timeouts_per_1000(self) -> np.ndarray:
        """Time-outs per 1,000 steps in each window."""
        return self._per_1000(self.timeouts)

    @property
    def total_updates(self) -> int:
        """All weight updates of the run."""
        return int(self.updates.sum(dtype=np.uint64))


def _check_count(name: str, value: Any, least: int, most: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise ValueError(f"{name} = {value!r}: must be an integer in [{least}, {most}]")
    if not least <= int(value) <= most:
        raise ValueError(f"{name} = {value}: must be in [{least}, {most}]")
    return int(value)


def _continuing(continuing: ContinuingConfig | dict[str, Any] | None) -> ContinuingConfig:
    if continuing is None:
        return ContinuingConfig()
    if isinstance(continuing, ContinuingConfig):
        return continuing
    if isinstance(continuing, dict):
        return ContinuingConfig.model_validate(continuing)
    raise TypeError(
        f"continuing: expected a ContinuingConfig or dict, got {type(continuing).__name__}"
    )


_FIELD_OF = {"steps": "window_steps"}
"""`ContinuingResult`'s name of a column of the core's window log where it is not the column's."""


def _result(
    out: dict[str, Any],
    window: int,
    world: WorldConfig,
    continuing: ContinuingConfig,
    seed: int,
    **extra: Any,
) -> ContinuingResult:
    columns = {_FIELD_OF.get(name, name): out[name] for name, _ in _core.WINDOW_LOG_COLUMNS}
    return ContinuingResult(
        window=window,
        **columns,
        world=world,
        continuing=continuing,
        seed=seed,
        **extra,
    )


def train(
    config: TrainConfig | dict[str, Any] | None = None,
    steps: int = 2_000_000,
    *,
    continuing: ContinuingConfig | dict[str, Any] | None = None,
    window: int = 1000,
    t_steps: int | None = None,
    progress: Callable[[int, int], None] | None = None,
    every: int = 100_000,
) -> ContinuingResult:
    """Trains an on-line learner for `steps` steps of the continuing world of `config.seed`.

    Args:
        config: the learner (rule, eta, lam, gamma, ...), the world, the seed and the temperatures
            `t_start`, `t_end`; its `trials`, `t_trials` and `bootstrap_timeout` are not used.
            The mode must be "online".
        steps: steps (actions) of the run.
        continuing: the continuing world's rules.
        window: steps per counting window.
        t_steps: steps over which T falls linearly from `t_start` to `t_end`; None = the same
            fraction of the run as the episodic schedule, ``round(steps * t_trials / trials)``.
        progress: called as ``progress(done, steps)`` every `every` steps, with the GIL held; if
            it raises (or on Ctrl-C), the run stops and the exception propagates.
    """
    cfg = _train_config(config)
    if cfg.mode != "online":
        raise ValueError(
            f"mode = {cfg.mode!r}: must be 'online' (the continuing world has no trial end, so "
            "backward replay cannot run)"
        )
    steps = _check_count("steps", steps, 1, 2**63 - 1)
    window = _check_count("window", window, 1, _MAX_WINDOW)
    every = _check_count("every", every, 1, 2**63 - 1)
    if t_steps is None:
        t_steps = round(steps * cfg.t_trials / cfg.trials)
    t_steps = _check_count("t_steps", t_steps, 0, 2**63 - 1)
    cont = _continuing(continuing)
    run = {"steps": steps, "window": window, "t_steps": t_steps, "continuing": cont.model_dump()}
    cb = None if progress is None else (lambda done: progress(done, steps))
    t0 = time.perf_counter()
    out = _core.train_continuing(cfg.to_core_json(), json.dumps(run), cb, every)
    wall = time.perf_counter() - t0
    return _result(
        out,
        window,
        cfg.world,
        cont,
        cfg.seed,
        config=cfg,
        agent=Agent._wrap(out["agent"]),
        wall_time=wall,
        diverged_at=out["diverged_at"],
        completed=out["completed"],
    )


def evaluate(
    agent: Agent,
    steps: int = 100_000,
    *,
    world: str | WorldConfig | dict[str, Any] | None = "paper",
    continuing: ContinuingConfig | dict[str, Any] | None = None,
    seed: int = 0,
    temperature: float = 0.0,
    window: int = 1000,
    max_steps: int | None = None,
) -> ContinuingResult:
    """Runs `agent` frozen (no learning) for `steps` steps of the continuing world of `seed` (the
    same rooms as `train` with that seed), at `temperature` (0 = greedy); `max_steps` replaces the
    world's time-out (steps without a goal or a crash before a relocation)."""
    steps = _check_count("steps", steps, 1, 2**63 - 1)
    window = _check_count("window", window, 1, _MAX_WINDOW)
    seed = _check_count("seed", seed, 0, 2**64 - 1)
    if not np.isfinite(temperature) or temperature < 0:
        raise ValueError(f"temperature = {temperature}: must be >= 0")
    w = world_from(world, max_steps)
    cont = _continuing(continuing)
    run = {"steps": steps, "window": window, "t_steps": 0, "continuing": cont.model_dump()}
    t0 = time.perf_counter()
    out = _core.evaluate_continuing(
        agent._core, w.to_core_json(), json.dumps(run), seed, float(temperature)
    )
    wall = time.perf_counter() - t0
    return _result(out, window, w, cont, seed, wall_time=wall)
