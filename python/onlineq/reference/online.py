"""The on-line update algorithms of §4: Fig. 1 (MCQ-L and standard Q-learning) and Fig. 2 (Q(λ)).

Each function is one call of the learner's trial interface, written step by step as in the figure.
Action selection (Fig. 1/2 step 3) is done by the caller with the weights w_{t−1}; the caller
passes the chosen action a_t and the selection-time values q = Q(x_t, ·). ``w`` is updated in place.

Notation: Q_t = Q(x_t, a_t) as computed at selection (footnote 1); M_t = max_a Q(x_t, a);
g_t = ∇_w Q_t w.r.t. the selected output only (§4); e_t the eligibility trace (eq. 13).

References
----------
Rummery & Niranjan (1994), §4, Fig. 1, Fig. 2, eqs. 5, 9, 12, 13, 14.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .exploration import is_greedy
from .net import Weights, grad, zeros_like


@dataclass
class OnlineTrace:
    """What the on-line algorithms keep between time steps (§4: "the only storage requirements
    are for the neural network weights and eligibilities, and the last Q-function value").
    """

    e: Weights  # eligibility e_{t−1}
    q_prev: float  # Q_{t−1}, the selection-time value of the last action
    m_prev: float = 0.0  # M_{t−1} = max_a Q(x_{t−1}, a)  (Fig. 2 only)
    g_prev: Weights | None = None  # g_{t−1} = ∇Q_{t−1}          (Fig. 2 only)


def _add(w: Weights, scale: float, d: Weights) -> None:
    """w += scale · d, array by array."""
    for k in w:
        w[k] += scale * d[k]


# --------------------------------------------------------------------------------------------
# Fig. 1: standard Q-learning (eq. 5, λ zeroed after non-greedy actions) and MCQ-L (eq. 9)
# --------------------------------------------------------------------------------------------


def fig1_begin(
    w: Weights, x0: np.ndarray, a0: int, q0: np.ndarray, gamma: float, lam: float
) -> OnlineTrace:
    """Fig. 1 at t = 0 (both rules): step 1 e = 0; step 3 a_0 selected by the caller; step 4 no
    update (t = 0); step 5 g_0 = ∇Q_0; step 6 e_0 = g_0 + γλ·0.
    """
    e = zeros_like(w)  # step 1
    g = grad(w, x0, a0)  # step 5
    _add(e, 1.0, g)  # step 6: e_0 = g_0 + γλ e_{−1}, e_{−1} = 0
    return OnlineTrace(e=e, q_prev=float(q0[a0]))


def mcql_online_step(
    w: Weights,
    tr: OnlineTrace,
    r: float,
    x: np.ndarray,
    a: int,
    q: np.ndarray,
    eta: float,
    gamma: float,
    lam: float,
) -> None:
    """Fig. 1, t > 0, MCQ-L (eq. 9): r = r_{t−1}, q = Q(x_t, ·) with w_{t−1}, a = a_t."""
    v = q[a]  # eq. 9: Q_t of the action actually selected
    _add(w, eta * (r + gamma * v - tr.q_prev), tr.e)  # step 4
    g = grad(w, x, a)  # step 5, with the updated weights w_t
    for k in tr.e:  # step 6: e_t = g_t + γλ e_{t−1}
        tr.e[k] = g[k] + gamma * lam * tr.e[k]
    tr.q_prev = float(q[a])


def standard_online_step(
    w: Weights,
    tr: OnlineTrace,
    r: float,
    x: np.ndarray,
    a: int,
    q: np.ndarray,
    eta: float,
    gamma: float,
    lam: float,
) -> None:
    """Fig. 1, t > 0, standard Q-learning (eq. 5): max_a Q_t in the error, and λ = 0 (e_t = g_t)
    when a_t is not greedy at selection (§3.1, §5.2).
    """
    v = float(np.max(q))  # eq. 5: max_a Q(x_t, a)
    _add(w, eta * (r + gamma * v - tr.q_prev), tr.e)  # step 4
    g = grad(w, x, a)  # step 5, with the updated weights w_t
    trace_decay = gamma * lam if is_greedy(q, a) else 0.0  # λ zeroed after a non-greedy action
    for k in tr.e:  # step 6: e_t = g_t + γλ_t e_{t−1}
        tr.e[k] = g[k] + trace_decay * tr.e[k]
    tr.q_prev = float(q[a])


def fig1_end(w: Weights, tr: OnlineTrace, target: float, eta: float) -> None:
    """Fig. 1 step 4 for the last action: w += η(target − Q_{t−1}) e_{t−1}, where target = r_{t−1}
    (terminal Q = 0) or r_{t−1} + γV(x) when the trial is cut off and bootstrapped.
    """
    _add(w, eta * (target - tr.q_prev), tr.e)


# --------------------------------------------------------------------------------------------
# Fig. 2: Q(λ) (eq. 12)
# --------------------------------------------------------------------------------------------


def fig2_begin(w: Weights, x0: np.ndarray, a0: int, q0: np.ndarray) -> OnlineTrace:
    """Fig. 2 at t = 0: step 1 e_0 = 0; step 3 a_0 selected by the caller (M_0 = max Q(x_0, ·));
    steps 4–5 skipped (t = 0, e stays 0); step 6 g_0 = ∇Q_0.
    """
    return OnlineTrace(
        e=zeros_like(w), q_prev=float(q0[a0]), m_prev=float(np.max(q0)), g_prev=grad(w, x0, a0)
    )


def qlambda_online_step(
    w: Weights,
    tr: OnlineTrace,
    r: float,
    x: np.ndarray,
    a: int,
    q: np.ndarray,
    eta: float,
    gamma: float,
    lam: float,
) -> None:
    """Fig. 2, t > 0: r = r_{t−1}, q = Q(x_t, ·) with w_{t−1}, a = a_t."""
    assert tr.g_prev is not None
    m = float(np.max(q))  # M_t
    one_step = r + gamma * m - tr.q_prev  # [r_{t−1} + γ max Q_t − Q_{t−1}]
    greedy_td = r + gamma * m - tr.m_prev  # [r_{t−1} + γ max Q_t − max Q_{t−1}]
    for k in w:  # step 4
        w[k] += eta * (one_step * tr.g_prev[k] + greedy_td * tr.e[k])
    for k in tr.e:  # step 5: e_t = γλ(e_{t−1} + g_{t−1})
        tr.e[k] = gamma * lam * (tr.e[k] + tr.g_prev[k])
    tr.g_prev = grad(w, x, a)  # step 6, with the updated weights w_t
    tr.q_prev, tr.m_prev = float(q[a]), m


def fig2_end(w: Weights, tr: OnlineTrace, target: float, eta: float) -> None:
    """Fig. 2 step 4 for the last action with max Q_t replaced by the terminal value:
    w += η([target − Q_{t−1}] g_{t−1} + [target − M_{t−1}] e_{t−1}), target = r_{t−1} (terminal
    Q = 0) or r_{t−1} + γ max Q(x, ·) when bootstrapped.
    """
    assert tr.g_prev is not None
    for k in w:
        w[k] += eta * ((target - tr.q_prev) * tr.g_prev[k] + (target - tr.m_prev) * tr.e[k])
