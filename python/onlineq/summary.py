"""`RunSummary`: the measures of one training run, defined once.

One model, built by one function (`summarise_run`), is what `TrainResult.summary()` returns, what
the results store writes into each run's ``summary.json``
(`onlineq.experiments.sweeps.job.summarise` adds the run's ids, config and version), what
``onlineq train`` writes beside its agent, and the summary columns of `onlineq.results.load`.

Two payoff measures, named apart:

- ``final_payoff`` (here and in the store): the mean payoff over the run's *final window*,
  ``final_window(trials)`` of the configured trials: the last 10,000 trials, or the last 20 % of
  a run shorter than 50,000 (§5.3's measure, scaled down for short runs);
- `TrainResult.mean_payoff(last)`: the mean payoff over the last `last` trials, any `last`.

>>> import onlineq
>>> s = onlineq.train(onlineq.TrainConfig(trials=50, seed=1)).summary()
>>> s.final_window, s.goals + s.crashes + s.timeouts
(10, 50)
"""

from __future__ import annotations

import warnings
from typing import Literal, Protocol

import numpy as np
from pydantic import BaseModel, ConfigDict

from .outcome import Outcome
from .paper_data import SUCCESS_THRESHOLD

__all__ = ["RunLog", "RunSummary", "final_window", "summarise_run"]

FINAL_TRIALS = 10_000
"""The paper's final window: "the last 10,000 trials" (§5.3)."""


def final_window(trials: int) -> int:
    """Trials the final measures average over: 10,000, or 20 % of the trials below 50,000."""
    return min(FINAL_TRIALS, max(1, trials // 5))


class RunLog(Protocol):
    """What a run summary is made from: a run's per-trial log and totals (a `TrainResult`)."""

    @property
    def payoff(self) -> np.ndarray: ...
    @property
    def outcome(self) -> np.ndarray: ...
    @property
    def steps(self) -> np.ndarray: ...
    @property
    def updates(self) -> np.ndarray: ...
    @property
    def wall_time(self) -> float: ...
    @property
    def diverged_at(self) -> int | None: ...


class RunSummary(BaseModel):
    """The measures of one run (the fields of a store's ``summary.json`` after its ids)."""

    model_config = ConfigDict(extra="forbid", frozen=True, use_attribute_docstrings=True)

    status: Literal["ok", "diverged"]
    """``"diverged"`` if a weight became NaN or inf (a diverged run is complete, kept, never
    successful)."""
    trials: int
    """Trials run."""
    final_window: int
    """Trials the final measures are taken over: ``final_window(configured trials)``."""
    final_payoff: float | None
    """Mean payoff over the final window (§5.3); None for a diverged run."""
    successful: bool
    """``final_payoff > SUCCESS_THRESHOLD`` (0.95, §5.3)."""
    final_trial_length: float | None
    """Mean steps of the *goal* trials within the final window (Tables 1-2's "average number of
    steps required to find the goal by the end"); None if there are none."""
    final_steps: float | None
    """Mean steps of all trials within the final window."""
    goals: int
    """Goal trials, over all trials."""
    crashes: int
    """Crashed trials, over all trials."""
    timeouts: int
    """Timed-out trials, over all trials."""
    goals_final: int
    """Goal trials within the final window."""
    crashes_final: int
    """Crashed trials within the final window."""
    timeouts_final: int
    """Timed-out trials within the final window."""
    total_updates: int
    """Weight updates of the run."""
    wall_time: float
    """Seconds spent in `train`."""
    diverged_at: int | None
    """Trial at which the weights diverged (training stopped there), else None."""

    def __getitem__(self, key: str) -> object:
        """Deprecated: `TrainResult.summary()` returned a dict before 1.0; read the fields."""
        warnings.warn(
            f"summary[{key!r}] is deprecated: RunSummary is a model, read summary.{key} "
            "(goal_rate is goals_final / final_window, mean_steps is final_steps)",
            DeprecationWarning,
            stacklevel=2,
        )
        if key == "goal_rate":
            return self.goals_final / min(self.final_window, self.trials) if self.trials else 0.0
        if key == "mean_steps":
            return self.final_steps if self.final_steps is not None else 0.0
        if key not in type(self).model_fields:
            raise KeyError(key)
        return getattr(self, key)


def _mean(x: np.ndarray) -> float | None:
    return float(np.mean(x)) if len(x) else None


def summarise_run(run: RunLog, trials: int) -> RunSummary:
    """The summary of a run whose config asked for `trials` trials (which sets the final
    window; `run` may hold fewer, if it diverged or was stopped)."""
    payoff = np.asarray(run.payoff, dtype=np.float64)
    outcome = np.asarray(run.outcome, dtype=np.uint8)
    steps = np.asarray(run.steps, dtype=np.uint32)
    updates = np.asarray(run.updates, dtype=np.uint32)
    n = len(payoff)
    window = final_window(trials)
    tail = slice(max(0, n - window), n)
    diverged_at = None if run.diverged_at is None else int(run.diverged_at)
    final_payoff = None if diverged_at is not None else _mean(payoff[tail])
    goal_tail = steps[tail][outcome[tail] == Outcome.GOAL]

    def count(o: Outcome, part: slice = slice(None)) -> int:
        return int(np.sum(outcome[part] == o))

    return RunSummary(
        status="diverged" if diverged_at is not None else "ok",
        trials=n,
        final_window=window,
        final_payoff=final_payoff,
        successful=final_payoff is not None and final_payoff > SUCCESS_THRESHOLD,
        final_trial_length=_mean(goal_tail.astype(np.float64)),
        final_steps=_mean(steps[tail].astype(np.float64)),
        goals=count(Outcome.GOAL),
        crashes=count(Outcome.CRASH),
        timeouts=count(Outcome.TIMEOUT),
        goals_final=count(Outcome.GOAL, tail),
        crashes_final=count(Outcome.CRASH, tail),
        timeouts_final=count(Outcome.TIMEOUT, tail),
        total_updates=int(updates.sum(dtype=np.int64)),
        wall_time=float(run.wall_time),
        diverged_at=diverged_at,
    )
