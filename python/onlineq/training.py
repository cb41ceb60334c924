"""`train(config) -> TrainResult`, `evaluate`, `trajectory`: plain functions over whole runs.

Each call crosses into Rust once; the trial loop, the world and the learner never leave it. The
same `train` is used by the CLI, the sweep runner and the Ray backend.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import _core
from .agent import Agent
from .config import TrainConfig, WorldConfig, world_from

__all__ = ["OUTCOMES", "EvalResult", "TrainResult", "evaluate", "train", "trajectory"]

OUTCOMES = {0: "running", 1: "goal", 2: "crash", 3: "timeout"}
"""Outcome codes of the per-trial logs."""


@dataclass
class TrainResult:
    """What one training run produced: per-trial arrays, the agent, totals."""

    config: TrainConfig
    payoff: np.ndarray
    """Final payoff of each trial (float64)."""
    outcome: np.ndarray
    """Outcome of each trial: 1 goal, 2 crash, 3 timeout (uint8)."""
    steps: np.ndarray
    """Actions taken in each trial (uint32)."""
    updates: np.ndarray
    """Weight updates applied in each trial (uint32)."""
    temperature: np.ndarray
    """Exploration parameter of each trial (float64): T (Boltzmann), or ε (ε-greedy)."""
    agent: Agent
    wall_time: float
    """Seconds spent in `train`."""
    diverged_at: int | None = None
    """Trial at which a weight became NaN or inf (training stopped there), else None."""
    completed: bool = True
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def trials(self) -> int:
        """Trials run."""
        return len(self.payoff)

    @property
    def total_updates(self) -> int:
        """All weight updates of the run."""
        return int(self.updates.sum(dtype=np.int64))

    @property
    def weights(self) -> dict[str, np.ndarray]:
        """Final weights (see `Agent.weights`)."""
        return self.agent.weights

    def final_payoff(self, last: int = 10_000) -> float:
        """Mean payoff over the last `last` trials (the paper's success measure, §5.3)."""
        if last < 1:
            raise ValueError(f"last = {last}: must be >= 1")
        return float(np.mean(self.payoff[-last:])) if self.trials else float("nan")

    def summary(self, last: int = 10_000) -> dict[str, Any]:
        """Totals as plain numbers."""
        tail = slice(-last, None)
        return {
            "trials": self.trials,
            "final_payoff": self.final_payoff(last),
            "goal_rate": float(np.mean(self.outcome[tail] == 1)) if self.trials else 0.0,
            "mean_steps": float(np.mean(self.steps[tail])) if self.trials else 0.0,
            "total_updates": self.total_updates,
            "wall_time": self.wall_time,
            "diverged_at": self.diverged_at,
        }


def train(
    config: TrainConfig | dict[str, Any] | None = None,
    progress: Callable[[int, int], None] | None = None,
    every: int = 1000,
) -> TrainResult:
    """Trains a robot for `config.trials` trials, each in a fresh room (§5.3).

    Args:
        config: a `TrainConfig` (or a dict validated into one). Defaults: the paper's setting.
        progress: called as ``progress(done, total)`` every `every` trials, with the GIL held.
            If it raises (or on Ctrl-C), training stops and the exception propagates.
        every: trials between progress calls.
    """
    cfg = _config(config)
    if every < 1:
        raise ValueError(f"every = {every}: must be >= 1")
    total = cfg.trials
    cb = None if progress is None else (lambda done: progress(done, total))
    t0 = time.perf_counter()
    out = _core.train(cfg.to_core_json(), cb, every)
    wall = time.perf_counter() - t0
    return TrainResult(
        config=cfg,
        payoff=out["payoff"],
        outcome=out["outcome"],
        steps=out["steps"],
        updates=out["updates"],
        temperature=out["temperature"],
        agent=Agent._wrap(out["agent"]),
        wall_time=wall,
        diverged_at=out["diverged_at"],
        completed=out["completed"],
    )


def _config(config: TrainConfig | dict[str, Any] | None) -> TrainConfig:
    if config is None:
        return TrainConfig()
    if isinstance(config, TrainConfig):
        return config
    if isinstance(config, dict):
        return TrainConfig.model_validate(config)
    raise TypeError(f"config: expected a TrainConfig or dict, got {type(config).__name__}")


@dataclass
class EvalResult:
    """Counts and per-room arrays of an evaluation without learning (Table 3)."""

    payoff: np.ndarray
    outcome: np.ndarray
    steps: np.ndarray
    max_steps: int
    temperature: float

    @property
    def rooms(self) -> int:
        """Rooms tested."""
        return len(self.payoff)

    @property
    def mean_payoff(self) -> float:
        """Average final payoff."""
        return float(np.mean(self.payoff))

    @property
    def goal(self) -> int:
        """Rooms where the robot reached the goal."""
        return int(np.sum(self.outcome == 1))

    @property
    def crash(self) -> int:
        """Rooms where it crashed."""
        return int(np.sum(self.outcome == 2))

    @property
    def timeout(self) -> int:
        """Rooms where it timed out ("safe" in Table 3)."""
        return int(np.sum(self.outcome == 3))


def evaluate(
    agent: Agent,
    rooms: int = 1000,
    max_steps: int | None = None,
    temperature: float = 0.0,
    world: str | WorldConfig | dict[str, Any] | None = "paper",
    seed: int = 0,
) -> EvalResult:
    """Tests `agent` without learning on `rooms` new rooms (stream "test-rooms" of `seed`).

    `temperature=0` is greedy ("none" in Table 3); `world` may be ``"circle"`` (Fig. 7, right).
    """
    if isinstance(rooms, bool) or not isinstance(rooms, int) or rooms < 1:
        raise ValueError(f"rooms = {rooms!r}: must be an integer >= 1")
    if not np.isfinite(temperature) or temperature < 0:
        raise ValueError(f"temperature = {temperature}: must be >= 0")
    w = world_from(world, max_steps)
    out = _core.evaluate(agent._core, w.to_core_json(), rooms, int(seed), float(temperature))
    return EvalResult(
        payoff=out["payoff"],
        outcome=out["outcome"],
        steps=out["steps"],
        max_steps=w.max_steps,
        temperature=float(temperature),
    )


def trajectory(
    agent: Agent,
    world: str | WorldConfig | dict[str, Any] | None = "paper",
    seed: int = 0,
    index: int = 0,
    temperature: float = 0.0,
    max_steps: int | None = 500,
) -> dict[str, Any]:
    """The robot's path in room `index` of the "test-rooms" stream (Fig. 7).

    Returns ``dict(room=..., poses=(n, 3) array of x, y, heading, outcome=int, payoff=float)``.
    """
    w = world_from(world, max_steps)
    room_json, poses, outcome, payoff = _core.trajectory(
        agent._core, w.to_core_json(), int(seed), int(index), float(temperature)
    )
    return {
        "room": json.loads(room_json),
        "poses": poses,
        "outcome": int(outcome),
        "payoff": float(payoff),
        "world": w,
    }
