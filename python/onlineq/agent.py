"""The step-level learner API: drive a Rust learner from your own loop, or act without learning.

>>> import numpy as np, onlineq
>>> agent = onlineq.Agent(rule="mcql", mode="online", eta=1.0, lam=0.5, seed=0)
>>> a = agent.begin(np.zeros(26), temperature=0.05)
>>> agent.end(1.0)
>>> agent.updates
1
>>> eg = onlineq.Agent(rule="expected", seed=0)
>>> eg.begin(np.zeros(26), epsilon=0.1) in range(6)
True
>>> agent.act(np.zeros(26)) == int(np.argmax(agent.q_values(np.zeros(26))))  # greedy
True
>>> action, state = agent.predict(np.zeros(26))  # Stable-Baselines3's shape
>>> int(action) in range(6), state
(True, None)
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any, TypedDict, get_args

import numpy as np

from . import _core, config
from .agent_file import AGENT_FORMATS_READ, agent_file, read_run
from .atomic import atomic_write

__all__ = ["AGENT_FORMAT", "AGENT_FORMATS_READ", "RULES", "Agent", "AgentConfigDict", "read_run"]

AGENT_FORMAT = 2
"""Version of the agent file format written (an .npz of plain arrays: no pickle, no code on
load). Format 2 adds the optional ``run`` record (`read_run`); format 1 files have none."""

RULES: tuple[str, ...] = get_args(config.Rule)
MODES: tuple[str, ...] = get_args(config.Mode)
ARCHITECTURES: tuple[str, ...] = get_args(config.Architecture)
OUTPUTS: tuple[str, ...] = get_args(config.Output)
STEP_SIZES: tuple[str, ...] = get_args(config.StepSize)
PREV_QS: tuple[str, ...] = get_args(config.PrevQ)
REPLAY_TARGETS: tuple[str, ...] = get_args(config.ReplayTargets)
_NAMED = {
    "rule": RULES,
    "mode": MODES,
    "architecture": ARCHITECTURES,
    "output": OUTPUTS,
    "step_size": STEP_SIZES,
    "prev_q": PREV_QS,
    "replay_targets": REPLAY_TARGETS,
}
"""The fields whose values are names, and the names allowed (case-insensitive)."""

PREDICT_TEMPERATURE: float = config.TrainConfig.model_fields["t_end"].default
"""T of `Agent.predict(..., deterministic=False)` unless a policy is given: the schedule's final
temperature (0.01, §5.2; Table 3's exploring test)."""


class AgentConfigDict(TypedDict):
    """An agent's configuration (`Agent.config`): the core's `AgentConfig` as a dict."""

    rule: config.Rule
    mode: config.Mode
    architecture: config.Architecture
    eta: float
    lam: float
    gamma: float
    n_inputs: int
    n_hidden: int
    n_actions: int
    init_range: float
    output: config.Output
    bias: bool
    momentum: float
    step_size: config.StepSize
    kappa: float
    prev_q: config.PrevQ
    replay_targets: config.ReplayTargets


def _shapes(cfg: AgentConfigDict) -> dict[str, tuple[int, ...]]:
    """The weight blocks of a config, in flat order (absent blocks omitted: `linear` has no
    hidden layer, `bias=False` no biases)."""
    a, h, i = cfg["n_actions"], cfg["n_hidden"], cfg["n_inputs"]
    arch = cfg["architecture"]
    if arch == "linear":
        shapes = {"w_out": (a, i), "b_out": (a,)}
    elif arch == "shared":
        shapes = {"w_hidden": (h, i), "b_hidden": (h,), "w_out": (a, h), "b_out": (a,)}
    else:
        shapes = {"w_hidden": (a, h, i), "b_hidden": (a, h), "w_out": (a, h), "b_out": (a,)}
    if not cfg.get("bias", True):
        shapes = {k: v for k, v in shapes.items() if not k.startswith("b_")}
    return shapes


class Agent:
    """A connectionist Q-learner: one update rule in one mode (§3, §4).

    Args:
        rule: ``"standard"`` (eq. 5, λ cut on exploratory actions), ``"mcql"`` (eq. 9, SARSA(λ)),
            ``"qlambda"`` (Peng's Q(λ), eq. 12) or ``"expected"`` (Expected SARSA(λ)).
        mode: ``"online"`` (Fig. 1 / Fig. 2) or ``"replay"`` (Lin's backward replay, eqs. 6-7).
        eta: learning rate η > 0.
        lam: TD parameter λ ∈ [0, 1].
        gamma: discount γ ∈ [0, 1].
        n_inputs: inputs of the network (26 in the paper, §5.2).
        n_actions: actions, one output each (6 in the paper).
        n_hidden: hidden units per network (3 in the paper).
        architecture: ``"separate"`` (one net per action, the paper's), ``"shared"`` or
            ``"linear"`` (no hidden layer; `n_hidden` is ignored).
        init_range: initial weights are U(-init_range, init_range), from the seed's "weights"
            stream (0 allowed: all weights 0).
        seed: seeds the "weights" and "exploration" streams.
        output: the output unit, ``"sigmoid"`` (the paper's, Q in (0, 1)) or ``"linear"``.
        bias: whether every unit has a bias.
        momentum: μ ∈ [0, 1) of the replayed updates (§6.2; replay only, 0 = eq. 6 as printed).
        step_size: ``"fixed"`` (η) or ``"obgd"`` (Elsayed et al. 2024; on-line standard, mcql and
            expected only).
        kappa: κ > 0 of the ObGD step.
        prev_q: ``"selection"`` (Fig. 1/2 step 4 as printed) or ``"updated"`` (on-line only).
        replay_targets: ``"current"`` or ``"frozen"`` weights for eq. 7's values (replay only).

    Names are case-insensitive, as in `TrainConfig` (``rule="MCQL"`` is ``rule="mcql"``); the
    types are `TrainConfig`'s. `Agent.from_config` builds the agent a `TrainConfig` trains. See
    docs/algorithms.md and docs/api.md.
    """

    def __init__(
        self,
        rule: config.Rule = "mcql",
        mode: config.Mode = "online",
        eta: float = 1.0,
        lam: float = 0.5,
        gamma: float = 0.99,
        n_inputs: int = 26,
        n_actions: int = 6,
        n_hidden: int = 3,
        architecture: config.Architecture = "separate",
        init_range: float = 0.1,
        seed: int = 0,
        *,
        output: config.Output = "sigmoid",
        bias: bool = True,
        momentum: float = 0.0,
        step_size: config.StepSize = "fixed",
        kappa: float = config.DEFAULT_KAPPA,
        prev_q: config.PrevQ = "selection",
        replay_targets: config.ReplayTargets = "current",
    ) -> None:
        cfg: dict[str, Any] = {
            "rule": rule,
            "mode": mode,
            "architecture": architecture,
            "eta": eta,
            "lam": lam,
            "gamma": gamma,
            "n_inputs": n_inputs,
            "n_hidden": n_hidden,
            "n_actions": n_actions,
            "init_range": init_range,
            "output": output,
            "bias": bias,
            "momentum": momentum,
            "step_size": step_size,
            "kappa": kappa,
            "prev_q": prev_q,
            "replay_targets": replay_targets,
        }
        _check_seed(seed)
        for field, allowed in _NAMED.items():
            cfg[field] = _named(field, cfg[field], allowed)
        if not isinstance(bias, (bool, np.bool_)):
            raise ValueError(f"bias = {bias!r}: must be True or False")
        cfg["bias"] = bool(bias)
        if isinstance(momentum, (int, float)) and not isinstance(momentum, bool):
            config.check_learner_options(
                cfg["rule"],
                cfg["mode"],
                momentum,
                cfg["step_size"],
                cfg["prev_q"],
                cfg["replay_targets"],
            )
        self._core = _core.Agent(json.dumps(cfg), int(seed))

    @classmethod
    def from_config(cls, train_config: config.TrainConfig) -> Agent:
        """The agent `onlineq.train(train_config)` starts from: its learner fields, the world's
        input count, one output per action, and its seed (same initial weights, same
        exploration stream)."""
        c = train_config
        return cls(
            rule=c.rule,
            mode=c.mode,
            eta=c.eta,
            lam=c.lam,
            gamma=c.gamma,
            n_inputs=c.world.n_inputs,
            n_actions=_core.N_ACTIONS,
            n_hidden=c.n_hidden,
            architecture=c.architecture,
            init_range=c.init_range,
            seed=c.seed,
            output=c.output,
            bias=c.bias,
            momentum=c.momentum,
            step_size=c.step_size,
            kappa=c.kappa,
            prev_q=c.prev_q,
            replay_targets=c.replay_targets,
        )

    @classmethod
    def _wrap(cls, core: _core.Agent) -> Agent:
        self = cls.__new__(cls)
        self._core = core
        return self

    # --- configuration -----------------------------------------------------------------------
    @property
    def config(self) -> AgentConfigDict:
        """The learner's configuration (rule, mode, η, λ, γ, shape, options)."""
        cfg: AgentConfigDict = json.loads(self._core.config_json())
        return cfg

    @property
    def n_actions(self) -> int:
        """Number of actions |A|."""
        return int(self.config["n_actions"])

    @property
    def updates(self) -> int:
        """Weight updates applied so far."""
        return int(self._core.updates)

    @property
    def in_trial(self) -> bool:
        """True between `begin` and `end`."""
        return bool(self._core.in_trial)

    # --- weights -------------------------------------------------------------------------------
    @property
    def weights(self) -> dict[str, np.ndarray]:
        """Copies of the weights: w_hidden (A,H,I), b_hidden (A,H), w_out (A,H), b_out (A,) for
        separate nets; (H,I), (H,), (A,H), (A,) shared; w_out (A,I), b_out (A,) linear. Without
        biases the b_ blocks are absent."""
        flat = self._core.params()
        out, k = {}, 0
        for key, shape in _shapes(self.config).items():
            n = int(np.prod(shape))
            out[key] = flat[k : k + n].reshape(shape).copy()
            k += n
        return out

    def set_weights(self, weights: dict[str, np.ndarray]) -> None:
        """Replaces the weights (same layout as `weights`); checks every key and shape."""
        shapes = _shapes(self.config)
        unknown = set(weights) - set(shapes)
        if unknown:
            raise ValueError(f"weights: unknown keys {sorted(unknown)}; expected {list(shapes)}")
        parts = []
        for key, shape in shapes.items():
            if key not in weights:
                raise ValueError(f"weights: missing key {key!r}")
            arr = np.asarray(weights[key], dtype=np.float64)
            if arr.shape != shape:
                raise ValueError(f"weights[{key!r}]: shape {arr.shape}, expected {shape}")
            parts.append(arr.ravel())
        self._core.set_params(np.ascontiguousarray(np.concatenate(parts)))

    # --- acting and learning ---------------------------------------------------------------------
    def q_values(self, obs: np.ndarray) -> np.ndarray:
        """Q(x, a) for every action a, shape (A,)."""
        return self._core.q_values(_obs(obs))

    def act(
        self, obs: np.ndarray, temperature: float | None = None, *, epsilon: float | None = None
    ) -> int:
        """An action for state `obs`, without learning: greedy (the default, T = 0), or drawn at
        `temperature` (Boltzmann, eq. 15) or `epsilon` (ε-greedy), at most one of the two.

        No update, no trial state: `begin`/`step`/`end`, the weights, the update count and the
        learner's "exploration" stream are untouched; the draws come from the agent's own
        "acting" stream (of its seed; of seed 0 for a loaded agent).
        """
        t, e = _policy(temperature, epsilon)
        return int(self._core.act(_obs(obs), t, e))

    def predict(
        self,
        observation: np.ndarray,
        state: tuple[np.ndarray, ...] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = True,
        *,
        temperature: float | None = None,
        epsilon: float | None = None,
    ) -> tuple[np.ndarray, None]:
        """Stable-Baselines3's `predict`: ``(action, None)`` for one observation (a 0-d int64
        array) or a batch of them (shape (n, n_inputs): actions of shape (n,)), without learning.

        `deterministic=True` is greedy; `deterministic=False` draws at `temperature` or
        `epsilon` if given, else at T = 0.01 (the final temperature of §5.2's schedule). `state`
        and `episode_start` are accepted for SB3's loops and ignored (the agent has no memory).
        """
        if deterministic and (temperature is not None or epsilon is not None):
            raise ValueError(
                "temperature, epsilon: apply with deterministic=False (deterministic=True is "
                "greedy)"
            )
        if not deterministic and temperature is None and epsilon is None:
            temperature = PREDICT_TEMPERATURE
        obs = np.asarray(observation, dtype=np.float64)
        if obs.ndim == 2:
            actions = [self.act(row, temperature, epsilon=epsilon) for row in obs]
            return np.asarray(actions, dtype=np.int64), None
        return np.asarray(self.act(obs, temperature, epsilon=epsilon), dtype=np.int64), None

    def begin(
        self,
        obs: np.ndarray,
        temperature: float | None = None,
        action: int | None = None,
        *,
        epsilon: float | None = None,
    ) -> int:
        """First state of a trial; returns a_0, drawn at `temperature` (Boltzmann, eq. 15) or
        `epsilon` (ε-greedy), exactly one of the two, or the forced `action` (then neither is
        needed, except by rule "expected", whose π comes from the policy given).

        There is no default policy: the policy a learner follows is part of what it learns
        (MCQ-L learns the values of the policy it follows, Fig. 1 step 3), so leaving it out is
        an error. `act` and `evaluate`, which do not learn, default to greedy."""
        t, e = _policy(temperature, epsilon)
        return int(self._core.begin(_obs(obs), t, _act(action), e))

    def step(
        self,
        reward: float,
        obs: np.ndarray,
        temperature: float | None = None,
        action: int | None = None,
        *,
        epsilon: float | None = None,
    ) -> int:
        """Non-terminal transition (payoff `reward`, next state `obs`); returns the next action,
        selected as in `begin`."""
        t, e = _policy(temperature, epsilon)
        return int(self._core.step(float(reward), _obs(obs), t, _act(action), e))

    def end(
        self,
        reward: float,
        bootstrap_obs: np.ndarray | None = None,
        temperature: float | None = None,
        *,
        epsilon: float | None = None,
    ) -> None:
        """Terminal transition with payoff `reward` (Q = 0 beyond it, unless `bootstrap_obs`:
        then V(bootstrap_obs) under the policy `temperature` or `epsilon`, which rules "mcql"
        and "expected" need)."""
        boot = None if bootstrap_obs is None else _obs(bootstrap_obs)
        t, e = _policy(temperature, epsilon)
        self._core.end(float(reward), boot, t, e)

    # --- files ---------------------------------------------------------------------------------
    def save(
        self, path: str | os.PathLike[str], *, run: Mapping[str, object] | None = None
    ) -> Path:
        """Writes weights + config + exploration state + update count to an .npz file,
        atomically: all a learner carries from one trial to the next.

        `run` (optional, JSON values) records the training run the agent is part of, e.g.
        ``{"trials": 1200, "config": train_config.model_dump(mode="json")}`` (what `onlineq
        train` writes, so a run can be continued from its agent file); `read_run` reads it.
        """
        path = Path(path)
        meta = {
            "format": AGENT_FORMAT,
            "kind": "onlineq-agent",
            "config": self.config,
            "rng": json.loads(self._core.rng_json()),
            "updates": self.updates,
            "run": None if run is None else dict(run),
        }
        params = self._core.params()

        def write(tmp: Path) -> None:
            with open(tmp, "wb") as f:  # a handle: np.savez would append ".npz" to a name
                np.savez(f, meta=np.array(json.dumps(meta)), params=params)

        atomic_write(path, write)
        return path

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> Agent:
        """Reads an agent file written by `save` (never runs code: no pickle).

        Only a regular file is read, and the sizes its members declare are checked before any of
        them is read (`_npz`), so neither a FIFO nor a zip bomb gets far.
        """
        with agent_file(path) as (npz, meta):  # the one parser (`onlineq.agent_file`)
            core = _core.Agent(json.dumps(meta.config), 0)  # validates the config
            params = npz.params(len(core.params()))
            core.set_params(params)  # checks the length against the architecture
            core.set_rng_json(json.dumps(meta.rng))
            core.set_updates(meta.updates)
        return cls._wrap(core)

    def __repr__(self) -> str:
        c = self.config
        return (
            f"Agent(rule={c['rule']!r}, mode={c['mode']!r}, eta={c['eta']}, lam={c['lam']}, "
            f"gamma={c['gamma']}, shape={c['n_inputs']}-{c['n_hidden']}-{c['n_actions']}, "
            f"architecture={c['architecture']!r}, output={c['output']!r}, bias={c['bias']}, "
            f"updates={self.updates})"
        )


def _named(field: str, value: object, allowed: tuple[str, ...]) -> str:
    """A name field, lower-cased, or a ValueError listing the allowed names."""
    v = value.lower() if isinstance(value, str) else value
    if v not in allowed:
        raise ValueError(f"{field} = {value!r}: expected one of {', '.join(allowed)}")
    return str(v)


def _number(field: str, value: float | None) -> float | None:
    if value is None:
        return None
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.number)):
        raise ValueError(f"{field} = {value!r}: must be a number")
    return float(value)


def _policy(temperature: float | None, epsilon: float | None) -> tuple[float | None, float | None]:
    """The (temperature, epsilon) pair of a call, as floats; the core checks ranges and that at
    most one is given."""
    return _number("temperature", temperature), _number("epsilon", epsilon)


def _obs(obs: np.ndarray) -> np.ndarray:
    arr = np.ascontiguousarray(obs, dtype=np.float64)
    if arr.ndim != 1:
        raise ValueError(f"obs: shape {arr.shape}, expected a 1-d array")
    return arr


def _act(action: int | None) -> int | None:
    if action is None:
        return None
    if isinstance(action, bool) or not isinstance(action, (int, np.integer)):
        raise ValueError(f"action = {action!r}: must be an integer in 0..n_actions or None")
    return int(action)


def _check_seed(seed: int) -> None:
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or not 0 <= seed < 2**64:
        raise ValueError(f"seed = {seed!r}: must be an integer in [0, 2**64)")
