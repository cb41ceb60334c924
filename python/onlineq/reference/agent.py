"""The learner's trial interface: four update rules × two modes (§5.2), and the options beyond the
paper.

``Agent.begin(x_0)`` starts a trial and returns a_0; ``Agent.step(r_{t−1}, x_t)`` returns a_t;
``Agent.end(r_{T−1})`` finishes the trial. Rules: ``"standard"`` (eq. 5 with λ zeroed after
non-greedy actions), ``"qlambda"`` (eq. 12), ``"mcql"`` (eq. 9, MCQ-L / SARSA), ``"expected"``
(Expected SARSA(λ)). Modes: ``"online"`` (Fig. 1 for standard, MCQ-L and expected, Fig. 2 for
Q(λ)) and ``"replay"`` (eqs. 6–7). Each selection follows ``temperature=T`` (Boltzmann, eq. 15)
or ``epsilon=ε`` (ε-greedy), at most one; neither is allowed only for a forced action, and not
for the expected rule (which needs π).

References
----------
Rummery & Niranjan (1994), §3, §4 (Figs. 1, 2), §5.2 (eq. 15), §3.1 (eqs. 6–7), §6.2.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from . import online, replay
from .exploration import check_policy, is_greedy, policy_probabilities, select
from .net import (
    ARCHITECTURES,
    OUTPUTS,
    Weights,
    copy_weights,
    init_weights,
    q_values,
    weight_shapes,
    zeros_like,
)
from .world import check_action

RULES = ("standard", "qlambda", "mcql", "expected")
MODES = ("online", "replay")
STEP_SIZES = ("fixed", "obgd")
PREV_QS = ("selection", "updated")
REPLAY_TARGETS = ("current", "frozen")
REPLAY_UPDATES = ("sequential", "summed")
MAX_REPLAY_PASSES = 100  # the core's MAX_REPLAY_PASSES (crates/onlineq-core/src/learn/config.rs)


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


def _one_of(field: str, value: Any, allowed: tuple[str, ...]) -> str:
    if value not in allowed:
        raise ValueError(f"{field} = {value!r}: must be one of {allowed}")
    return str(value)


def _policy(temperature: Any, epsilon: Any) -> tuple[float | None, float | None]:
    t = None if temperature is None else _real("temperature", temperature)
    e = None if epsilon is None else _real("epsilon", epsilon)
    check_policy(t, e)
    return t, e


class Agent:
    """A Q-function network with one of the four update rules, on-line or by backward replay.

    `weights` is a copy of the current weights; `updates` counts weight updates (one per Fig. 1/2
    step 4, one per replayed pair and pass). `replay_updates` ("sequential" | "summed") and
    `replay_passes` are those of `replay.replay` (issue 30); the summed replay's momentum velocity
    lives here, across trials.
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
        *,
        output: str = "sigmoid",
        bias: bool = True,
        momentum: float = 0.0,
        step_size: str = "fixed",
        kappa: float = 2.0,
        prev_q: str = "selection",
        replay_targets: str = "current",
        replay_updates: str = "sequential",
        replay_passes: int = 1,
        **options: Any,
    ) -> None:
        """`options`: further constants of the on-line algorithms, passed to `online.Params` as
        they are (a field it does not have is a TypeError)."""
        self.rule = _one_of("rule", rule, RULES)
        self.mode = _one_of("mode", mode, MODES)
        self.architecture = _one_of("architecture", architecture, ARCHITECTURES)
        self.output = _one_of("output", output, OUTPUTS)
        self.step_size = _one_of("step_size", step_size, STEP_SIZES)
        self.prev_q = _one_of("prev_q", prev_q, PREV_QS)
        self.replay_targets = _one_of("replay_targets", replay_targets, REPLAY_TARGETS)
        self.replay_updates = _one_of("replay_updates", replay_updates, REPLAY_UPDATES)
        self.replay_passes = _positive_int("replay_passes", replay_passes)
        if self.replay_passes > MAX_REPLAY_PASSES:
            raise ValueError(
                f"replay_passes = {replay_passes!r}: must be in 1..={MAX_REPLAY_PASSES}"
            )
        eta_f = _real("eta", eta)
        if eta_f <= 0.0:
            raise ValueError(f"eta = {eta!r}: must be finite and > 0")
        self.eta = eta_f
        self.lam = _in_unit_interval("lam", lam)
        self.gamma = _in_unit_interval("gamma", gamma)
        self.momentum = _real("momentum", momentum)
        if not 0.0 <= self.momentum < 1.0:
            raise ValueError(f"momentum = {momentum!r}: must be in [0, 1)")
        self.kappa = _real("kappa", kappa)
        if self.kappa <= 0.0:
            raise ValueError(f"kappa = {kappa!r}: must be finite and > 0")
        self._check_combinations()
        self.bias = bool(bias)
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
            self._w = init_weights(n_inputs, n_hidden, n_actions, architecture, bias=self.bias)
        else:
            self._w = self._checked_weights(weights)
        self._params = online.Params(
            rule=self.rule,
            eta=self.eta,
            gamma=self.gamma,
            lam=self.lam,
            output=self.output,
            step_size=self.step_size,
            kappa=self.kappa,
            prev_q=self.prev_q,
            **options,
        )
        self.updates = 0
        self._active = False  # between begin and end
        self._trace: online.OnlineTrace | None = None  # on-line mode
        self._pairs: list[replay.Pair] = []  # replay mode
        self._velocity = zeros_like(self._w)  # the summed replay's momentum, across trials

    def _check_combinations(self) -> None:
        """Options that have no effect in the chosen mode must stay at their defaults; ObGD needs
        a single trace (as the core's `AgentConfig::validate`)."""
        online_mode = self.mode == "online"
        if self.momentum != 0.0 and online_mode:
            raise ValueError(f"momentum = {self.momentum}: replay only (must be 0 on-line)")
        if self.replay_targets != "current" and online_mode:
            raise ValueError(f"replay_targets = {self.replay_targets!r}: replay only")
        if self.replay_updates != "sequential" and online_mode:
            raise ValueError(f"replay_updates = {self.replay_updates!r}: replay only")
        if self.replay_passes != 1 and online_mode:
            raise ValueError(f"replay_passes = {self.replay_passes}: replay only (must be 1)")
        if self.replay_updates == "summed" and self.replay_passes != 1:
            raise ValueError(f"replay_passes = {self.replay_passes}: sequential replay only")
        if self.replay_updates == "summed" and self.replay_targets != "current":
            raise ValueError("replay_targets: must be 'current' with replay_updates = 'summed'")
        if self.prev_q != "selection" and not online_mode:
            raise ValueError(f"prev_q = {self.prev_q!r}: on-line only")
        if self.step_size == "obgd" and (not online_mode or self.rule == "qlambda"):
            raise ValueError("step_size = 'obgd': on-line standard, mcql and expected only")

    # ---------------------------------------------------------------- weights and inputs

    def _checked_weights(self, w: Mapping[str, np.ndarray]) -> Weights:
        shapes = weight_shapes(
            self.n_inputs, self.n_hidden, self.n_actions, self.architecture, self.bias
        )
        if set(w) != set(shapes):
            raise ValueError(f"weights keys = {sorted(w)}: must be {sorted(shapes)}")
        for k, shape in shapes.items():
            arr = np.asarray(w[k], dtype=float)
            if arr.shape != shape:
                raise ValueError(f"weights[{k!r}] shape = {arr.shape}: must be {shape}")
            if not np.all(np.isfinite(arr)):
                raise ValueError(f"weights[{k!r}]: must be finite (no NaN or inf)")
        return copy_weights({k: np.asarray(w[k], dtype=float) for k in shapes})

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
        return q_values(self._w, self._obs(obs), self.output)

    # ---------------------------------------------------------------- trial interface

    def _select(
        self, x: np.ndarray, temperature: Any, epsilon: Any, action: Any
    ) -> tuple[int, np.ndarray, np.ndarray | None]:
        """Fig. 1/2 step 3 with the current weights: (a_t, Q(x_t, ·), π(·|x_t) for the expected
        rule). The forced action, or a draw from the policy (eq. 15 at T, or ε-greedy)."""
        t, e = _policy(temperature, epsilon)
        forced = None if action is None else check_action(action, self.n_actions)
        known = t is not None or e is not None
        if not known and forced is None:
            raise ValueError("temperature, epsilon: give one (or force the action)")
        if not known and self.rule == "expected":
            raise ValueError("temperature, epsilon: rule 'expected' needs π (give one)")
        q = q_values(self._w, x, self.output)
        a = forced if forced is not None else select(q, t, e, self._uniform)
        pi = policy_probabilities(q, t, e) if self.rule == "expected" else None
        return a, q, pi

    def begin(
        self,
        obs: Any,
        temperature: float | None = None,
        action: int | None = None,
        *,
        epsilon: float | None = None,
    ) -> int:
        """Start a trial at x_0 and return a_0 (Fig. 1/2 steps 1–6 at t = 0); a trial in progress
        is discarded without an update.
        """
        x = self._obs(obs)
        a, q, pi = self._select(x, temperature, epsilon, action)
        if self.mode == "replay":
            self._pairs = [replay.Pair(x=x, a=a, r=0.0, greedy=is_greedy(q, a), pi=pi)]
            self._trace = None
        elif self.rule == "qlambda":
            self._trace = online.fig2_begin(self._w, x, a, q, self._params)
        else:
            self._trace = online.fig1_begin(self._w, x, a, q, self._params)
        self._active = True
        return a

    def step(
        self,
        reward: float,
        obs: Any,
        temperature: float | None = None,
        action: int | None = None,
        *,
        epsilon: float | None = None,
    ) -> int:
        """Receive r_{t−1} and x_t, return a_t (Fig. 1/2 steps 3–6 at t > 0)."""
        if not self._active:
            raise RuntimeError("step called before begin (no trial in progress)")
        r = _real("reward", reward)
        x = self._obs(obs)
        a, q, pi = self._select(x, temperature, epsilon, action)  # step 3 with w_{t−1}
        if self.mode == "replay":
            self._pairs[-1].r = r  # r_{t−1} belongs to the previous pair
            self._pairs.append(replay.Pair(x=x, a=a, r=0.0, greedy=is_greedy(q, a), pi=pi))
            return a
        assert self._trace is not None
        if self.rule == "qlambda":
            online.fig2_step(self._w, self._trace, r, x, a, q, self._params)
        else:
            online.fig1_step(self._w, self._trace, r, x, a, q, pi, self._params)
        self.updates += 1  # one step-4 update
        return a

    def _bootstrap_value(self, x: np.ndarray, t: float | None, e: float | None) -> float:
        """V(x) of a cut-off trial with the current weights: max Q(x, ·) (standard, Q(λ)),
        Q(x, a') with a' drawn from the policy (MCQ-L), Σ_a π(a|x) Q(x, a) (expected).
        """
        q = q_values(self._w, x, self.output)
        if self.rule in ("mcql", "expected") and t is None and e is None:
            raise ValueError(f"temperature, epsilon: rule {self.rule!r} bootstraps from a policy")
        if self.rule == "mcql":
            return float(q[select(q, t, e, self._uniform)])
        if self.rule == "expected":
            return online.expected_value(policy_probabilities(q, t, e), q)
        return float(np.max(q))

    def end(
        self,
        reward: float,
        bootstrap_obs: Any | None = None,
        temperature: float | None = None,
        *,
        epsilon: float | None = None,
        bootstrap: tuple[Any, float] | None = None,
    ) -> None:
        """Receive the last payoff r_{T−1} and finish the trial. Terminal Q = 0; with
        `bootstrap_obs` = x (at `temperature` or `epsilon`, as `onlineq.Agent.end`), or
        `bootstrap` = (x, T), the trial is cut off and the target is r + γV(x) instead.
        """
        if not self._active:
            raise RuntimeError("end called before begin (no trial in progress)")
        if bootstrap_obs is not None:
            if bootstrap is not None:
                raise ValueError("bootstrap: give bootstrap_obs or bootstrap, not both")
        elif bootstrap is not None:
            if not isinstance(bootstrap, tuple) or len(bootstrap) != 2:
                raise ValueError("bootstrap: must be None or a tuple (obs, temperature)")
            bootstrap_obs, temperature = bootstrap
        r = _real("reward", reward)
        target = r
        if bootstrap_obs is not None:
            x = self._obs(bootstrap_obs, "bootstrap obs")
            t, e = _policy(temperature, epsilon)
            target = r + self.gamma * self._bootstrap_value(x, t, e)
        if self.mode == "replay":
            self._pairs[-1].r = r
            self.updates += replay.replay(
                self.rule,
                self._w,
                self._pairs,
                target,
                self.eta,
                self.gamma,
                self.lam,
                self.output,
                self.momentum,
                self.replay_targets,
                self.replay_updates,
                self.replay_passes,
                self._velocity,
            )
            self._pairs = []
        else:
            assert self._trace is not None
            rule_end = online.fig2_end if self.rule == "qlambda" else online.fig1_end
            rule_end(self._w, self._trace, target, self._params)
            self.updates += 1
            self._trace = None
        self._active = False
