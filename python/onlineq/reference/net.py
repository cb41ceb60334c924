"""The Q-function networks of §3 and §5.2, with the output gradients of Appendix A (eqs. 16–19).

Every unit computes o = f(σ), σ = Σ w·o_in + bias, f(σ) = 1/(1 + e^−σ) (eqs. 16, 17), on the hidden
and on the output units. Two architectures (§3: "either a single network with |A| outputs is
required, or |A| separate networks, each with a single output"):

* ``separate`` (the paper's choice, §5.2): one net per action,
  ``w_hidden (A,H,I), b_hidden (A,H), w_out (A,H), b_out (A,)``,
  Q_a(x) = f(b_out[a] + Σ_h w_out[a,h] f(b_hidden[a,h] + Σ_i w_hidden[a,h,i] x_i));
* ``shared``: one hidden layer feeding A outputs,
  ``w_hidden (H,I), b_hidden (H,), w_out (A,H), b_out (A,)``.

References
----------
Rummery & Niranjan (1994), §3, §5.2, Appendix A (eqs. 16–19).
"""

from __future__ import annotations

import numpy as np

from .world import sigmoid

Weights = dict[str, np.ndarray]

ARCHITECTURES = ("separate", "shared")
KEYS = ("w_hidden", "b_hidden", "w_out", "b_out")


def weight_shapes(
    n_inputs: int, n_hidden: int, n_actions: int, architecture: str
) -> dict[str, tuple[int, ...]]:
    """The shape of every weight array of an architecture."""
    if architecture == "separate":
        hidden: dict[str, tuple[int, ...]] = {
            "w_hidden": (n_actions, n_hidden, n_inputs),
            "b_hidden": (n_actions, n_hidden),
        }
    elif architecture == "shared":
        hidden = {"w_hidden": (n_hidden, n_inputs), "b_hidden": (n_hidden,)}
    else:
        raise ValueError(f"architecture = {architecture!r}: must be one of {ARCHITECTURES}")
    return {**hidden, "w_out": (n_actions, n_hidden), "b_out": (n_actions,)}


def architecture_of(w: Weights) -> str:
    """The architecture: separate if w_hidden is (A,H,I), shared if it is (H,I)."""
    return "separate" if w["w_hidden"].ndim == 3 else "shared"


def init_weights(
    n_inputs: int,
    n_hidden: int,
    n_actions: int,
    architecture: str = "separate",
    rng: np.random.Generator | None = None,
    scale: float = 0.1,
) -> Weights:
    """Initial weights, each uniform in [−scale, scale) (the paper does not give its initial
    weights; this is the reference's own choice — cross-checks pass explicit weights).
    """
    rng = np.random.default_rng(0) if rng is None else rng
    shapes = weight_shapes(n_inputs, n_hidden, n_actions, architecture)
    return {k: rng.uniform(-scale, scale, size=shapes[k]) for k in KEYS}


def copy_weights(w: Weights) -> Weights:
    """A deep copy (float64 arrays)."""
    return {k: np.array(w[k], dtype=float, copy=True) for k in KEYS}


def zeros_like(w: Weights) -> Weights:
    """Zero arrays of the same shapes (an eligibility trace e = 0, Fig. 1/2 step 1)."""
    return {k: np.zeros_like(w[k], dtype=float) for k in KEYS}


def hidden_outputs(w: Weights, x: np.ndarray, a: int) -> np.ndarray:
    """o_j = f(σ_j), σ_j = b_j + Σ_k w_jk x_k (eqs. 16, 17): the hidden layer feeding output a."""
    if architecture_of(w) == "separate":
        return sigmoid(w["b_hidden"][a] + w["w_hidden"][a] @ x)
    return sigmoid(w["b_hidden"] + w["w_hidden"] @ x)


def q_value(w: Weights, x: np.ndarray, a: int) -> float:
    """Q(x, a) = f(b_out[a] + Σ_h w_out[a,h] o_h) (eqs. 16, 17 at the output unit)."""
    o = hidden_outputs(w, x, a)
    return float(sigmoid(w["b_out"][a] + w["w_out"][a] @ o))


def q_values(w: Weights, x: np.ndarray) -> np.ndarray:
    """Q(x, ·) for every action."""
    n_actions = w["b_out"].shape[0]
    return np.array([q_value(w, x, a) for a in range(n_actions)])


def grad(w: Weights, x: np.ndarray, a: int) -> Weights:
    """∇_w Q(x, a) w.r.t. the selected action's output only (§4), by eqs. 18–19.

    With f'(σ) = f(σ)(1 − f(σ)) and Q = o_i:
    eq. 18, output layer:  ∂Q/∂w_out[a,h] = f'(σ_i) o_h,   ∂Q/∂b_out[a] = f'(σ_i);
    eq. 19, hidden layer:  ∂Q/∂w_hidden[h,k] = f'(σ_i) w_out[a,h] f'(σ_h) x_k  (bias: x_k = 1).
    Everything that does not feed output a (the other actions' nets) gets 0 (eq. 14).
    """
    x = np.asarray(x, dtype=float)
    g = zeros_like(w)
    o = hidden_outputs(w, x, a)
    q = q_value(w, x, a)
    d_out = q * (1.0 - q)  # f'(σ_i)
    g["b_out"][a] = d_out
    g["w_out"][a] = d_out * o  # eq. 18
    d_hidden = d_out * w["w_out"][a] * o * (1.0 - o)  # f'(σ_i) w_ij f'(σ_j)
    if architecture_of(w) == "separate":
        g["b_hidden"][a] = d_hidden
        g["w_hidden"][a] = np.outer(d_hidden, x)  # eq. 19
    else:
        g["b_hidden"] = d_hidden
        g["w_hidden"] = np.outer(d_hidden, x)  # eq. 19
    return g
