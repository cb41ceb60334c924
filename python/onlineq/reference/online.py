"""The on-line update algorithms of §4: Fig. 1 (MCQ-L, standard Q-learning, Expected SARSA(λ)) and
Fig. 2 (Q(λ)).

Each function is one call of the learner's trial interface, written step by step as in the figure.
Action selection (Fig. 1/2 step 3) is done by the caller with the weights w_{t−1}; the caller
passes the chosen action a_t, the selection-time values q = Q(x_t, ·) and, for the expected rule,
the probabilities pi = π(·|x_t) a_t was drawn with. ``w`` is updated in place.

Notation: Q_t = Q(x_t, a_t) as computed at selection (footnote 1); M_t = max_a Q(x_t, a);
g_t = ∇_w Q_t w.r.t. the selected output only (§4); e_t the eligibility trace (eq. 13).

Options beyond the paper (`Params`): ``step_size="obgd"`` (Fig. 1 only) replaces η by
α = min(η, 1/(κ · max(|δ|, 1) · ‖e‖₁)) (Elsayed, Vasan & Mahmood 2024); ``prev_q="updated"``
makes the Q_{t−1} (and, Fig. 2, M_{t−1}) of step 4 the value recomputed with w_{t−1} instead of
the one stored at selection (computed with w_{t−2}).

References
----------
Rummery & Niranjan (1994), §4, Fig. 1, Fig. 2, eqs. 5, 9, 10, 12, 13, 14.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .exploration import is_greedy
from .net import Weights, grad, q_value, q_values, zeros_like


@dataclass(frozen=True)
class Params:
    """The learner's constants: the rule, η, γ, λ, the output unit, and the on-line options."""

    rule: str
    eta: float
    gamma: float
    lam: float
    output: str = "sigmoid"
    step_size: str = "fixed"
    kappa: float = 2.0
    prev_q: str = "selection"


@dataclass
class OnlineTrace:
    """What the on-line algorithms keep between time steps (§4: "the only storage requirements
    are for the neural network weights and eligibilities, and the last Q-function value").
    """

    e: Weights  # eligibility e_{t−1}
    q_prev: float  # Q_{t−1} (selection-time value, or with w_{t−1} for prev_q = "updated")
    m_prev: float = 0.0  # M_{t−1} = max_a Q(x_{t−1}, a)  (Fig. 2 only)
    g_prev: Weights | None = None  # g_{t−1} = ∇Q_{t−1}          (Fig. 2 only)


def _add(w: Weights, scale: float, d: Weights) -> None:
    """w += scale · d, array by array."""
    for k in w:
        w[k] += scale * d[k]


def expected_value(pi: np.ndarray, q: np.ndarray) -> float:
    """V = Σ_a π(a) Q(a), summed in action order (Expected SARSA's target, eq. 10)."""
    return sum(float(pi[a]) * float(q[a]) for a in range(len(q)))


def state_value(rule: str, q: np.ndarray, a: int, pi: np.ndarray | None) -> float:
    """V_t of the state just entered: max_a Q (standard, eq. 5), Q_t of the action taken (MCQ-L,
    eq. 9), or Σ_a π(a|x_t) Q(x_t, a) (expected)."""
    if rule == "standard":
        return float(np.max(q))
    if rule == "mcql":
        return float(q[a])
    if rule == "expected":
        assert pi is not None, "expected: the selection's π"
        return expected_value(pi, q)
    raise ValueError(f"rule = {rule!r}: not a Fig. 1 rule")


def l1_norm(e: Weights) -> float:
    """‖e‖₁ = Σ |e_i| over every weight."""
    return float(sum(np.abs(e[k]).sum() for k in e))


def step_size(p: Params, delta: float, e: Weights) -> float:
    """α of step 4: η, or ObGD's α = min(η, 1/(κ · max(|δ|, 1) · ‖e‖₁)) (η if ‖e‖₁ = 0)."""
    if p.step_size == "fixed":
        return p.eta
    l1 = l1_norm(e)
    if l1 == 0.0:
        return p.eta
    return min(p.eta, 1.0 / (p.kappa * max(abs(delta), 1.0) * l1))


# --------------------------------------------------------------------------------------------
# Fig. 1: standard Q-learning (eq. 5, λ zeroed after non-greedy actions), MCQ-L (eq. 9) and
# Expected SARSA(λ) (V_t = Σ_a π(a|x_t) Q(x_t, a), never cut)
# --------------------------------------------------------------------------------------------


def fig1_begin(w: Weights, x0: np.ndarray, a0: int, q0: np.ndarray, p: Params) -> OnlineTrace:
    """Fig. 1 at t = 0: step 1 e = 0; step 3 a_0 selected by the caller; step 4 no update
    (t = 0); step 5 g_0 = ∇Q_0; step 6 e_0 = g_0 + γλ·0.
    """
    e = zeros_like(w)  # step 1
    g = grad(w, x0, a0, p.output)  # step 5
    _add(e, 1.0, g)  # step 6: e_0 = g_0 + γλ e_{−1}, e_{−1} = 0
    return OnlineTrace(e=e, q_prev=float(q0[a0]))


def fig1_step(
    w: Weights,
    tr: OnlineTrace,
    r: float,
    x: np.ndarray,
    a: int,
    q: np.ndarray,
    pi: np.ndarray | None,
    p: Params,
) -> None:
    """Fig. 1, t > 0: r = r_{t−1}, q = Q(x_t, ·) with w_{t−1}, a = a_t, pi = π(·|x_t)."""
    v = state_value(p.rule, q, a, pi)  # eq. 5, eq. 9, or the expectation
    delta = r + p.gamma * v - tr.q_prev
    _add(w, step_size(p, delta, tr.e) * delta, tr.e)  # step 4
    g = grad(w, x, a, p.output)  # step 5, with the updated weights w_t
    cut = p.rule == "standard" and not is_greedy(q, a)  # λ zeroed after a non-greedy action
    trace_decay = 0.0 if cut else p.gamma * p.lam
    for k in tr.e:  # step 6: e_t = g_t + γλ_t e_{t−1}
        tr.e[k] = g[k] + trace_decay * tr.e[k]
    if p.prev_q == "selection":
        tr.q_prev = float(q[a])  # as printed: the value computed at selection (w_{t−1})
    else:
        tr.q_prev = q_value(w, x, a, p.output)  # recomputed with w_t for the next step 4


def fig1_end(w: Weights, tr: OnlineTrace, target: float, p: Params) -> None:
    """Fig. 1 step 4 for the last action: w += α(target − Q_{t−1}) e_{t−1}, where target = r_{t−1}
    (terminal Q = 0) or r_{t−1} + γV(x) when the trial is cut off and bootstrapped.
    """
    delta = target - tr.q_prev
    _add(w, step_size(p, delta, tr.e) * delta, tr.e)


# --------------------------------------------------------------------------------------------
# Fig. 2: Q(λ) (eq. 12)
# --------------------------------------------------------------------------------------------


def fig2_begin(w: Weights, x0: np.ndarray, a0: int, q0: np.ndarray, p: Params) -> OnlineTrace:
    """Fig. 2 at t = 0: step 1 e_0 = 0; step 3 a_0 selected by the caller (M_0 = max Q(x_0, ·));
    steps 4–5 skipped (t = 0, e stays 0); step 6 g_0 = ∇Q_0.
    """
    return OnlineTrace(
        e=zeros_like(w),
        q_prev=float(q0[a0]),
        m_prev=float(np.max(q0)),
        g_prev=grad(w, x0, a0, p.output),
    )


def fig2_step(
    w: Weights,
    tr: OnlineTrace,
    r: float,
    x: np.ndarray,
    a: int,
    q: np.ndarray,
    p: Params,
) -> None:
    """Fig. 2, t > 0: r = r_{t−1}, q = Q(x_t, ·) with w_{t−1}, a = a_t."""
    assert tr.g_prev is not None
    m = float(np.max(q))  # M_t
    one_step = r + p.gamma * m - tr.q_prev  # [r_{t−1} + γ max Q_t − Q_{t−1}]
    greedy_td = r + p.gamma * m - tr.m_prev  # [r_{t−1} + γ max Q_t − max Q_{t−1}]
    for k in w:  # step 4
        w[k] += p.eta * (one_step * tr.g_prev[k] + greedy_td * tr.e[k])
    for k in tr.e:  # step 5: e_t = γλ(e_{t−1} + g_{t−1})
        tr.e[k] = p.gamma * p.lam * (tr.e[k] + tr.g_prev[k])
    tr.g_prev = grad(w, x, a, p.output)  # step 6, with the updated weights w_t
    if p.prev_q == "selection":
        tr.q_prev, tr.m_prev = float(q[a]), m
    else:  # Q_t and M_t recomputed with w_t for the next step 4
        tr.q_prev = q_value(w, x, a, p.output)
        tr.m_prev = float(np.max(q_values(w, x, p.output)))


def fig2_end(w: Weights, tr: OnlineTrace, target: float, p: Params) -> None:
    """Fig. 2 step 4 for the last action with max Q_t replaced by the terminal value:
    w += η([target − Q_{t−1}] g_{t−1} + [target − M_{t−1}] e_{t−1}), target = r_{t−1} (terminal
    Q = 0) or r_{t−1} + γ max Q(x, ·) when bootstrapped.
    """
    assert tr.g_prev is not None
    for k in w:
        w[k] += p.eta * ((target - tr.q_prev) * tr.g_prev[k] + (target - tr.m_prev) * tr.e[k])
