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

import inspect
import json
import os
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypedDict, get_args

import numpy as np

from . import _core, config
from .agent_file import AGENT_FORMATS_READ, agent_file, read_run
from .atomic import atomic_write
from .config_errors import suggest_choice

if TYPE_CHECKING:
    import gymnasium as gym

    from .tasks import Encoder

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
_NAMED: dict[str, tuple[str, ...]] = {
    f["name"]: tuple(f["choices"]) for f in config.LEARNER_FIELDS if f["type"] == "choice"
}
"""The fields whose values are names, and the names allowed (case-insensitive)."""

PREDICT_TEMPERATURE: float = config.TrainConfig.model_fields["t_end"].default
"""T of `Agent.predict(..., deterministic=False)` unless a policy is given: the schedule's final
temperature (0.01, §5.2; Table 3's exploring test)."""


AgentConfigDict = TypedDict(  # type: ignore[misc]
    "AgentConfigDict",
    {f["name"]: config.field_annotation(f) for f in config.LEARNER_FIELDS},
)
AgentConfigDict.__doc__ = """An agent's configuration (`Agent.config`): the core's `AgentConfig` as
a dict, one key per field of `onlineq.config.LEARNER_FIELDS`, in its order."""

_POSITIONAL = (
    "rule",
    "mode",
    "eta",
    "lam",
    "gamma",
    "n_inputs",
    "n_actions",
    "n_hidden",
    "architecture",
    "init_range",
)
"""The learner's fields that `Agent(...)` also takes by position, in their historical order (then
`seed`); every other field of the table is keyword-only."""


def _signature() -> inspect.Signature:
    """`Agent(...)`'s parameters: the table's fields (defaults and types from the core's table),
    `_POSITIONAL` and `seed` first, the rest keyword-only."""
    par = inspect.Parameter
    spec = {f["name"]: f for f in config.LEARNER_FIELDS}

    def field(name: str, kind: Any) -> inspect.Parameter:
        f = spec[name]
        return par(name, kind, default=f["default"], annotation=config.field_annotation(f))

    return inspect.Signature(
        [
            par("self", par.POSITIONAL_OR_KEYWORD),
            *(field(n, par.POSITIONAL_OR_KEYWORD) for n in _POSITIONAL),
            par("seed", par.POSITIONAL_OR_KEYWORD, default=0, annotation=int),
            *(field(n, par.KEYWORD_ONLY) for n in spec if n not in _POSITIONAL),
        ],
        return_annotation=None,
    )


_SIGNATURE = _signature()


def _options_doc() -> str:
    """The learner's fields as the docstring's list (from the core's table)."""
    lines = []
    for f in config.LEARNER_FIELDS:
        default = f["default"]
        lines.append(f"        {f['name']}: {f['help']} (default {default!r}).")
    return "\n".join(lines)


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

    Every field of the learner's table (`onlineq.config.LEARNER_FIELDS`, the core's
    `AGENT_FIELDS`: the same names, defaults and limits as `LearnerConfig` and `TrainConfig`) is
    a keyword; `rule`, `mode`, `eta`, `lam`, `gamma`, `n_inputs`, `n_actions`, `n_hidden`,
    `architecture`, `init_range` and `seed` may also be given by position, in that order.
    `seed` seeds the "weights" and "exploration" streams; `n_inputs` and `n_actions` are the
    network's shape (26 and 6 in the paper, §5.2). The core checks every value and the
    combinations the options are defined for (a `ValueError` naming the field).

    Names are case-insensitive, as in `TrainConfig` (``rule="MCQL"`` is ``rule="mcql"``); the
    types are `TrainConfig`'s. `Agent.from_config` builds the agent a `TrainConfig` trains. See
    docs/algorithms.md ("The learner's fields") and docs/api.md.

    Args:
        seed: seeds the "weights" and "exploration" streams (an integer in [0, 2**64)).
    """

    def __init__(self, *args: object, **kwargs: object) -> None:
        bound = _SIGNATURE.bind(self, *args, **kwargs)
        bound.apply_defaults()
        values = dict(bound.arguments)
        seed = values["seed"]
        _check_seed(seed)  # type: ignore[arg-type]
        cfg: dict[str, object] = {f["name"]: values[f["name"]] for f in config.LEARNER_FIELDS}
        for field, allowed in _NAMED.items():
            cfg[field] = _named(field, cfg[field], allowed)
        for f in config.LEARNER_FIELDS:
            if f["type"] == "bool":
                v = cfg[f["name"]]
                if not isinstance(v, (bool, np.bool_)):
                    raise ValueError(f"{f['name']} = {v!r}: must be True or False")
                cfg[f["name"]] = bool(v)
        self._core = _core.Agent(json.dumps(cfg), int(seed))  # type: ignore[call-overload]

    __init__.__signature__ = _SIGNATURE  # type: ignore[attr-defined]

    @classmethod
    def from_config(cls, train_config: config.TrainConfig) -> Agent:
        """The agent `onlineq.train(train_config)` starts from: its learner fields, the world's
        input count, one output per action, and its seed (same initial weights, same
        exploration stream)."""
        c = train_config
        agent = cls(
            **c.learner_options(),
            n_inputs=c.world.n_inputs,
            n_actions=_core.N_ACTIONS,
            seed=c.seed,
        )
        agent._world = c.world
        return agent

    @classmethod
    def _wrap(cls, core: _core.Agent, world: config.WorldConfig | None = None) -> Agent:
        self = cls.__new__(cls)
        self._core = core
        self._world = world
        return self

    _world: config.WorldConfig | None = None
    _encoder: Encoder | None = None

    @classmethod
    def for_env(cls, env: gym.Env[object, object], seed: int = 0, **options: object) -> Agent:
        """A learner sized for the Gymnasium task `env`: its number of actions (`Discrete`
        only), an encoder for its observations (one-hot into a table for `Discrete`, coarse
        coding for `Box`: `onlineq.sizing`), a linear output (returns are not bounded to (0,
        1)) and step sizes that fit. `options` (learner fields) override the choices. The
        encoder is kept (`encoder`) for `onlineq.tasks.run_episodes` and
        ``onlineq.evaluate(env=...)``; a saved agent does not keep it."""
        from .sizing import choose

        encoder, fields = choose(env, seed)
        for fixed in ("n_inputs", "n_actions"):
            if fixed in options:
                raise ValueError(f"{fixed}: set from the env's spaces by Agent.for_env")
        agent = cls(**{**fields, **options}, seed=seed)
        agent._encoder = encoder
        return agent

    @property
    def encoder(self) -> Encoder | None:
        """The encoder of a Gymnasium task's observations this agent was sized with
        (`for_env`), else None (the robot's own sensors, or an encoder given by hand)."""
        return self._encoder

    @property
    def world(self) -> config.WorldConfig | None:
        """The world this agent was trained in, where it is known: the agent of a training
        result (`TrainResult.agent`), or one loaded from an agent file whose run record gives
        its config (`onlineq train`'s); else None. `onlineq.evaluate` and `onlineq.trajectory`
        test in it unless given another `world`."""
        return self._world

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
        return cls._wrap(core, _recorded_world(meta.run))

    def __repr__(self) -> str:
        c = self.config
        return (
            f"Agent(rule={c['rule']!r}, mode={c['mode']!r}, eta={c['eta']}, lam={c['lam']}, "
            f"gamma={c['gamma']}, shape={c['n_inputs']}-{c['n_hidden']}-{c['n_actions']}, "
            f"architecture={c['architecture']!r}, output={c['output']!r}, bias={c['bias']}, "
            f"updates={self.updates})"
        )


if Agent.__doc__:  # the Args of the learner's fields, listed from the core's table
    Agent.__doc__ = Agent.__doc__.rstrip() + "\n" + _options_doc() + "\n    "


def _recorded_world(run: Mapping[str, object] | None) -> config.WorldConfig | None:
    """The world of an agent file's run record (its config's ``world``), or None where the
    record gives none that is valid (then the agent's world is not known)."""
    cfg = run.get("config") if run is not None else None
    world = cfg.get("world") if isinstance(cfg, dict) else None
    if not isinstance(world, dict):
        return None
    try:
        return config.WorldConfig.model_validate(world)
    except ValueError:
        return None


def _named(field: str, value: object, allowed: tuple[str, ...]) -> str:
    """A name field, lower-cased, or a ValueError listing the allowed names."""
    v = value.lower() if isinstance(value, str) else value
    if v not in allowed:
        hint = suggest_choice(field, value, allowed)
        raise ValueError(f"{field} = {value!r}: expected one of {', '.join(allowed)}{hint}")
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
