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

Two further ways to apply the replay (issue 30, §6.2's "updated using supervised learning based on
the final reward"):

* ``updates="summed"``: the trial as one training set. Every Q'_t (eq. 7), Q_t and ∇Q_t from the
  weights the trial ended with (so eq. 7's values are the frozen protocol's), and one step on
  the summed squared error, Δw = η Σ_t (Q'_t − Q_t) ∇Q_t, applied once at the end. With momentum
  μ the step is supervised momentum across trials: v ← μ v + Δw, w ← w + v, and v is *not*
  reset between trials (each trial is one epoch);
* ``passes=N``: the sequential walk above done N times per trial (Lin replayed each lesson more
  than once), each pass exactly one replay (v = 0 at its start; frozen targets taken at the
  weights the pass starts from).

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


def summed_replay(
    w: Weights,
    pairs: list[Pair],
    last_target: float,
    eta: float,
    gamma: float,
    value: Value,
    lam_t: Callable[[Pair], float],
    output: str = "sigmoid",
) -> Weights:
    """Δw = η Σ_t (Q'_t − Q_t) ∇Q_t of the trial, everything at the weights `w` (not changed).

    Q'_t by eq. 7 with V_{t+1} = `value(w, pair_{t+1})`, summed backwards t = T−1 … 0.
    """
    delta = zeros_like(w)
    target = last_target  # Q'_{T−1}
    for t in range(len(pairs) - 1, -1, -1):
        if t < len(pairs) - 1:
            nxt = pairs[t + 1]
            lt = lam_t(nxt)
            target = pairs[t].r + gamma * ((1.0 - lt) * value(w, nxt) + lt * target)  # eq. 7
        p = pairs[t]
        error = target - q_value(w, p.x, p.a, output)  # Q'_t − Q_t at the end weights
        g = grad(w, p.x, p.a, output)
        for k in w:
            delta[k] += eta * error * g[k]  # eq. 6, summed
    return delta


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
    updates: str = "sequential",
    passes: int = 1,
    velocity: Weights | None = None,
) -> int:
    """Backward replay with `rule`: its V_{t+1}, and λ_t = 0 after a non-greedy a_{t+1} for
    standard only. `updates` and `passes` as in the module docstring; `velocity` is the summed
    replay's momentum v, kept by the caller across trials (updated in place). Returns the
    number of updates: one per pair and pass (summed: one per pair)."""

    def lam_t(p: Pair) -> float:
        return lam if (rule != "standard" or p.greedy) else 0.0

    value = state_value(rule, output)
    if updates == "summed":
        delta = summed_replay(w, pairs, last_target, eta, gamma, value, lam_t, output)
        v = velocity if velocity is not None else zeros_like(w)
        for k in w:  # w ← w + Δw, or with momentum v ← μ v + Δw, w ← w + v
            v[k] = momentum * v[k] + delta[k]
            w[k] += v[k]
        return len(pairs)
    done = 0
    for _ in range(passes):
        done += backward_replay(
            w, pairs, last_target, eta, gamma, value, lam_t, output, momentum, targets
        )
    return done
