"""A learner sized for any Gymnasium task: `Agent.for_env(env, ...)` (`choose`).

The default `Agent` is the paper's robot learner (26 inputs, 6 actions, a sigmoid output: Q in
(0, 1), the robot's payoffs). On another task it must be sized by hand, and even sized it fits
badly: a `Box` observation fed as it is, a sigmoid that cannot reach a return above 1 (issue 32:
CartPole's mean return fell from 23.8 to 21.5). `choose` chooses from the env's spaces:

- **`Discrete(n)` observations**: one-hot (`OneHot`) into a linear net without bias, a linear
  output and zero initial weights: Q is exactly a table (docs/algorithms.md); η = 0.5, λ = 0.
- **`Box` observations**: coarse coding (`CoarseCoding`, the paper's §5.2 coding) with
  `UNITS` sigmoid units per dimension, centres evenly spread over its range and scales of half
  their spacing, into a linear net with a linear output (returns are unbounded) and zero initial
  weights, with ObGD steps (η = 1: each step bounded, Elsayed et al. 2024), λ = 0.8 and
  γ = 0.95. A dimension's range is the range seen in `PROBE_STEPS` steps of random actions in a
  fresh copy of the env (``gym.make`` of its spec; the env passed in is not touched), within
  its bounds where they are finite; where the env has no spec to copy, its finite bounds, else
  ±`FALLBACK_RANGE`.
- **actions**: `Discrete` only (the learners choose among n actions).

Every learner field can still be given (``Agent.for_env(env, rule="expected", lam=0.9)``) and
overrides the choice. The encoder is kept with the agent (`Agent.encoder`): `run_episodes` and
`evaluate(env=...)` use it when given none. Episodes of a task with no time limit are bounded by
`onlineq.tasks.DEFAULT_EPISODE_STEPS` steps unless told otherwise (`run_episodes`'s
``episode_steps``).

# References
Rummery & Niranjan (1994), §5.2 (coarse coding of the sensors); Elsayed, Vasan & Mahmood
(2024) (ObGD).
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from .tasks import CoarseCoding, OneHot

__all__ = ["FALLBACK_RANGE", "PROBE_STEPS", "PROBE_WIDEN", "UNITS", "box_coding", "choose"]

UNITS = 9
"""Sigmoid units per `Box` dimension."""
PROBE_STEPS = 2000
"""Steps of random actions that measure the range of a `Box` dimension without finite bounds."""
PROBE_WIDEN = 1.0
"""Factor the measured range is widened by about its middle (1: as seen; on CartPole-v1 2
learned less, docs/algorithms.md)."""
FALLBACK_RANGE = 3.0
"""Half-range of a dimension with infinite bounds where the env has no spec to copy."""
MAX_FINITE = 1e6
"""A bound above this (in magnitude) counts as infinite (float32's max stands for 'none')."""

TABLE: dict[str, object] = {
    "architecture": "linear",
    "output": "linear",
    "bias": False,
    "init_range": 0.0,
    "eta": 0.5,
    "lam": 0.0,
}
"""The learner's fields for `Discrete` observations (a table)."""
CODED: dict[str, object] = {
    "architecture": "linear",
    "output": "linear",
    "init_range": 0.0,
    "step_size": "obgd",
    "eta": 1.0,
    "lam": 0.8,
    "gamma": 0.95,
}
"""The learner's fields for coarse-coded `Box` observations."""


def _probe(env: gym.Env[Any, Any], seed: int) -> np.ndarray | None:
    """Observations of `PROBE_STEPS` random steps in a fresh copy of `env`, or None."""
    if env.spec is None:
        return None
    try:
        probe = gym.make(env.spec)
    except Exception:
        return None
    try:
        probe.action_space.seed(seed)
        obs, _ = probe.reset(seed=seed)
        seen = [np.asarray(obs, dtype=np.float64).ravel()]
        for _ in range(PROBE_STEPS):
            obs, _, terminated, truncated, _ = probe.step(probe.action_space.sample())
            seen.append(np.asarray(obs, dtype=np.float64).ravel())
            if terminated or truncated:
                obs, _ = probe.reset()
        return np.array(seen)
    finally:
        probe.close()


def box_coding(env: gym.Env[Any, Any], seed: int = 0, units: int = UNITS) -> CoarseCoding:
    """The coarse coding of `env`'s `Box` observations (see the module)."""
    space = env.observation_space
    assert isinstance(space, spaces.Box)
    low = np.asarray(space.low, dtype=np.float64).ravel()
    high = np.asarray(space.high, dtype=np.float64).ravel()
    finite = np.isfinite(low) & np.isfinite(high) & (np.abs(low) < MAX_FINITE)
    finite &= np.abs(high) < MAX_FINITE
    seen = _probe(env, seed)
    if seen is not None:
        mid = (seen.max(axis=0) + seen.min(axis=0)) / 2
        half = np.maximum((seen.max(axis=0) - seen.min(axis=0)) / 2 * PROBE_WIDEN, 1e-3)
        low = np.where(finite, np.maximum(low, mid - half), mid - half)
        high = np.where(finite, np.minimum(high, mid + half), mid + half)
    else:
        low = np.where(finite, low, -FALLBACK_RANGE)
        high = np.where(finite, high, FALLBACK_RANGE)
    centres = [list(np.linspace(lo, hi, units)) for lo, hi in zip(low, high, strict=True)]
    scales = [(hi - lo) / (units - 1) / 2 for lo, hi in zip(low, high, strict=True)]
    return CoarseCoding(centres, scales)


def choose(
    env: gym.Env[Any, Any], seed: int = 0
) -> tuple[OneHot | CoarseCoding, dict[str, object]]:
    """(the encoder, the learner's fields) for `env` (see the module); `Agent.for_env` builds
    the agent from them, `n_inputs` and `n_actions` from the encoder and the action space."""
    if not isinstance(env.action_space, spaces.Discrete):
        raise ValueError(f"action space {env.action_space}: the learners need Discrete actions")
    space = env.observation_space
    if isinstance(space, spaces.Discrete):
        encoder: OneHot | CoarseCoding = OneHot(int(space.n), int(space.start))
        fields = TABLE
    elif isinstance(space, spaces.Box):
        encoder, fields = box_coding(env, seed), CODED
    else:
        raise ValueError(f"observation space {space}: only Discrete and Box are encoded")
    return encoder, {
        **fields,
        "n_inputs": encoder.size,
        "n_actions": int(env.action_space.n),
    }
