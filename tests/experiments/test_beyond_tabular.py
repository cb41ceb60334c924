"""The discrete state-space study (`tabular_rules`): exact values from the grids' own models,
the convergence measure, a tiny real run, the verdict rule."""

from __future__ import annotations

import importlib
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

tr = importlib.import_module("onlineq.experiments.beyond.tabular_rules")
G = tr.GAMMA


def _cliff() -> tuple:
    env = gym.make("CliffWalking-v1")
    return tr.env_model(env)


def _path_value(steps: int) -> float:
    """The discounted return of a path of `steps` steps paying −1 each."""
    return -(1 - G**steps) / (1 - G)


def _table(moves: dict[int, int], n_states: int = 48, n_actions: int = 4) -> np.ndarray:
    q = np.zeros((n_actions, n_states))
    for s, a in moves.items():
        q[a, s] = 1.0
    return q


def test_the_cliffs_optimum_is_the_13_step_edge_path() -> None:
    P, R, d0, shape = _cliff()
    assert tuple(shape) == (48, 4) and d0[36] == 1.0
    v_star = tr.optimal_value(P, R)
    assert d0 @ v_star == pytest.approx(_path_value(13), abs=1e-8)


def test_greedy_value_evaluates_a_table_exactly() -> None:
    P, R, d0, _ = _cliff()
    up, right, down = 0, 1, 2
    # the edge path: up from the start, right along row 2, down into the goal
    edge = {36: up, **{24 + c: right for c in range(11)}, 35: down}
    assert d0 @ tr.greedy_value(P, R, _table(edge)) == pytest.approx(_path_value(13), abs=1e-9)
    # the safe path along the top: up 3, right 11, down 3 = 17 steps
    safe = {36: up, 24: up, 12: up, **{c: right for c in range(11)}, 11: down, 23: down, 35: down}
    assert d0 @ tr.greedy_value(P, R, _table(safe)) == pytest.approx(_path_value(17), abs=1e-9)
    # all zeros: every greedy action is 0 (up), the robot stands against the top wall for ever
    assert d0 @ tr.greedy_value(P, R, np.zeros((4, 48))) == pytest.approx(-1 / (1 - G))


def test_the_slippery_lakes_optimum_is_its_own_greedy_policy() -> None:
    env = gym.make("FrozenLake-v1", is_slippery=True)
    P, R, d0, shape = tr.env_model(env)
    S, A = shape
    v_star = tr.optimal_value(P, R)
    q_star = (R + G * (P @ v_star).reshape(S, A)).T
    assert np.allclose(tr.greedy_value(P, R, q_star), v_star, atol=1e-8)
    assert 0.5 < d0 @ v_star < 0.6  # success within the discount: below the undiscounted 0.74


def test_cost_is_the_budget_fraction_and_one_when_never_converged() -> None:
    assert tr.converged_cost(2500, 10_000) == 0.25
    assert tr.converged_cost(-1, 10_000) == 1.0
    assert tr.converged_cost(12_000, 10_000) == 1.0  # the last block may overrun the budget


def test_one_step_q_learning_is_the_lambda_zero_cell_of_the_same_eta() -> None:
    cells = tr._cells(False)
    for k, j in enumerate(tr._one_step_index(False)):
        assert cells[j] == (cells[k][0], 0.0)


def test_a_tiny_run_converges_where_q_learning_is_known_to() -> None:
    e = tr.ENVS[0]
    P, R, d0, _ = _cliff()
    v_star = float(d0 @ tr.optimal_value(P, R))
    spec = {
        "env": "CliffWalking-v1",
        "exploration": "epsilon",
        "rule": "standard",
        "eta": 0.5,
        "lam": 0.0,
        "env_kwargs": {},
        "gamma": G,
        "budget": e.budget,
        "check_every": e.check_every,
        "epsilon": list(tr.EPSILON),
        "temperature": list(e.temperature),
        "init_range": tr.INIT_RANGE,
        "v_star": v_star,
        "seed": 11,
    }
    out = tr._run(spec, Path("."))
    at = int(out["converged_at"])
    assert 0 < at < e.budget and at == out["checks"][-1]
    assert out["values"][-1] >= v_star - tr.TOLERANCE * abs(v_star)
    assert np.all(out["values"][:-1] < v_star - tr.TOLERANCE * abs(v_star))  # stops at the first
    assert np.all(np.diff(out["checks"]) > 0) and int(out["episodes"]) % e.check_every == 0
    again = tr._run(spec, Path("."))
    assert np.array_equal(again["values"], out["values"])  # same spec, same bits


def test_tabular_verdict_needs_both_rules() -> None:
    assert tr.verdict("holds", "holds") == ("holds", True)
    assert tr.verdict("holds", "does not hold") == ("does not hold", False)
    assert tr.verdict("inconclusive", "holds") == ("inconclusive", None)
    assert tr.verdict("holds", "not judged") == ("not judged", None)
