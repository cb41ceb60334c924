"""The reference networks (Appendix A) and Boltzmann selection (eq. 15)."""

import math

import numpy as np
import pytest

import reference as ref
from reference import net


def sig(z):
    return 1.0 / (1.0 + math.exp(-z))


def random_weights(architecture, seed=3, n_inputs=4, n_hidden=3, n_actions=3):
    gen = np.random.default_rng(seed)
    return ref.init_weights(n_inputs, n_hidden, n_actions, architecture, gen, scale=1.5)


def test_q_value_by_hand():
    # 1 input, 2 hidden units, 1 action: Q = f(b + Σ_h v_h f(c_h + w_h x))
    w = {
        "w_hidden": np.array([[[2.0], [-1.0]]]),
        "b_hidden": np.array([[-1.0, 0.5]]),
        "w_out": np.array([[0.7, -1.3]]),
        "b_out": np.array([0.2]),
    }
    x = np.array([0.4])
    h1, h2 = sig(2.0 * 0.4 - 1.0), sig(-1.0 * 0.4 + 0.5)
    assert ref.q_values(w, x) == pytest.approx([sig(0.2 + 0.7 * h1 - 1.3 * h2)], rel=1e-15)


def test_shared_hidden_layer_feeds_every_output():
    w = {
        "w_hidden": np.array([[1.0, -2.0]]),
        "b_hidden": np.array([0.3]),
        "w_out": np.array([[0.5], [-0.5]]),
        "b_out": np.array([0.0, 0.1]),
    }
    h = sig(0.3 + 1.0 * 0.2 - 2.0 * 0.6)
    expected = [sig(0.5 * h), sig(0.1 - 0.5 * h)]
    assert ref.q_values(w, np.array([0.2, 0.6])) == pytest.approx(expected, rel=1e-15)


@pytest.mark.parametrize("architecture", ["separate", "shared"])
@pytest.mark.parametrize("a", [0, 2])
def test_grad_matches_finite_differences(architecture, a):
    w = random_weights(architecture)
    x = np.random.default_rng(5).uniform(0.0, 1.0, 4)
    g = ref.grad(w, x, a)
    h = 1e-6
    for k in net.KEYS:
        numeric = np.zeros_like(w[k])
        for idx in np.ndindex(w[k].shape):
            plus, minus = net.copy_weights(w), net.copy_weights(w)
            plus[k][idx] += h
            minus[k][idx] -= h
            numeric[idx] = (ref.q_value(plus, x, a) - ref.q_value(minus, x, a)) / (2 * h)
        np.testing.assert_allclose(g[k], numeric, rtol=1e-6, atol=1e-10, err_msg=k)


def test_grad_is_zero_for_other_actions_nets():
    w = random_weights("separate")
    g = ref.grad(w, np.full(4, 0.5), 1)
    for k in net.KEYS:
        others = np.delete(g[k], 1, axis=0)
        assert np.all(others == 0.0), k
        assert np.any(g[k][1] != 0.0), k


def test_boltzmann_probabilities():
    q = np.array([0.0, math.log(3.0), 0.0])
    assert ref.boltzmann_probabilities(q, 1.0) == pytest.approx([0.2, 0.6, 0.2], rel=1e-12)
    # T halves: the odds square (3² = 9)
    p = ref.boltzmann_probabilities(q, 0.5)
    assert p == pytest.approx([1 / 11, 9 / 11, 1 / 11], rel=1e-12)
    # huge Q/T does not overflow (computed relative to the maximum)
    assert ref.boltzmann_probabilities(np.array([0.0, 1.0]), 1e-4) == pytest.approx([0.0, 1.0])
    assert list(ref.boltzmann_probabilities(np.array([0.3, 0.7, 0.7]), 0.0)) == [0, 1, 0]


@pytest.mark.parametrize(
    ("u", "a"), [(0.0, 0), (0.19, 0), (0.21, 1), (0.79, 1), (0.81, 2), (0.999, 2)]
)
def test_select_action_first_cumulative_above_u(u, a):
    q = np.array([0.0, math.log(3.0), 0.0])  # probabilities 0.2, 0.6, 0.2
    assert ref.select_action(q, 1.0, lambda: u) == a


def test_select_action_cumulative_must_exceed_u():
    # p = (0.5, 0.5) exactly: u = 0.5 is not below the first cumulative value, so a = 1
    assert ref.select_action(np.array([0.2, 0.2]), 1.0, lambda: 0.5) == 1
    # an action of probability 0 is never chosen, even for u = 0
    assert ref.select_action(np.array([0.0, 1.0]), 1e-3, lambda: 0.0) == 1


def test_greedy_selection_draws_nothing():
    def no_draw():
        raise AssertionError("T = 0 must not draw")

    assert ref.select_action(np.array([0.1, 0.4, 0.4]), 0.0, no_draw) == 1
    assert ref.is_greedy(np.array([0.1, 0.4, 0.4]), 2)
    assert not ref.is_greedy(np.array([0.1, 0.4, 0.4]), 0)


def test_epsilon_greedy_probabilities_and_selection():
    q = np.array([0.2, 0.7, 0.7, 0.1])  # ties go to the lowest index
    assert list(ref.epsilon_greedy_probabilities(q, 0.2)) == pytest.approx([0.05, 0.85, 0.05, 0.05])
    # one draw u: u < ε picks floor(|A| u / ε), else the greedy action
    for u, a in [(0.0, 0), (0.049, 0), (0.06, 1), (0.11, 2), (0.19, 3), (0.2, 1), (0.99, 1)]:
        assert ref.select_epsilon_greedy(q, 0.2, lambda u=u: u) == a, u

    def no_draw():
        raise AssertionError("ε = 0 must not draw")

    assert ref.select_epsilon_greedy(q, 0.0, no_draw) == 1
    # ε = 1 is uniform; u just below 1 still maps to the last action
    assert ref.select_epsilon_greedy(q, 1.0, lambda: 1 - 2**-53) == 3


def test_policy_probabilities_are_the_ones_the_selection_draws_from():
    q = np.array([0.3, 0.1, 0.6])
    rng = np.random.default_rng(0)
    for policy in ({"temperature": 0.2}, {"epsilon": 0.4}):
        t, e = policy.get("temperature"), policy.get("epsilon")
        p = ref.policy_probabilities(q, t, e)
        n = 40_000
        counts = np.bincount(
            [ref.exploration.select(q, t, e, rng.random) for _ in range(n)], minlength=3
        )
        sd = np.sqrt(p * (1 - p) / n)
        assert np.all(np.abs(counts / n - p) < 5 * sd + 1e-12), policy


@pytest.mark.parametrize("output", ["sigmoid", "linear"])
@pytest.mark.parametrize("bias", [True, False])
@pytest.mark.parametrize("architecture", ["separate", "shared", "linear"])
def test_grad_matches_finite_differences_for_every_kind_of_net(architecture, bias, output):
    gen = np.random.default_rng(8)
    w = ref.init_weights(4, 3, 3, architecture, gen, scale=1.5, bias=bias)
    assert ("b_out" in w) == bias and ("w_hidden" in w) == (architecture != "linear")
    x = gen.uniform(0.0, 1.0, 4)
    for a in range(3):
        g = ref.grad(w, x, a, output)
        for k in w:
            numeric = np.zeros_like(w[k])
            for idx in np.ndindex(w[k].shape):
                plus, minus = net.copy_weights(w), net.copy_weights(w)
                plus[k][idx] += 1e-6
                minus[k][idx] -= 1e-6
                numeric[idx] = (
                    ref.q_value(plus, x, a, output) - ref.q_value(minus, x, a, output)
                ) / 2e-6
            np.testing.assert_allclose(g[k], numeric, rtol=1e-6, atol=1e-9, err_msg=k)


def test_a_bias_free_linear_net_on_one_hot_inputs_is_a_table():
    w = {"w_out": np.arange(12.0).reshape(3, 4)}
    for s in range(4):
        x = np.eye(4)[s]
        assert list(ref.q_values(w, x, "linear")) == [w["w_out"][a, s] for a in range(3)]
        np.testing.assert_array_equal(ref.grad(w, x, 2, "linear")["w_out"][2], x)
