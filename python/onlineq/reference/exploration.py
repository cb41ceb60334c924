"""Boltzmann action selection (eq. 15), ε-greedy selection, and the greedy test used by standard
Q-learning (§3.1).

A selection follows a *policy*, given as ``temperature=T`` (Boltzmann) or ``epsilon=ε`` (ε-greedy),
never both. Draws: T = 0 or ε = 0 draw nothing (greedy); otherwise one ``uniform()`` per selection.

References
----------
Rummery & Niranjan (1994), §2.3, §5.2 eq. 15, §3.1 ("setting λ = 0 whenever non-greedy actions
are performed"); Sutton & Barto (2018) §2.2 (ε-greedy).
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


def epsilon_greedy_probabilities(q: np.ndarray, epsilon: float) -> np.ndarray:
    """π(a|x) = ε/|A| for every action, plus 1 − ε on the greedy action (the first argmax)."""
    q = np.asarray(q, dtype=float)
    p = np.full(len(q), epsilon / len(q))
    p[int(np.argmax(q))] += 1.0 - epsilon
    return p


def select_epsilon_greedy(q: np.ndarray, epsilon: float, uniform: Uniform) -> int:
    """ε-greedy: at ε = 0 the first argmax, nothing drawn; otherwise one u = uniform(): if u < ε
    the action ⌊|A| · (u/ε)⌋ (u/ε is uniform in [0, 1) given u < ε), else the first argmax.
    """
    if epsilon == 0.0:
        return int(np.argmax(q))
    u = float(uniform())
    if u < epsilon:
        return min(int((u / epsilon) * len(q)), len(q) - 1)
    return int(np.argmax(q))


def check_policy(temperature: float | None, epsilon: float | None) -> None:
    """At most one of the two; T ≥ 0; ε in [0, 1]."""
    if temperature is not None and epsilon is not None:
        raise ValueError("temperature, epsilon: give exactly one (Boltzmann or ε-greedy)")
    if temperature is not None and not (float(temperature) >= 0.0):
        raise ValueError(f"temperature = {temperature!r}: must be finite and >= 0")
    if epsilon is not None and not 0.0 <= float(epsilon) <= 1.0:
        raise ValueError(f"epsilon = {epsilon!r}: must be in [0, 1]")


def policy_probabilities(
    q: np.ndarray, temperature: float | None, epsilon: float | None
) -> np.ndarray:
    """π(·|x) of the policy: eq. 15 at T, or ε-greedy at ε."""
    if epsilon is not None:
        return epsilon_greedy_probabilities(q, epsilon)
    assert temperature is not None, "no policy"
    return boltzmann_probabilities(q, temperature)


def select(
    q: np.ndarray, temperature: float | None, epsilon: float | None, uniform: Uniform
) -> int:
    """Draw an action from the policy (eq. 15 at T, or ε-greedy at ε)."""
    if epsilon is not None:
        return select_epsilon_greedy(q, epsilon, uniform)
    assert temperature is not None, "no policy"
    return select_action(q, temperature, uniform)
