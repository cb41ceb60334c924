"""The learner's trial interface: three update rules × two modes (§5.2).

``Agent.begin(x_0)`` starts a trial and returns a_0; ``Agent.step(r_{t−1}, x_t)`` returns a_t;
``Agent.end(r_{T−1})`` finishes the trial. Rules: ``"standard"`` (eq. 5 with λ zeroed after
non-greedy actions), ``"qlambda"`` (eq. 12), ``"mcql"`` (eq. 9, MCQ-L / SARSA). Modes:
``"online"`` (Fig. 1 for standard and MCQ-L, Fig. 2 for Q(λ)) and ``"replay"`` (eqs. 6–7).

References
----------
Rummery & Niranjan (1994), §3, §4 (Figs. 1, 2), §5.2 (eq. 15), §3.1 (eqs. 6–7).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from . import online, replay
from .exploration import is_greedy, select_action
from .net import (
    ARCHITECTURES,
    KEYS,
    Weights,
    copy_weights,
    init_weights,
    q_value,
    q_values,
    weight_shapes,
)
from .world import check_action

RULES = ("standard", "qlambda", "mcql")
MODES = ("online", "replay")


def _real(field: str, value: Any) -> float:
    ok = isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(
        value, (bool, np.bool_)
    )
    if not ok or not math.isfinite(float(value)):
        raise ValueError(f"{field} = {value!r}: must be a finite real number")
    return float(value)


def _in_unit_interval(field: str, value: Any) -> float:
    v = _real(field, value)
    if not 0.0 <= v <= 1.0:
        raise ValueError(f"{field} = {value!r}: must be in [0, 1]")
    return v


def _positive_int(field: str, value: Any) -> int:
    if not isinstance(value, (int, np.integer)) or isinstance(value, bool) or value < 1:
        raise ValueError(f"{field} = {value!r}: must be an integer >= 1")
    return int(value)


def _temperature(value: Any) -> float:
    t = _real("temperature", value)
    if t < 0.0:
        raise ValueError(f"temperature = {value!r}: must be finite and >= 0")
    return t


class Agent:
    """A Q-function network with one of the three update rules, on-line or by backward replay.

    `weights` is a copy of the current weights; `updates` counts weight updates (one per Fig. 1/2
    step 4, one per replayed pair).
    """

    def __init__(
        self,
        rule: str = "mcql",
        mode: str = "online",
        eta: float = 1.0,
        lam: float = 0.5,
        gamma: float = 0.99,
        n_inputs: int = 26,
        n_actions: int = 6,
        n_hidden: int = 3,
        architecture: str = "separate",
        weights: Mapping[str, np.ndarray] | None = None,
        rng: np.random.Generator | Callable[[], float] | None = None,
    ) -> None:
        if rule not in RULES:
            raise ValueError(f"rule = {rule!r}: must be one of {RULES}")
        if mode not in MODES:
            raise ValueError(f"mode = {mode!r}: must be one of {MODES}")
        if architecture not in ARCHITECTURES:
            raise ValueError(f"architecture = {architecture!r}: must be one of {ARCHITECTURES}")
        eta_f = _real("eta", eta)
        if eta_f <= 0.0:
            raise ValueError(f"eta = {eta!r}: must be finite and > 0")
        self.rule, self.mode, self.architecture = rule, mode, architecture
        self.eta = eta_f
        self.lam = _in_unit_interval("lam", lam)
        self.gamma = _in_unit_interval("gamma", gamma)
        self.n_inputs = _positive_int("n_inputs", n_inputs)
        self.n_actions = _positive_int("n_actions", n_actions)
        self.n_hidden = _positive_int("n_hidden", n_hidden)
        if rng is None:
            rng = np.random.default_rng(0)
        if isinstance(rng, np.random.Generator):
            self._uniform: Callable[[], float] = rng.random
        elif callable(rng):
            self._uniform = rng
        else:
            raise ValueError("rng: must be a numpy Generator or a callable uniform() -> float")
        if weights is None:
            self._w = init_weights(n_inputs, n_hidden, n_actions, architecture)
        else:
            self._w = self._checked_weights(weights)
        self.updates = 0
        self._active = False  # between begin and end
        self._trace: online.OnlineTrace | None = None  # on-line mode
        self._pairs: list[replay.Pair] = []  # replay mode

    # ---------------------------------------------------------------- weights and inputs

    def _checked_weights(self, w: Mapping[str, np.ndarray]) -> Weights:
        shapes = weight_shapes(self.n_inputs, self.n_hidden, self.n_actions, self.architecture)
        if set(w) != set(KEYS):
            raise ValueError(f"weights keys = {sorted(w)}: must be {sorted(KEYS)}")
        for k in KEYS:
            arr = np.asarray(w[k], dtype=float)
            if arr.shape != shapes[k]:
                raise ValueError(f"weights[{k!r}] shape = {arr.shape}: must be {shapes[k]}")
            if not np.all(np.isfinite(arr)):
                raise ValueError(f"weights[{k!r}]: must be finite (no NaN or inf)")
        return copy_weights({k: np.asarray(w[k], dtype=float) for k in KEYS})

    @property
    def weights(self) -> Weights:
        """A copy of the current weights."""
        return copy_weights(self._w)

    def set_weights(self, w: Mapping[str, np.ndarray]) -> None:
        """Replace the weights (validated, copied)."""
        self._w = self._checked_weights(w)

    @property
    def eligibility(self) -> Weights | None:
        """A copy of the on-line eligibility trace e_t (None outside an on-line trial)."""
        return None if self._trace is None else copy_weights(self._trace.e)

    def _obs(self, obs: Any, field: str = "obs") -> np.ndarray:
        try:
            x = np.array(obs, dtype=float)
        except (TypeError, ValueError) as err:
            raise ValueError(f"{field}: must be an array of {self.n_inputs} numbers") from err
        if x.shape != (self.n_inputs,):
            raise ValueError(f"{field} shape = {x.shape}: must be ({self.n_inputs},)")
        if not np.all(np.isfinite(x)):
            raise ValueError(f"{field}: must be finite (no NaN or inf)")
        return x

    def q_values(self, obs: Any) -> np.ndarray:
        """Q(x, ·) with the current weights."""
        return q_values(self._w, self._obs(obs))

    # ---------------------------------------------------------------- trial interface

    def _select(self, q: np.ndarray, temperature: float, action: int | None) -> int:
        """Fig. 1/2 step 3: the forced action, or a Boltzmann sample (eq. 15)."""
        if action is not None:
            return action
        return select_action(q, temperature, self._uniform)

    def begin(self, obs: Any, temperature: float = 0.0, action: int | None = None) -> int:
        """Start a trial at x_0 and return a_0 (Fig. 1/2 steps 1–6 at t = 0); a trial in progress
        is discarded without an update.
        """
        x = self._obs(obs)
        t = _temperature(temperature)
        forced = None if action is None else check_action(action, self.n_actions)
        q = q_values(self._w, x)  # current weights
        a = self._select(q, t, forced)
        if self.mode == "replay":
            self._pairs = [replay.Pair(x=x, a=a, r=0.0, greedy=is_greedy(q, a))]
            self._trace = None
        elif self.rule == "qlambda":
            self._trace = online.fig2_begin(self._w, x, a, q)
        else:
            self._trace = online.fig1_begin(self._w, x, a, q, self.gamma, self.lam)
        self._active = True
        return a

    def step(
        self, reward: float, obs: Any, temperature: float = 0.0, action: int | None = None
    ) -> int:
        """Receive r_{t−1} and x_t, return a_t (Fig. 1/2 steps 3–6 at t > 0)."""
        if not self._active:
            raise RuntimeError("step called before begin (no trial in progress)")
        r = _real("reward", reward)
        x = self._obs(obs)
        t = _temperature(temperature)
        forced = None if action is None else check_action(action, self.n_actions)
        q = q_values(self._w, x)  # step 3 with w_{t−1}
        a = self._select(q, t, forced)
        if self.mode == "replay":
            self._pairs[-1].r = r  # r_{t−1} belongs to the previous pair
            self._pairs.append(replay.Pair(x=x, a=a, r=0.0, greedy=is_greedy(q, a)))
            return a
        assert self._trace is not None
        rule_step = {
            "mcql": online.mcql_online_step,
            "standard": online.standard_online_step,
            "qlambda": online.qlambda_online_step,
        }[self.rule]
        rule_step(self._w, self._trace, r, x, a, q, self.eta, self.gamma, self.lam)
        self.updates += 1  # one step-4 update
        return a

    def _bootstrap_value(self, bootstrap: tuple[Any, float]) -> float:
        """V(x) of a cut-off trial: max Q(x, ·) (standard, Q(λ)) or Q(x, a') with a' sampled at
        T (MCQ-L), with the current weights.
        """
        x, t = bootstrap
        q = q_values(self._w, x)
        if self.rule == "mcql":
            return q_value(self._w, x, select_action(q, t, self._uniform))
        return float(np.max(q))

    def end(
        self,
        reward: float,
        bootstrap_obs: Any | None = None,
        temperature: float = 0.0,
        *,
        bootstrap: tuple[Any, float] | None = None,
    ) -> None:
        """Receive the last payoff r_{T−1} and finish the trial. Terminal Q = 0; with
        `bootstrap_obs` = x (at `temperature`, as `onlineq.Agent.end`), or `bootstrap` = (x, T),
        the trial is cut off and the target is r + γV(x) instead.
        """
        if not self._active:
            raise RuntimeError("end called before begin (no trial in progress)")
        if bootstrap_obs is not None:
            if bootstrap is not None:
                raise ValueError("bootstrap: give bootstrap_obs or bootstrap, not both")
            bootstrap = (bootstrap_obs, temperature)
        r = _real("reward", reward)
        boot: tuple[np.ndarray, float] | None = None
        if bootstrap is not None:
            if not isinstance(bootstrap, tuple) or len(bootstrap) != 2:
                raise ValueError("bootstrap: must be None or a tuple (obs, temperature)")
            boot = (self._obs(bootstrap[0], "bootstrap obs"), _temperature(bootstrap[1]))
        target = r if boot is None else r + self.gamma * self._bootstrap_value(boot)
        if self.mode == "replay":
            self._pairs[-1].r = r
            rule_replay = {
                "mcql": replay.mcql_replay,
                "standard": replay.standard_replay,
                "qlambda": replay.qlambda_replay,
            }[self.rule]
            self.updates += rule_replay(
                self._w, self._pairs, target, self.eta, self.gamma, self.lam
            )
            self._pairs = []
        else:
            assert self._trace is not None
            rule_end = online.fig2_end if self.rule == "qlambda" else online.fig1_end
            rule_end(self._w, self._trace, target, self.eta)
            self.updates += 1
            self._trace = None
        self._active = False
