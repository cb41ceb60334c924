"""Backward replay (Lin 1992; §3.1, eqs. 6–7) for the three update rules.

During a trial the learner only selects actions and stores (x_t, a_t, r_t, greedy_t). At the end
the pairs are presented backwards, t = T−1 … 0:

    Q'_{T−1} = r_{T−1}  (+ γ V(x_boot) when the trial is cut off and bootstrapped)
    Q'_t     = r_t + γ [(1 − λ_t) V_{t+1} + λ_t Q'_{t+1}]                       (eq. 7)
    Δw       = η (Q'_t − Q(x_t, a_t)) ∇_w Q(x_t, a_t)                              (eq. 6)

with V_{t+1} and Q(x_t, a_t) computed with the current weights (already updated by the pairs
t+1 … T−1), and each Δw applied at once. The rules differ only in V and λ_t:

* standard: V_{t+1} = max_a Q(x_{t+1}, a); λ_t = 0 if a_{t+1} was not greedy, else λ (§3.1);
* Q(λ):     V_{t+1} = max_a Q(x_{t+1}, a); λ_t = λ ("Lin's backward replay equations (6, 7) with
            λ fixed are in fact an implementation of Q(λ)", §3.1);
* MCQ-L:    V_{t+1} = Q(x_{t+1}, a_{t+1}); λ_t = λ (eq. 9's Q_{t+1} of the action taken).

References
----------
Rummery & Niranjan (1994), §3.1 eqs. 6–7, §3.2 eq. 9, §3.3, §6.2.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .net import Weights, grad, q_value, q_values


@dataclass
class Pair:
    """One stored step of a trial: input x_t, action a_t, payoff r_t, and whether a_t was
    greedy when it was selected.
    """

    x: np.ndarray
    a: int
    r: float
    greedy: bool


def _max_value(w: Weights, p: Pair) -> float:
    return float(np.max(q_values(w, p.x)))


def _taken_value(w: Weights, p: Pair) -> float:
    return q_value(w, p.x, p.a)


def backward_replay(
    w: Weights,
    pairs: list[Pair],
    last_target: float,
    eta: float,
    gamma: float,
    value: Callable[[Weights, Pair], float],
    lam_t: Callable[[Pair], float],
) -> int:
    """The walk of eqs. 6–7 over `pairs` (in trial order), updating `w` in place.

    `last_target` is Q'_{T−1}; `value(w, pair_{t+1})` is V_{t+1}; `lam_t(pair_{t+1})` is λ_t.
    Returns the number of updates (one per pair).
    """
    target = last_target  # Q'_{T−1}
    for t in range(len(pairs) - 1, -1, -1):
        if t < len(pairs) - 1:
            nxt = pairs[t + 1]
            v = value(w, nxt)  # V_{t+1} with the current weights
            lt = lam_t(nxt)
            target = pairs[t].r + gamma * ((1.0 - lt) * v + lt * target)  # eq. 7
        p = pairs[t]
        error = target - q_value(w, p.x, p.a)  # Q'_t − Q_t, current weights
        g = grad(w, p.x, p.a)
        for k in w:  # eq. 6, applied immediately
            w[k] += eta * error * g[k]
    return len(pairs)


def mcql_replay(
    w: Weights, pairs: list[Pair], last_target: float, eta: float, gamma: float, lam: float
) -> int:
    """Backward replay with MCQ-L: V_{t+1} = Q(x_{t+1}, a_{t+1}), λ_t = λ."""
    return backward_replay(w, pairs, last_target, eta, gamma, _taken_value, lambda p: lam)


def standard_replay(
    w: Weights, pairs: list[Pair], last_target: float, eta: float, gamma: float, lam: float
) -> int:
    """Backward replay with standard Q-learning: V_{t+1} = max Q(x_{t+1}, ·), λ_t = 0 when
    a_{t+1} was not greedy.
    """
    return backward_replay(
        w, pairs, last_target, eta, gamma, _max_value, lambda p: lam if p.greedy else 0.0
    )


def qlambda_replay(
    w: Weights, pairs: list[Pair], last_target: float, eta: float, gamma: float, lam: float
) -> int:
    """Backward replay with Q(λ): V_{t+1} = max Q(x_{t+1}, ·), λ_t = λ."""
    return backward_replay(w, pairs, last_target, eta, gamma, _max_value, lambda p: lam)
