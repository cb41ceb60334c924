"""Backward replay (Lin 1992; §3.1, eqs. 6–7) for the four update rules.

During a trial the learner only selects actions and stores (x_t, a_t, r_t, greedy_t, π_t). At the
end the pairs are presented backwards, t = T−1 … 0:

    Q'_{T−1} = r_{T−1}  (+ γ V(x_boot) when the trial is cut off and bootstrapped)
    Q'_t     = r_t + γ [(1 − λ_t) V_{t+1} + λ_t Q'_{t+1}]                       (eq. 7)
    Δw       = η (Q'_t − Q(x_t, a_t)) ∇_w Q(x_t, a_t)                              (eq. 6)

with Q(x_t, a_t) computed with the current weights (already updated by the pairs t+1 … T−1), and
each Δw applied at once. V_{t+1} uses the current weights too (``targets="current"``, the default)
or the weights the trial ended with, before any replayed update (``targets="frozen"``). The rules
differ only in V and λ_t:

* standard: V_{t+1} = max_a Q(x_{t+1}, a); λ_t = 0 if a_{t+1} was not greedy, else λ (§3.1);
* Q(λ):     V_{t+1} = max_a Q(x_{t+1}, a); λ_t = λ ("Lin's backward replay equations (6, 7) with
            λ fixed are in fact an implementation of Q(λ)", §3.1);
* MCQ-L:    V_{t+1} = Q(x_{t+1}, a_{t+1}); λ_t = λ (eq. 9's Q_{t+1} of the action taken);
* expected: V_{t+1} = Σ_a π_{t+1}(a) Q(x_{t+1}, a), π_{t+1} stored when a_{t+1} was drawn; λ_t = λ.

With momentum μ (§6.2: "providing a momentum term for the updates performed during backward
replay"), eq. 6 becomes v ← μ v + η (Q'_t − Q_t) ∇Q_t, w ← w + v, with v = 0 at the start of
each trial's replay; μ = 0 is eq. 6.

References
----------
Rummery & Niranjan (1994), §3.1 eqs. 6–7, §3.2 eqs. 9–10, §3.3, §6.2.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .net import Weights, copy_weights, grad, q_value, q_values, zeros_like
from .online import expected_value


@dataclass
class Pair:
    """One stored step of a trial: input x_t, action a_t, payoff r_t, whether a_t was greedy
    when it was selected, and (expected rule) the probabilities π_t it was drawn with.
    """

    x: np.ndarray
    a: int
    r: float
    greedy: bool
    pi: np.ndarray | None = None


Value = Callable[[Weights, Pair], float]


def state_value(rule: str, output: str) -> Value:
    """V(w, pair): the value of a stored state under `rule`, with weights w."""

    def max_value(w: Weights, p: Pair) -> float:
        return float(np.max(q_values(w, p.x, output)))

    def taken_value(w: Weights, p: Pair) -> float:
        return q_value(w, p.x, p.a, output)

    def expected(w: Weights, p: Pair) -> float:
        assert p.pi is not None, "expected: the stored π"
        return expected_value(p.pi, q_values(w, p.x, output))

    return {"standard": max_value, "qlambda": max_value, "mcql": taken_value, "expected": expected}[
        rule
    ]


def backward_replay(
    w: Weights,
    pairs: list[Pair],
    last_target: float,
    eta: float,
    gamma: float,
    value: Value,
    lam_t: Callable[[Pair], float],
    output: str = "sigmoid",
    momentum: float = 0.0,
    targets: str = "current",
) -> int:
    """The walk of eqs. 6–7 over `pairs` (in trial order), updating `w` in place.

    `last_target` is Q'_{T−1}; `value(w, pair_{t+1})` is V_{t+1}; `lam_t(pair_{t+1})` is λ_t.
    Returns the number of updates (one per pair).
    """
    w_end = copy_weights(w)  # the weights the trial ended with (targets = "frozen")
    v = zeros_like(w)  # momentum: v = 0 at the start of the replay
    target = last_target  # Q'_{T−1}
    for t in range(len(pairs) - 1, -1, -1):
        if t < len(pairs) - 1:
            nxt = pairs[t + 1]
            v_next = value(w_end if targets == "frozen" else w, nxt)  # V_{t+1}
            lt = lam_t(nxt)
            target = pairs[t].r + gamma * ((1.0 - lt) * v_next + lt * target)  # eq. 7
        p = pairs[t]
        error = target - q_value(w, p.x, p.a, output)  # Q'_t − Q_t, current weights
        g = grad(w, p.x, p.a, output)
        for k in w:  # eq. 6 (with momentum), applied immediately
            v[k] = momentum * v[k] + eta * error * g[k]
            w[k] += v[k]
    return len(pairs)


def replay(
    rule: str,
    w: Weights,
    pairs: list[Pair],
    last_target: float,
    eta: float,
    gamma: float,
    lam: float,
    output: str = "sigmoid",
    momentum: float = 0.0,
    targets: str = "current",
) -> int:
    """Backward replay with `rule`: its V_{t+1}, and λ_t = 0 after a non-greedy a_{t+1} for
    standard only."""

    def lam_t(p: Pair) -> float:
        return lam if (rule != "standard" or p.greedy) else 0.0

    return backward_replay(
        w,
        pairs,
        last_target,
        eta,
        gamma,
        state_value(rule, output),
        lam_t,
        output,
        momentum,
        targets,
    )
