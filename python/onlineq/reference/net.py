"""The Q-function networks of §3 and §5.2, with the output gradients of Appendix A (eqs. 16–19).

Every hidden unit computes o = f(σ), σ = Σ w·o_in + bias, f(σ) = 1/(1 + e^−σ) (eqs. 16, 17); the
output unit computes Q = f(σ) (the paper's, ``output="sigmoid"``) or Q = σ (``output="linear"``).
Three architectures (§3: "either a single network with |A| outputs is required, or |A| separate
networks, each with a single output"; and, beyond the paper, none):

* ``separate`` (the paper's choice, §5.2): one net per action,
  ``w_hidden (A,H,I), b_hidden (A,H), w_out (A,H), b_out (A,)``,
  Q_a(x) = f_o(b_out[a] + Σ_h w_out[a,h] f(b_hidden[a,h] + Σ_i w_hidden[a,h,i] x_i));
* ``shared``: one hidden layer feeding A outputs,
  ``w_hidden (H,I), b_hidden (H,), w_out (A,H), b_out (A,)``;
* ``linear``: no hidden layer, ``w_out (A,I), b_out (A,)``, Q_a(x) = f_o(b_out[a] + w_out[a] · x).

Without biases the ``b_hidden`` and ``b_out`` arrays are absent from the weights (σ has no bias
term). The architecture and the biases are read off the weights' keys and shapes; the output
unit is an argument.

References
----------
Rummery & Niranjan (1994), §3, §5.2, Appendix A (eqs. 16–19).
"""

from __future__ import annotations

import numpy as np

from .world import sigmoid

Weights = dict[str, np.ndarray]

ARCHITECTURES = ("separate", "shared", "linear")
OUTPUTS = ("sigmoid", "linear")
KEYS = ("w_hidden", "b_hidden", "w_out", "b_out")


def weight_shapes(
    n_inputs: int, n_hidden: int, n_actions: int, architecture: str, bias: bool = True
) -> dict[str, tuple[int, ...]]:
    """The shape of every weight array of an architecture (in KEYS order; biases only with
    `bias`)."""
    if architecture == "separate":
        shapes: dict[str, tuple[int, ...]] = {
            "w_hidden": (n_actions, n_hidden, n_inputs),
            "b_hidden": (n_actions, n_hidden),
            "w_out": (n_actions, n_hidden),
        }
    elif architecture == "shared":
        shapes = {
            "w_hidden": (n_hidden, n_inputs),
            "b_hidden": (n_hidden,),
            "w_out": (n_actions, n_hidden),
        }
    elif architecture == "linear":
        shapes = {"w_out": (n_actions, n_inputs)}
    else:
        raise ValueError(f"architecture = {architecture!r}: must be one of {ARCHITECTURES}")
    shapes["b_out"] = (n_actions,)
    if not bias:
        shapes = {k: v for k, v in shapes.items() if not k.startswith("b_")}
    return shapes


def architecture_of(w: Weights) -> str:
    """The architecture: linear without w_hidden, separate if w_hidden is (A,H,I), shared if
    (H,I)."""
    if "w_hidden" not in w:
        return "linear"
    return "separate" if w["w_hidden"].ndim == 3 else "shared"


def init_weights(
    n_inputs: int,
    n_hidden: int,
    n_actions: int,
    architecture: str = "separate",
    rng: np.random.Generator | None = None,
    scale: float = 0.1,
    bias: bool = True,
) -> Weights:
    """Initial weights, each uniform in [−scale, scale) (the paper does not give its initial
    weights; this is the reference's own choice — cross-checks pass explicit weights).
    """
    rng = np.random.default_rng(0) if rng is None else rng
    shapes = weight_shapes(n_inputs, n_hidden, n_actions, architecture, bias)
    return {k: rng.uniform(-scale, scale, size=s) for k, s in shapes.items()}


def copy_weights(w: Weights) -> Weights:
    """A deep copy (float64 arrays), in KEYS order."""
    return {k: np.array(w[k], dtype=float, copy=True) for k in KEYS if k in w}


def zeros_like(w: Weights) -> Weights:
    """Zero arrays of the same shapes (an eligibility trace e = 0, Fig. 1/2 step 1)."""
    return {k: np.zeros_like(w[k], dtype=float) for k in KEYS if k in w}


def hidden_outputs(w: Weights, x: np.ndarray, a: int) -> np.ndarray:
    """o_j = f(σ_j), σ_j = b_j + Σ_k w_jk x_k (eqs. 16, 17): the hidden layer feeding output a;
    for ``linear``, the inputs themselves."""
    arch = architecture_of(w)
    if arch == "linear":
        return np.asarray(x, dtype=float)
    wh = w["w_hidden"][a] if arch == "separate" else w["w_hidden"]
    sigma = wh @ x
    if "b_hidden" in w:
        sigma = (w["b_hidden"][a] if arch == "separate" else w["b_hidden"]) + sigma
    return sigmoid(sigma)


def output_unit(sigma: float, output: str = "sigmoid") -> tuple[float, float]:
    """(Q, dQ/dσ) of the output unit: (f(σ), f(σ)(1 − f(σ))) for a sigmoid, (σ, 1) if linear."""
    if output == "sigmoid":
        q = float(sigmoid(sigma))
        return q, q * (1.0 - q)
    if output == "linear":
        return float(sigma), 1.0
    raise ValueError(f"output = {output!r}: must be one of {OUTPUTS}")


def _sigma_out(w: Weights, o: np.ndarray, a: int) -> float:
    """σ of output a: b_out[a] + Σ_h w_out[a,h] o_h (no bias term without biases)."""
    s = float(w["w_out"][a] @ o)
    return float(w["b_out"][a]) + s if "b_out" in w else s


def q_value(w: Weights, x: np.ndarray, a: int, output: str = "sigmoid") -> float:
    """Q(x, a) = f_o(b_out[a] + Σ_h w_out[a,h] o_h) (eqs. 16, 17 at the output unit)."""
    o = hidden_outputs(w, x, a)
    return output_unit(_sigma_out(w, o, a), output)[0]


def q_values(w: Weights, x: np.ndarray, output: str = "sigmoid") -> np.ndarray:
    """Q(x, ·) for every action."""
    n_actions = w["w_out"].shape[0]
    return np.array([q_value(w, x, a, output) for a in range(n_actions)])


def grad(w: Weights, x: np.ndarray, a: int, output: str = "sigmoid") -> Weights:
    """∇_w Q(x, a) w.r.t. the selected action's output only (§4), by eqs. 18–19.

    With f_o'(σ) = f(σ)(1 − f(σ)) for a sigmoid output (1 for a linear one), Q = o_i:
    eq. 18, output layer:  ∂Q/∂w_out[a,h] = f_o'(σ_i) o_h,   ∂Q/∂b_out[a] = f_o'(σ_i);
    eq. 19, hidden layer:  ∂Q/∂w_hidden[h,k] = f_o'(σ_i) w_out[a,h] f'(σ_h) x_k  (bias: x_k = 1).
    For ``linear`` the "hidden outputs" o_h are the inputs x_h and there is no eq. 19.
    Everything that does not feed output a (the other actions' nets) gets 0 (eq. 14).
    """
    x = np.asarray(x, dtype=float)
    g = zeros_like(w)
    o = hidden_outputs(w, x, a)
    _, d_out = output_unit(_sigma_out(w, o, a), output)  # f_o'(σ_i)
    if "b_out" in g:
        g["b_out"][a] = d_out
    g["w_out"][a] = d_out * o  # eq. 18
    arch = architecture_of(w)
    if arch == "linear":
        return g
    d_hidden = d_out * w["w_out"][a] * o * (1.0 - o)  # f_o'(σ_i) w_ij f'(σ_j)
    if arch == "separate":
        if "b_hidden" in g:
            g["b_hidden"][a] = d_hidden
        g["w_hidden"][a] = np.outer(d_hidden, x)  # eq. 19
    else:
        if "b_hidden" in g:
            g["b_hidden"] = d_hidden
        g["w_hidden"] = np.outer(d_hidden, x)  # eq. 19
    return g
