"""The learners on any Gymnasium task: observation encoders and an episode driver.

An `Agent` sees a flat float vector and chooses among `n_actions` discrete actions. `encoder_for`
turns a Gymnasium observation space into such vectors: `Discrete(n)` observations one-hot
(`OneHot`), `Box` observations as they are (`Identity`) or spread over sigmoid units as the paper
codes its sensors (`CoarseCoding`, §5.2). `run_episodes` drives the agent through
`begin`/`step`/`end` for a number of episodes and returns each episode's return and length.

Examples:
    >>> import gymnasium as gym, onlineq
    >>> from onlineq.tasks import encoder_for, run_episodes
    >>> env = gym.make("CliffWalking-v1")
    >>> enc = encoder_for(env.observation_space)
    >>> agent = onlineq.Agent(rule="mcql", eta=0.5, lam=0.0, gamma=1.0, n_inputs=enc.size,
    ...     n_actions=4, architecture="linear", output="linear", bias=False, init_range=0.0)
    >>> log = run_episodes(env, agent, episodes=3, epsilon=0.1, encoder=enc, seed=0)
    >>> log.returns.shape, bool(log.lengths.min() >= 13)
    ((3,), True)

Episode ends: `terminated` is a terminal state (the trial ends with Q = 0 beyond it, Fig. 1 step 4
with the terminal value); `truncated` (a time limit) ends the trial with the payoff alone, or, with
``bootstrap_timeout=True``, bootstraps from the last observation (`Agent.end(r, obs, ...)`).

References
----------
Rummery & Niranjan (1994), §4 (Figs. 1, 2: the step order `run_episodes` follows), §5.2 (coarse
coding); docs/algorithms.md (the options for tasks other than the robot's).
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from . import _core

if TYPE_CHECKING:
    from .agent import Agent

__all__ = [
    "DEFAULT_EPISODE_STEPS",
    "CoarseCoding",
    "Encoder",
    "Episodes",
    "Identity",
    "OneHot",
    "Schedule",
    "check_task",
    "encoder_for",
    "episode_cap",
    "linear_schedule",
    "run_episodes",
    "time_limit",
]

Schedule = float | Callable[[int], float]
"""An exploration parameter: a constant, or a function of the episode index (0, 1, ...)."""


class Encoder(Protocol):
    """Turns one observation into the agent's input vector (float64, length `size`)."""

    size: int

    def __call__(self, obs: Any) -> np.ndarray: ...


@dataclass(frozen=True)
class OneHot:
    """A `Discrete(n)` observation s as the one-hot vector e_{s − start} of length n: with a
    linear, bias-free network and a linear output, Q is then exactly a table."""

    size: int
    start: int = 0

    def __call__(self, obs: Any) -> np.ndarray:
        s = int(obs) - self.start
        if not 0 <= s < self.size:
            raise ValueError(
                f"obs = {obs!r}: must be in {self.start}..{self.start + self.size - 1}"
            )
        x = np.zeros(self.size)
        x[s] = 1.0
        return x


@dataclass(frozen=True)
class Identity:
    """A `Box` observation as it is, flattened to float64."""

    size: int

    def __call__(self, obs: Any) -> np.ndarray:
        x = np.asarray(obs, dtype=np.float64).ravel()
        if x.shape != (self.size,):
            raise ValueError(f"obs: {x.size} values, expected {self.size}")
        return x


@dataclass(frozen=True)
class CoarseCoding:
    """A `Box` observation spread over sigmoid units, as the paper codes its sensors (§5.2):
    dimension d feeds one unit per centre c of ``centres[d]``, with value f((v_d − c) / s) for its
    scale s (``scales[d]``; one per centre, or one for all the dimension's centres), f the
    logistic sigmoid. Every unit is in (0, 1). A negative scale turns a unit the other way (the
    paper's range units, which rise as the range falls, have s = −c · ratio)."""

    centres: tuple[tuple[float, ...], ...]
    scales: tuple[tuple[float, ...], ...]

    def __init__(
        self, centres: Sequence[Sequence[float]], scales: Sequence[float | Sequence[float]]
    ) -> None:
        if len(centres) != len(scales):
            raise ValueError(
                f"scales: {len(scales)} entries for {len(centres)} dimensions (one per dimension)"
            )
        cs, ss = [], []
        for d, (c, s) in enumerate(zip(centres, scales, strict=True)):
            c_d = tuple(float(v) for v in c)
            s_d = tuple(float(v) for v in s) if isinstance(s, Sequence) else (float(s),) * len(c_d)
            if not c_d or len(s_d) != len(c_d):
                raise ValueError(f"centres[{d}]/scales[{d}]: one scale per centre, at least one")
            if not all(np.isfinite(c_d)) or not all(np.isfinite(s_d)) or 0.0 in s_d:
                raise ValueError(f"centres[{d}]/scales[{d}]: finite, and every scale non-zero")
            cs.append(c_d)
            ss.append(s_d)
        object.__setattr__(self, "centres", tuple(cs))
        object.__setattr__(self, "scales", tuple(ss))

    @property
    def size(self) -> int:
        """Number of units (inputs of the network)."""
        return sum(len(c) for c in self.centres)

    def __call__(self, obs: Any) -> np.ndarray:
        v = np.asarray(obs, dtype=np.float64).ravel()
        if v.shape != (len(self.centres),):
            raise ValueError(f"obs: {v.size} values, expected {len(self.centres)}")
        z = np.concatenate(
            [
                (v[d] - np.asarray(c)) / np.asarray(s)
                for d, (c, s) in enumerate(zip(self.centres, self.scales, strict=True))
            ]
        )
        return 1.0 / (1.0 + np.exp(-z))


def encoder_for(
    space: spaces.Space[Any],
    centres: Sequence[Sequence[float]] | None = None,
    scales: Sequence[float | Sequence[float]] | None = None,
) -> OneHot | Identity | CoarseCoding:
    """The encoder of an observation space: one-hot for `Discrete`, the values as they are for
    `Box`, or (`Box` with `centres` and `scales`) the coarse coding of `CoarseCoding`."""
    if isinstance(space, spaces.Discrete):
        if centres is not None or scales is not None:
            raise ValueError("centres/scales: a Discrete space is coded one-hot")
        return OneHot(int(space.n), int(space.start))
    if isinstance(space, spaces.Box):
        if (centres is None) != (scales is None):
            raise ValueError("centres, scales: give both (coarse coding) or neither (as they are)")
        if centres is None:
            return Identity(int(np.prod(space.shape)))
        coding = CoarseCoding(centres, scales or [])
        if len(coding.centres) != int(np.prod(space.shape)):
            raise ValueError(
                f"centres: {len(coding.centres)} dimensions for a Box of shape {space.shape}"
            )
        return coding
    raise ValueError(f"observation space {space}: only Discrete and Box observations are encoded")


def linear_schedule(start: float, end: float, episodes: int) -> Callable[[int], float]:
    """start moving linearly to end over `episodes` episodes, then end (§5.2's shape: the core's
    one linear schedule, `_core.linear_schedule`)."""
    if episodes < 0:
        raise ValueError(f"episodes = {episodes}: must be >= 0")

    def value(k: int) -> float:
        return _core.linear_schedule(start, end, episodes, k)

    return value


def check_task(env: gym.Env[Any, Any], agent: Agent, encoder: Encoder | None = None) -> Encoder:
    """The encoder for driving `agent` in `env` (`encoder`, or `encoder_for` the observation
    space), after checking that the actions are `Discrete` and as many as the agent's and that
    the encoder gives the agent's number of inputs. With no `encoder` the agent's own
    (`Agent.encoder`, of `Agent.for_env`) is used, else `encoder_for`'s, with a `UserWarning`
    where that does not fit the agent (`Box` values fed as they are; a sigmoid output, which
    bounds Q to (0, 1), outside the robot's world)."""
    if not isinstance(env.action_space, spaces.Discrete):
        raise ValueError(f"action space {env.action_space}: the learners need Discrete actions")
    if int(env.action_space.n) != agent.n_actions:
        raise ValueError(
            f"action space: {env.action_space.n} actions, the agent has {agent.n_actions}"
        )
    if encoder is not None:
        enc: Encoder = encoder
    elif agent.encoder is not None:
        enc = agent.encoder
    else:
        enc = encoder_for(env.observation_space)
        _warn_unfit(env, agent, enc)
    if enc.size != agent.config["n_inputs"]:
        raise ValueError(
            f"encoder: {enc.size} inputs, the agent has n_inputs = {agent.config['n_inputs']}"
        )
    return enc


def _warn_unfit(env: gym.Env[Any, Any], agent: Agent, enc: Encoder) -> None:
    """A `UserWarning` where the default encoder or the agent's output does not fit `env`."""
    robot = getattr(env.unwrapped, "world_config", None) is not None
    unfit = []
    if isinstance(enc, Identity) and not robot:
        unfit.append(
            "the Box observations go in as they are (no coding: a linear net on raw values "
            "learns little)"
        )
    if agent.config["output"] == "sigmoid" and not robot:
        unfit.append("the sigmoid output bounds Q to (0, 1), below most tasks' returns")
    if unfit:
        warnings.warn(
            "; ".join(unfit) + ". Agent.for_env(env) sizes a learner for the task (an encoder "
            "and a linear output); or give encoder= and output='linear'",
            UserWarning,
            stacklevel=3,
        )


DEFAULT_EPISODE_STEPS = 1000
"""Steps after which an episode of a task with no time limit of its own (no `TimeLimit`
wrapper, no ``max_episode_steps`` in its spec: CliffWalking) ends as truncated, unless
``episode_steps`` says otherwise (issue 32: a CliffWalking episode ran 200,000 steps)."""


def time_limit(env: gym.Env[Any, Any]) -> int | None:
    """The env's own time limit: its `TimeLimit` wrapper's, else its spec's
    ``max_episode_steps``, else None."""
    e: Any = env
    while isinstance(e, gym.Wrapper):
        if isinstance(e, gym.wrappers.TimeLimit):
            return int(e._max_episode_steps)
        e = e.env
    limit = getattr(env.spec, "max_episode_steps", None)
    return int(limit) if limit is not None else None


def episode_cap(env: gym.Env[Any, Any], episode_steps: int | None) -> int | None:
    """The bound on one episode's steps: `episode_steps` if given, else None where the env has
    a time limit of its own (`time_limit`), else `DEFAULT_EPISODE_STEPS`."""
    if episode_steps is not None:
        if (
            isinstance(episode_steps, bool)
            or not isinstance(episode_steps, int)
            or episode_steps < 1
        ):
            raise ValueError(f"episode_steps = {episode_steps!r}: must be an integer >= 1")
        return episode_steps
    return None if time_limit(env) is not None else DEFAULT_EPISODE_STEPS


@dataclass
class Episodes:
    """What `run_episodes` measured, one entry per episode."""

    returns: np.ndarray
    """Undiscounted sum of the rewards (float64)."""
    lengths: np.ndarray
    """Actions taken (int64)."""
    truncated: np.ndarray
    """True where a time limit cut the episode off before a terminal state (bool)."""


def run_episodes(
    env: gym.Env[Any, Any],
    agent: Agent,
    episodes: int,
    *,
    temperature: Schedule | None = None,
    epsilon: Schedule | None = None,
    encoder: Encoder | None = None,
    bootstrap_timeout: bool = False,
    seed: int | None = None,
    max_steps: int | None = None,
    episode_steps: int | None = None,
) -> Episodes:
    """Runs `episodes` episodes of `env`, `agent` learning on-line (or replaying at each end).

    Exactly one of `temperature` (Boltzmann, eq. 15) or `epsilon` (ε-greedy), each a constant or
    a function of the episode index. The reward of each step is the payoff of the transition
    (`Agent.step`); `terminated` ends the trial at a terminal state, `truncated` with the payoff
    alone unless `bootstrap_timeout`. `seed` seeds the environment at its first reset (the
    agent's own streams come from its seed). `max_steps` bounds the steps of all the episodes
    together: the episode in progress when it is reached ends there as if truncated, and no
    further episode starts (the result then has fewer than `episodes` entries); a task without
    a time limit can otherwise loop for as long as a poor policy lasts. `episode_steps` bounds
    each episode (it ends there as truncated): if None, the env's own time limit, or
    `DEFAULT_EPISODE_STEPS` (1,000) for an env without one (`episode_cap`). With no `encoder`,
    the agent's (`Agent.for_env`), else `encoder_for`'s (`check_task`).
    """
    if (temperature is None) == (epsilon is None):
        raise ValueError("temperature, epsilon: give exactly one (a constant or a schedule)")
    if isinstance(episodes, bool) or not isinstance(episodes, int) or episodes < 0:
        raise ValueError(f"episodes = {episodes!r}: must be an integer >= 0")
    if max_steps is not None and (
        isinstance(max_steps, bool) or not isinstance(max_steps, int) or max_steps < 1
    ):
        raise ValueError(f"max_steps = {max_steps!r}: must be an integer >= 1 (or None)")
    budget = max_steps if max_steps is not None else -1
    cap = episode_cap(env, episode_steps)
    enc = check_task(env, agent, encoder)
    name, schedule = (
        ("temperature", temperature) if temperature is not None else ("epsilon", epsilon)
    )
    assert schedule is not None
    start = int(env.action_space.start)
    returns = np.zeros(episodes)
    lengths = np.zeros(episodes, dtype=np.int64)
    cut = np.zeros(episodes, dtype=bool)
    run = episodes
    for k in range(episodes):
        if budget == 0:  # max_steps reached: no episode starts
            run = k
            break
        policy = {name: float(schedule(k) if callable(schedule) else schedule)}
        obs, _ = env.reset(seed=seed if k == 0 else None)
        a = agent.begin(enc(obs), **policy)  # Fig. 1/2 steps 1-6 at t = 0
        while True:
            obs, reward, terminated, truncated, _ = env.step(a + start)
            r = float(reward)
            returns[k] += r
            lengths[k] += 1
            budget -= 1
            if terminated:
                agent.end(r)  # terminal state: Q = 0 beyond it
                break
            if truncated or budget == 0 or lengths[k] == cap:
                cut[k] = True
                if bootstrap_timeout:
                    agent.end(r, enc(obs), **policy)
                else:
                    agent.end(r)
                break
            a = agent.step(r, enc(obs), **policy)  # Fig. 1/2 steps 3-7
    return Episodes(returns=returns[:run], lengths=lengths[:run], truncated=cut[:run])
