"""NumPy reference ("oracle") of onlineq: the robot world and the learners of Rummery & Niranjan
(1994), written plainly to be read beside the paper. The Rust core is cross-checked against it.

Self-contained: imports only numpy and its own modules (never the rest of ``onlineq``).

Modules: ``world`` (§5.1–5.2: rays, sensing, coding, motion, payoff), ``net`` (Appendix A),
``exploration`` (eq. 15, ε-greedy), ``online`` (Figs. 1, 2), ``replay`` (eqs. 6–7), ``agent``
(the trial interface).
"""

from .agent import MODES, RULES, Agent
from .exploration import (
    boltzmann_probabilities,
    epsilon_greedy_probabilities,
    is_greedy,
    policy_probabilities,
    select_action,
    select_epsilon_greedy,
)
from .net import grad, init_weights, q_value, q_values, weight_shapes
from .trial import run_trial
from .world import (
    CRASH,
    DEFAULT_CONFIG,
    GOAL,
    OUTCOMES,
    RUNNING,
    TIMEOUT,
    Pose,
    World,
    cast_ray,
    code,
    first_contact,
    make_config,
    payoff,
    sense,
    step_pose,
)

__all__ = [
    "CRASH",
    "DEFAULT_CONFIG",
    "GOAL",
    "MODES",
    "OUTCOMES",
    "RULES",
    "RUNNING",
    "TIMEOUT",
    "Agent",
    "Pose",
    "World",
    "boltzmann_probabilities",
    "cast_ray",
    "code",
    "epsilon_greedy_probabilities",
    "first_contact",
    "grad",
    "init_weights",
    "is_greedy",
    "make_config",
    "payoff",
    "policy_probabilities",
    "q_value",
    "q_values",
    "run_trial",
    "select_action",
    "select_epsilon_greedy",
    "sense",
    "step_pose",
    "weight_shapes",
]
