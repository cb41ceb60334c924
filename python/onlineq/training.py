"""`train(config) -> TrainResult`, `evaluate`, `trajectory`: plain functions over whole runs.

Each call of `train` crosses into Rust once; the trial loop, the world and the learner never
leave it, except that between batches of trials the glue takes the GIL to check for Ctrl-C and to
hand the new trials to the `callback`. The same `train` is used by the CLI, the sweep runner and
the Ray backend. See docs/api.md.

>>> import onlineq
>>> seen = []
>>> res = onlineq.train(onlineq.TrainConfig(trials=50, seed=1),
...                     callback=lambda b: seen.append(len(b)) or b.done < 20, every=10)
>>> seen, res.trials, res.completed, res.stopped_by
([10, 10], 20, False, 'callback')
"""

from __future__ import annotations

import copy
import functools
import json
import math
import numbers
import os
import time
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal, TypeVar

import numpy as np

from . import _core
from .agent import Agent
from .agent_ref import as_agent, tested_world
from .config import MAX_TRIALS, Exploration, TrainConfig, WorldConfig, preset_name
from .outcome import Outcome
from .rooms import Room
from .summary import RunSummary, summarise_run

if TYPE_CHECKING:
    import gymnasium as gym

    from .tasks import Encoder

__all__ = [
    "MAX_EVAL_ROOMS",
    "MAX_EVERY",
    "Callback",
    "EvalResult",
    "TrainResult",
    "Trajectory",
    "TrialBatch",
    "evaluate",
    "train",
    "trajectory",
]

StoppedBy = Literal["callback", "interrupt"]
"""Why a run ended before its last trial: its callback returned False, or Ctrl-C."""

_STOPPED_BY: dict[str | None, StoppedBy | None] = {
    None: None,
    "callback": "callback",
    "interrupt": "interrupt",
}
"""The core's `stopped_by` values."""

_F = TypeVar("_F", bound=Callable[..., object])


def _positional_deprecated(*names: str) -> Callable[[_F], _F]:
    """Keyword-only arguments `names` that were positional before 1.0 may still be passed by
    position for one release, with a DeprecationWarning (the signature shown is the new one)."""

    def decorate(fn: _F) -> _F:
        @functools.wraps(fn)
        def call(*args: object, **kwargs: object) -> object:
            first, rest = args[:1], args[1:]
            if rest:
                if len(rest) > len(names):
                    raise TypeError(f"{fn.__name__}() takes 1 positional argument")
                given = names[: len(rest)]
                warnings.warn(
                    f"{fn.__name__}(): passing {', '.join(given)} by position is deprecated; "
                    "pass them by keyword",
                    DeprecationWarning,
                    stacklevel=2,
                )
                for name, value in zip(given, rest, strict=True):
                    if name in kwargs:
                        raise TypeError(f"{fn.__name__}() got multiple values for {name!r}")
                    kwargs[name] = value
            return fn(*first, **kwargs)

        return call  # type: ignore[return-value]

    return decorate


def _deprecated(old: str, new: str, stacklevel: int = 3) -> None:
    """Warns that `old` is deprecated (`stacklevel` 3: the caller of the function calling this;
    4 from inside a `_positional_deprecated` function)."""
    warnings.warn(f"{old} is deprecated: {new}", DeprecationWarning, stacklevel=stacklevel)


def __getattr__(name: str) -> object:
    if name == "OUTCOMES":  # the dict of outcome names before 1.0
        _deprecated("onlineq.training.OUTCOMES", "use onlineq.Outcome (Outcome(code).label)")
        return {o.value: o.label for o in Outcome}
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


MAX_EVERY = MAX_TRIALS
"""Largest `every` and `checkpoint_every` of `train` (`onlineq.config.MAX_TRIALS`: no run is
longer)."""
MAX_EVAL_ROOMS = 10_000_000
"""Most rooms one `evaluate` tests (its arrays: 13 bytes a room, 130 MB at most; issue 33:
``rooms=10**12`` was accepted and grew by 0.5 MB/s)."""


# --- training ------------------------------------------------------------------------------------
@dataclass(frozen=True)
class TrialBatch:
    """Trials ``start, start + 1, ..., done - 1`` of a run, as `train` hands them to its
    callback: the per-trial log's columns for those trials."""

    start: int
    """Index of the first trial of the batch."""
    payoff: np.ndarray
    """Final payoff of each trial (float64)."""
    outcome: np.ndarray
    """`Outcome` code of each trial (uint8)."""
    steps: np.ndarray
    """Actions taken in each trial (uint32)."""
    updates: np.ndarray
    """Weight updates applied in each trial (uint32)."""
    temperature: np.ndarray
    """Exploration parameter of each trial (float64): T, or ε when `exploration` is
    ``"epsilon"`` (the log's ``temperature`` column)."""
    exploration: Exploration
    """The run's exploration: ``"boltzmann"`` (T) or ``"epsilon"`` (ε-greedy)."""
    total: int
    """Trials the run is configured for."""

    def __len__(self) -> int:
        return len(self.payoff)

    @property
    def trial(self) -> np.ndarray:
        """Index of each trial (int64)."""
        return np.arange(self.start, self.done, dtype=np.int64)

    @property
    def done(self) -> int:
        """Trials run so far, this batch included."""
        return self.start + len(self)


Callback = Callable[[TrialBatch], bool | None]
"""`train`'s callback: returns False (any false value but None) to stop the run."""


@dataclass
class TrainResult:
    """What one training run produced: per-trial arrays, the agent, totals.

    A run stopped by its callback or by Ctrl-C keeps the trials it ran, with
    ``completed=False`` and `stopped_by` saying why.
    """

    config: TrainConfig
    payoff: np.ndarray
    """Final payoff of each trial (float64)."""
    outcome: np.ndarray
    """`Outcome` of each trial: 1 goal, 2 crash, 3 timeout (uint8)."""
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
    """False when the run was stopped (callback, Ctrl-C) before its last trial."""
    stopped_by: StoppedBy | None = None
    """``"callback"`` or ``"interrupt"`` when not `completed`, else None."""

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

    def mean_payoff(self, last: int) -> float:
        """Mean payoff over the last `last` trials (NaN if none ran). The paper's success
        measure is ``summary().final_payoff``, over the configured final window."""
        if isinstance(last, bool) or not isinstance(last, numbers.Integral) or last < 1:
            raise ValueError(f"last = {last!r}: must be an integer >= 1")
        return float(np.mean(self.payoff[-int(last) :])) if self.trials else float("nan")

    def final_payoff(self, last: int = 10_000) -> float:
        """Deprecated: `mean_payoff(last)` (any window) or ``summary().final_payoff`` (the final
        window of the run's configured trials)."""
        _deprecated(
            "TrainResult.final_payoff(last)",
            "use mean_payoff(last) for the last `last` trials, or summary().final_payoff for "
            "the final window (the last 10,000, or 20 % of a shorter run)",
        )
        return self.mean_payoff(last)

    def summary(self, last: int | None = None) -> RunSummary:
        """The run's measures (`onlineq.summary.RunSummary`: the store's ``summary.json``
        fields), over the final window of ``config.trials``. `last` is deprecated (it gave the
        window of the old dict)."""
        if last is not None:
            _deprecated("summary(last=...)", "the window is final_window(config.trials)")
        return summarise_run(self, self.config.trials)

    @property
    def extra(self) -> dict[str, object]:
        """Deprecated and always empty (it was never used)."""
        _deprecated("TrainResult.extra", "it was never filled; it goes in the next release")
        return {}


def _batch_callback(callback: Callback, cfg: TrainConfig) -> Callable[[_core._TrialBatch], bool]:
    """`callback` as the core calls it: a dict of arrays in, go on (True) or stop (False) out."""

    def call(d: _core._TrialBatch) -> bool:
        batch = TrialBatch(**d, exploration=cfg.exploration, total=cfg.trials)
        answer = callback(batch)
        return answer is None or bool(answer)

    return call


Checkpoint = Callable[["TrainResult"], object]
"""`train`'s checkpoint hook: receives the run so far (``completed=False, stopped_by=None``)."""


@_positional_deprecated("progress", "every")
def train(
    config: TrainConfig | Mapping[str, object] | None = None,
    *,
    callback: Callback | None = None,
    every: int = 1000,
    progress: Callable[[int, int], object] | None = None,
    resume: TrainResult | None = None,
    checkpoint: Checkpoint | None = None,
    checkpoint_every: int | None = None,
) -> TrainResult:
    """Trains a robot for `config.trials` trials, each in a fresh room (§5.3).

    Args:
        config: a `TrainConfig` (or a dict validated into one). Defaults: the paper's setting,
            or with `resume` that run's config.
        callback: called as ``callback(batch)`` with a `TrialBatch` of the new trials, every
            `every` trials and once at the end with the rest (so the batches cover the run
            exactly once), with the GIL held. Returning False stops the run: the result keeps
            the trials run, with ``completed=False, stopped_by="callback"``. Any other exception
            it raises stops the run and propagates.
        every: trials between callback calls.
        progress: deprecated: ``progress(done, total)``; use
            ``callback=lambda b: progress(b.done, b.total)``.
        resume: a `TrainResult` of this run that stopped before `config.trials` (Ctrl-C, a
            callback, a checkpoint, or a shorter run of the same config): the run continues
            from its agent at trial ``resume.trials``. The result is that of an uninterrupted run
            of `config.trials` trials, bit for bit (the log, the weights, the update count, the
            exploration stream); only `wall_time` adds up. Its config must equal `config` except
            for ``trials``. `resume` itself is not changed.
        checkpoint: called as ``checkpoint(result)`` with the run so far after every
            `checkpoint_every` trials (counted from trial 0; not after the last), e.g. to save
            it: a run killed between two checkpoints loses at most `checkpoint_every` trials.
        checkpoint_every: trials between checkpoints (with `checkpoint`).

    Ctrl-C (SIGINT) during the run, or a `KeyboardInterrupt` raised by the callback or the
    checkpoint, stops it within 100 trials and returns the partial result
    (``stopped_by="interrupt"``), not a traceback. The callback's batches also end where a
    checkpoint is taken.
    """
    if config is None and resume is not None:
        config = resume.config
    cfg = _config(config)
    if isinstance(every, bool) or not isinstance(every, int) or not 1 <= every <= MAX_EVERY:
        raise ValueError(f"every = {_short(every)}: must be an integer from 1 to {MAX_EVERY:,}")
    if progress is not None:
        _deprecated("train(progress=...)", "use callback=, which receives a TrialBatch", 4)
        if callback is not None:
            raise ValueError("callback, progress: give one (progress is deprecated)")
        report = progress

        def callback(b: TrialBatch) -> None:
            report(b.done, b.total)

    step = _checkpoint_every(checkpoint, checkpoint_every)
    if resume is not None:
        _check_resume(resume, cfg)
    hook = None if callback is None else _batch_callback(callback, cfg)
    return _Run(cfg, hook, every, resume).go(checkpoint, step)


def _checkpoint_every(checkpoint: Checkpoint | None, n: int | None) -> int | None:
    if n is None:
        if checkpoint is not None:
            raise ValueError("checkpoint_every: give it with checkpoint= (trials between two)")
        return None
    if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= MAX_EVERY:
        raise ValueError(
            f"checkpoint_every = {_short(n)}: must be an integer from 1 to {MAX_EVERY:,}"
        )
    if checkpoint is None:
        raise ValueError("checkpoint: give the function to call every checkpoint_every trials")
    return n


def _check_resume(resume: TrainResult, cfg: TrainConfig) -> None:
    """Refuses a `resume` that is not a run of `cfg` at a trial boundary it can go on from."""
    if not isinstance(resume, TrainResult):
        raise TypeError(f"resume: expected a TrainResult, got {type(resume).__name__}")
    same = resume.config.model_copy(update={"trials": cfg.trials})
    if same != cfg:
        old, new = same.model_dump(mode="json"), cfg.model_dump(mode="json")
        key = next(k for k in new if old[k] != new[k])
        raise ValueError(
            f"resume: a run of another config ({key}: {old[key]!r}, asked {new[key]!r}); only "
            "trials may change"
        )
    if resume.diverged_at is not None:
        raise ValueError(f"resume: the run diverged at trial {resume.diverged_at}; it cannot go on")
    if resume.trials > cfg.trials:
        raise ValueError(f"resume: holds {resume.trials} trials, more than trials = {cfg.trials}")
    if resume.agent.updates != resume.total_updates:
        raise ValueError(
            f"resume: its agent has {resume.agent.updates} updates, its log "
            f"{resume.total_updates}: not the agent of this log"
        )


class _Run:
    """One call of `train`: the core's run, in chunks between checkpoints, continuing from
    `resume` if given; the trials done so far are one list of the core's outputs."""

    def __init__(
        self,
        cfg: TrainConfig,
        hook: Callable[[_core._TrialBatch], bool] | None,
        every: int,
        resume: TrainResult | None,
    ) -> None:
        self.cfg, self.hook, self.every = cfg, hook, every
        self.resume = resume
        self.json = cfg.to_core_json()
        self.t0 = time.perf_counter()
        self.parts: list[_core._TrainOutput] = []

    @property
    def done(self) -> int:
        base = 0 if self.resume is None else self.resume.trials
        return base + sum(len(p["payoff"]) for p in self.parts)

    def _agent(self) -> _core.Agent | None:
        if self.parts:
            return self.parts[-1]["agent"]
        return None if self.resume is None else self.resume.agent._core

    def go(self, checkpoint: Checkpoint | None, step: int | None) -> TrainResult:
        stopped: str | None = None
        try:
            while self.done < self.cfg.trials:
                start = self.done
                end = (
                    self.cfg.trials
                    if step is None
                    else min(self.cfg.trials, (start // step + 1) * step)
                )
                agent = self._agent()
                if agent is None and end < self.cfg.trials:
                    agent = Agent.from_config(self.cfg)._core
                if agent is None:
                    out = _core.train(self.json, self.hook, self.every)
                else:
                    out = _core.train(self.json, self.hook, self.every, agent, start, end)
                self.parts = [*self.parts, out]  # one assignment: a Ctrl-C leaves it whole
                if not out["completed"] or out["diverged_at"] is not None:
                    stopped = out["stopped_by"]
                    break
                if checkpoint is not None and end < self.cfg.trials:
                    checkpoint(self.result(None))
        except KeyboardInterrupt:
            stopped = "interrupt"
        return self.result(stopped)

    def result(self, stopped: str | None) -> TrainResult:
        """The run so far (`stopped`: why it ended early, None if it goes on or completed)."""
        parts: list[Mapping[str, np.ndarray]] = [_EMPTY_LOG]
        if self.resume is not None:
            parts.append({k: getattr(self.resume, k) for k in _EMPTY_LOG})
        parts += [{k: p[k] for k in _EMPTY_LOG} for p in self.parts]
        agent = self._agent()
        if agent is None:  # nothing ran: a Ctrl-C before the first trial, or resumed at its end
            agent = Agent.from_config(self.cfg)._core
        elif not self.parts:
            agent = copy.copy(agent)  # the result never shares `resume`'s agent
        diverged = self.parts[-1]["diverged_at"] if self.parts else None
        # a diverged run is complete (it ran to its end), as it has always been
        completed = diverged is not None or (stopped is None and self.done == self.cfg.trials)
        previous = 0.0 if self.resume is None else self.resume.wall_time
        return TrainResult(
            config=self.cfg,
            **{k: np.concatenate([p[k] for p in parts]) for k in _EMPTY_LOG},
            agent=Agent._wrap(agent, self.cfg.world),
            wall_time=previous + time.perf_counter() - self.t0,
            diverged_at=diverged,
            completed=completed,
            stopped_by=None if completed else _STOPPED_BY[stopped],
        )


_EMPTY_LOG: dict[str, np.ndarray] = {
    name: np.zeros(0, dtype) for name, dtype in _core.TRIAL_LOG_COLUMNS
}
"""The per-trial arrays of a run (the core's output, `TrainResult`'s fields), with none yet: the
core's one list of the log's columns (`_core.TRIAL_LOG_COLUMNS`, from `TrialLog::columns`)."""


def _config(config: TrainConfig | Mapping[str, object] | None) -> TrainConfig:
    if config is None:
        return TrainConfig()
    if isinstance(config, TrainConfig):
        return config
    if isinstance(config, Mapping):
        return TrainConfig.model_validate(dict(config))
    raise TypeError(f"config: expected a TrainConfig or dict, got {type(config).__name__}")


# --- acting without learning ---------------------------------------------------------------------
WorldArg = str | WorldConfig | Mapping[str, object] | None
"""A world: a preset name (None is "paper"), a `WorldConfig`, or a dict of its fields."""


def _eval_policy(
    temperature: float | None, epsilon: float | None
) -> tuple[float | None, float | None]:
    """(temperature, epsilon) of an evaluation: at most one, each in range; neither is greedy
    (T = 0)."""
    for name, v, high in (("temperature", temperature, math.inf), ("epsilon", epsilon, 1.0)):
        if v is None:
            continue
        if isinstance(v, bool) or not isinstance(v, numbers.Real) or not 0 <= v <= high:
            bound = "a finite number >= 0" if name == "temperature" else "in [0, 1]"
            raise ValueError(f"{name} = {v!r}: must be {bound} (0 = greedy)")
        if not math.isfinite(v):
            raise ValueError(f"{name} = {v!r}: must be a finite number >= 0 (0 = greedy)")
    if temperature is not None and epsilon is not None:
        raise ValueError(
            "temperature, epsilon: give at most one (temperature for Boltzmann, eq. 15, epsilon "
            "for ε-greedy; neither is greedy)"
        )
    if epsilon is not None:
        return None, float(epsilon)
    return (0.0 if temperature is None else float(temperature)), None


def _check_seed(seed: int, name: str = "seed") -> None:
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or not 0 <= seed < 2**64:
        raise ValueError(f"{name} = {_short(seed)}: must be an integer in [0, 2**64)")


def _short(value: object) -> str:
    """A value for a message, at most 40 characters (an integer of 10**5 digits is not shown)."""
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) >= 10**30:
        return f"an integer of {len(str(abs(value)))} digits"
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


@dataclass
class EvalResult:
    """Counts and per-room arrays of an evaluation without learning (Table 3)."""

    payoff: np.ndarray
    """Final payoff per room (in a Gymnasium env: the episode's undiscounted return)."""
    outcome: np.ndarray
    """`Outcome` code per room (uint8); see `evaluate` for other Gymnasium envs."""
    steps: np.ndarray
    """Actions taken per room."""
    max_steps: int | None
    """The time-out (None for an env without a time limit)."""
    temperature: float | None
    """T of the evaluation (0.0 is greedy, "none" in Table 3); None under ε-greedy."""
    epsilon: float | None = None
    """ε of an ε-greedy evaluation, else None."""
    world: WorldConfig | None = None
    """The world tested in (None in a Gymnasium env)."""
    world_source: str = ""
    """Why that world: ``"given"`` (the `world` argument), ``"agent"`` (the agent's own, the
    world it was trained in: `Agent.world`) or ``"default"`` (the paper's: neither was known);
    ``"env"`` in a Gymnasium env."""

    @property
    def world_name(self) -> str:
        """The world's preset name (``"circle"``), ``"custom"`` for another world, or ``"env"``."""
        if self.world is None:
            return "env"
        return preset_name(self.world) or "custom"

    @property
    def rooms(self) -> int:
        """Rooms (episodes) tested."""
        return len(self.payoff)

    @property
    def mean_payoff(self) -> float:
        """Average final payoff."""
        return float(np.mean(self.payoff))

    @property
    def goal(self) -> int:
        """Rooms where the robot reached the goal."""
        return int(np.sum(self.outcome == Outcome.GOAL))

    @property
    def crash(self) -> int:
        """Rooms where it crashed."""
        return int(np.sum(self.outcome == Outcome.CRASH))

    @property
    def timeout(self) -> int:
        """Rooms where it timed out ("safe" in Table 3)."""
        return int(np.sum(self.outcome == Outcome.TIMEOUT))


@_positional_deprecated("rooms", "max_steps", "temperature", "world", "seed")
def evaluate(
    agent: Agent | str | os.PathLike[str],
    *,
    rooms: int | None = None,
    max_steps: int | None = None,
    temperature: float | None = None,
    epsilon: float | None = None,
    world: WorldArg = None,
    seed: int = 0,
    env: gym.Env[np.ndarray, np.int64] | None = None,
    episodes: int | None = None,
    encoder: Encoder | None = None,
) -> EvalResult:
    """Tests `agent` without learning: greedy, or at `temperature` (Boltzmann) or `epsilon`
    (ε-greedy), at most one of the two.

    `agent` is an `Agent` or the path of an agent file (`as_agent`).

    In the built-in world (no `env`): `rooms` new rooms (1000) of the stream "test-rooms" of
    `seed`, in `world` (``"circle"`` is Fig. 7, right; None: the agent's own, the world it was
    trained in, `Agent.world`, else "paper") with its time-out or `max_steps`; one crossing into
    Rust. The result names the world (`EvalResult.world`, `world_name`, `world_source`).

    In a Gymnasium env (``env=gym.make(...)``, any env with `Discrete` actions): `episodes`
    episodes, the first reset with `seed`, actions from `Agent.act` on a copy of the agent
    (its draws from stream "acting" of `seed`), observations through `encoder` (default: the
    agent's own, `Agent.for_env`, else `onlineq.tasks.encoder_for` the observation space),
    each episode at most `max_steps` steps (default: the env's time limit, else
    `onlineq.tasks.DEFAULT_EPISODE_STEPS`; a cut episode counts as truncated). `payoff` is
    each episode's return;
    `outcome` is ``info["outcome"]`` where the env reports an `Outcome` (onlineq's envs), else
    `Outcome.TIMEOUT` for a truncated episode and `Outcome.RUNNING` (0: not reported) for one
    that terminated.
    """
    agent = as_agent(agent)
    t, e = _eval_policy(temperature, epsilon)
    _check_seed(seed)
    if env is not None:
        if rooms is not None or world is not None:
            raise ValueError("rooms, world: for the built-in world; with env= give episodes=")
        return _evaluate_env(agent, env, episodes, t, e, seed, encoder, max_steps)
    if episodes is not None or encoder is not None:
        raise ValueError("episodes, encoder: apply with env=; the built-in world takes rooms=")
    n = 1000 if rooms is None else rooms
    if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= MAX_EVAL_ROOMS:
        raise ValueError(f"rooms = {_short(n)}: must be an integer from 1 to {MAX_EVAL_ROOMS:,}")
    w, source = tested_world(agent, world, max_steps)
    out = _core.evaluate(agent._core, w.to_core_json(), n, int(seed), t, e)
    return EvalResult(
        **{name: out[name] for name, _ in _core.EVAL_LOG_COLUMNS},
        max_steps=w.max_steps,
        temperature=t,
        epsilon=e,
        world=w,
        world_source=source,
    )


def _evaluate_env(
    agent: Agent,
    env: gym.Env[np.ndarray, np.int64],
    episodes: int | None,
    temperature: float | None,
    epsilon: float | None,
    seed: int,
    encoder: Encoder | None,
    max_steps: int | None,
) -> EvalResult:
    from .tasks import check_task, episode_cap, time_limit

    if isinstance(episodes, bool) or not isinstance(episodes, int) or episodes < 1:
        raise ValueError(f"episodes = {episodes!r}: must be an integer >= 1 (with env=)")
    cap = episode_cap(env, max_steps)
    enc = check_task(env, agent, encoder)
    actor = Agent._wrap(copy.copy(agent._core))
    actor._core.seed_acting(int(seed))
    start = int(getattr(env.action_space, "start", 0))
    payoff = np.zeros(episodes)
    outcome = np.zeros(episodes, dtype=np.uint8)
    steps = np.zeros(episodes, dtype=np.uint32)
    for k in range(episodes):
        obs, _ = env.reset(seed=int(seed) if k == 0 else None)
        while True:
            a = actor.act(enc(obs), temperature, epsilon=epsilon)
            obs, reward, terminated, truncated, info = env.step(np.int64(a + start))
            payoff[k] += float(reward)
            steps[k] += 1
            truncated = truncated or steps[k] == cap
            if terminated or truncated:
                reported = info.get("outcome")
                if isinstance(reported, Outcome):
                    outcome[k] = reported
                else:
                    outcome[k] = Outcome.TIMEOUT if truncated else Outcome.RUNNING
                break
    world = getattr(env.unwrapped, "world_config", None)
    limit = world.max_steps if world is not None else (cap if cap is not None else time_limit(env))
    return EvalResult(
        payoff=payoff,
        outcome=outcome,
        steps=steps,
        max_steps=limit,
        temperature=temperature,
        epsilon=epsilon,
        world_source="env",
    )


@dataclass
class Trajectory:
    """The robot's path in one room (Fig. 7): `room`, `poses` (n, 3) of x, y, heading (start
    included), how it ended, and the world it ran in."""

    room: Room
    poses: np.ndarray
    outcome: Outcome
    payoff: float
    world: WorldConfig

    def __getitem__(self, key: str) -> object:
        """Deprecated: `trajectory` returned a dict before 1.0; read the attributes."""
        _deprecated(f"trajectory(...)[{key!r}]", f"read the attribute .{key}")
        if key not in ("room", "poses", "outcome", "payoff", "world"):
            raise KeyError(key)
        return getattr(self, key)


@_positional_deprecated("world", "seed", "index", "temperature", "max_steps")
def trajectory(
    agent: Agent | str | os.PathLike[str],
    *,
    world: WorldArg = None,
    seed: int = 0,
    index: int = 0,
    temperature: float | None = None,
    epsilon: float | None = None,
    max_steps: int | None = 500,
) -> Trajectory:
    """The robot's path in room `index` of the "test-rooms" stream of `seed` (Fig. 7), greedy or
    at `temperature` or `epsilon` (at most one), with time-out `max_steps` (None: the world's),
    in `world` (None: the agent's own, `Agent.world`, else "paper"). `agent` is an `Agent` or
    the path of an agent file."""
    agent = as_agent(agent)
    t, e = _eval_policy(temperature, epsilon)
    _check_seed(seed)
    _check_seed(index, "index")
    w, _ = tested_world(agent, world, max_steps)
    room_json, poses, outcome, payoff = _core.trajectory(
        agent._core, w.to_core_json(), int(seed), int(index), t, e
    )
    return Trajectory(
        room=json.loads(room_json),
        poses=poses,
        outcome=Outcome(outcome),
        payoff=float(payoff),
        world=w,
    )
