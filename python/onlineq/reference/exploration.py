"""Boltzmann action selection (eq. 15) and the greedy test used by standard Q-learning (§3.1).

References
----------
Rummery & Niranjan (1994), §2.3, §5.2 eq. 15, §3.1 ("setting λ = 0 whenever non-greedy actions
are performed").
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

Uniform = Callable[[], float]


def boltzmann_probabilities(q: np.ndarray, temperature: float) -> np.ndarray:
    """P(a|x) = e^{Q(x,a)/T} / Σ_b e^{Q(x,b)/T} (eq. 15), computed as exp((Q − max Q)/T) / Σ.

    T = 0 is the greedy limit: probability 1 on the first argmax.
    """
    q = np.asarray(q, dtype=float)
    if temperature == 0.0:
        p = np.zeros_like(q)
        p[int(np.argmax(q))] = 1.0
        return p
    z = np.exp((q - q.max()) / temperature)
    return z / z.sum()


def select_action(q: np.ndarray, temperature: float, uniform: Uniform) -> int:
    """Sample an action from eq. 15: draw one u = uniform() in [0, 1) and return the first a whose
    cumulative probability exceeds u. At T = 0 the first argmax is returned and nothing is drawn.
    """
    if temperature == 0.0:
        return int(np.argmax(q))
    p = boltzmann_probabilities(q, temperature)
    u = float(uniform())
    cumulative = 0.0
    for a, p_a in enumerate(p):
        cumulative += float(p_a)
        if cumulative > u:
            return a
    # rounding: the cumulative sum ended ≤ u < 1; take the last action with p > 0
    return int(np.flatnonzero(p > 0.0)[-1])


def is_greedy(q: np.ndarray, a: int) -> bool:
    """Is action a greedy at selection, i.e. Q(x, a) = max_b Q(x, b)? (A tie for the maximum is
    greedy: the trace of standard Q-learning is then kept, §3.1.)
    """
    return bool(q[a] == np.max(q))
