"""The three update rules × two modes, worked out from the equations on a tiny net.

The expected values are computed here with a separate scalar implementation of the tiny network
(1 input, 1 hidden unit, 2 actions, separate nets) and of Fig. 1, Fig. 2 and eqs. 6–7 — not with
the reference's own network code.
"""

import math

import numpy as np
import pytest

import reference as ref

ETA, GAMMA, LAM = 0.7, 0.9, 0.6
# per action a: [w_hidden, b_hidden, w_out, b_out]
P0 = np.array([[0.8, -0.3, 1.2, -0.4], [-0.5, 0.6, -0.9, 0.7]])
XS = [0.3, -0.7, 1.1]
ACTS = [0, 0, 1]  # a_1 and a_2 are not greedy under P0
RS = [0.1, -0.2, 1.0]  # r_0 (passed to the 1st step), r_1 (2nd step), r_2 (end)


# ---------------------------------------------------------------- the tiny net, by hand


def f(z):
    return 1.0 / (1.0 + math.exp(-z))


def tq(P, x, a):
    """Q(x, a) = f(b_out + w_out f(b_hidden + w_hidden x))."""
    wh, bh, wo, bo = P[a]
    return f(bo + wo * f(bh + wh * x))


def tqs(P, x):
    return [tq(P, x, 0), tq(P, x, 1)]


def tgrad(P, x, a):
    """Eqs. 18–19 for one hidden unit: dQ/d(w_hidden, b_hidden, w_out, b_out) of net a."""
    wh, bh, wo, bo = P[a]
    h = f(bh + wh * x)
    q = f(bo + wo * h)
    dq = q * (1 - q)
    dh = dq * wo * h * (1 - h)
    G = np.zeros_like(P)
    G[a] = [dh * x, dh, dq * h, dq]
    return G


def to_weights(P):
    return {
        "w_hidden": P[:, 0].reshape(2, 1, 1).copy(),
        "b_hidden": P[:, 1:2].copy(),
        "w_out": P[:, 2:3].copy(),
        "b_out": P[:, 3].copy(),
    }


def from_weights(w):
    return np.column_stack(
        [w["w_hidden"][:, 0, 0], w["b_hidden"][:, 0], w["w_out"][:, 0], w["b_out"]]
    )


def tiny_agent(rule, mode, P=P0, **kw):
    return ref.Agent(
        rule,
        mode,
        ETA,
        LAM,
        GAMMA,
        n_inputs=1,
        n_actions=2,
        n_hidden=1,
        weights=to_weights(P),
        **kw,
    )


def run_agent(agent, xs=XS, acts=ACTS, rs=RS, bootstrap=None):
    agent.begin([xs[0]], action=acts[0])
    for t in range(1, len(xs)):
        agent.step(rs[t - 1], [xs[t]], action=acts[t])
    agent.end(rs[-1], bootstrap=bootstrap)
    return from_weights(agent.weights)


# ---------------------------------------------------------------- the algorithms, by hand


def fig1_by_hand(rule, P, terminal_v=0.0):
    """Fig. 1 (standard or mcql) over XS/ACTS/RS; returns (P, greedy flags of a_1, a_2)."""
    P = P.copy()
    e = tgrad(P, XS[0], ACTS[0])  # steps 1, 5, 6 at t = 0
    q_prev = tq(P, XS[0], ACTS[0])
    flags = []
    for t in (1, 2):
        qs = tqs(P, XS[t])  # step 3 with w_{t−1}
        a = ACTS[t]
        greedy = qs[a] == max(qs)
        flags.append(greedy)
        v = qs[a] if rule == "mcql" else max(qs)
        P = P + ETA * (RS[t - 1] + GAMMA * v - q_prev) * e  # step 4
        g = tgrad(P, XS[t], a)  # step 5 (updated weights)
        keep = GAMMA * LAM if (rule == "mcql" or greedy) else 0.0
        e = g + keep * e  # step 6
        q_prev = qs[a]
    P = P + ETA * (RS[2] + GAMMA * terminal_v - q_prev) * e
    return P, flags


def fig2_by_hand(P, terminal_m=0.0):
    """Fig. 2 (Q(λ)) over XS/ACTS/RS."""
    P = P.copy()
    qs = tqs(P, XS[0])
    q_prev, m_prev, g_prev = qs[ACTS[0]], max(qs), tgrad(P, XS[0], ACTS[0])
    e = np.zeros_like(P)
    for t in (1, 2):
        qs = tqs(P, XS[t])
        m = max(qs)
        r = RS[t - 1]
        P = P + ETA * ((r + GAMMA * m - q_prev) * g_prev + (r + GAMMA * m - m_prev) * e)
        e = GAMMA * LAM * (e + g_prev)
        g_prev = tgrad(P, XS[t], ACTS[t])
        q_prev, m_prev = qs[ACTS[t]], m
    r = RS[2] + GAMMA * terminal_m
    return P + ETA * ((r - q_prev) * g_prev + (r - m_prev) * e)


def replay_by_hand(rule, P):
    """Eqs. 6–7 backwards over the stored trial (no learning during the trial)."""
    P = P.copy()
    greedy = [tqs(P, x)[a] == max(tqs(P, x)) for x, a in zip(XS, ACTS, strict=True)]
    target = RS[2]
    for t in (2, 1, 0):
        if t < 2:
            qs = tqs(P, XS[t + 1])
            v = qs[ACTS[t + 1]] if rule == "mcql" else max(qs)
            lam_t = 0.0 if (rule == "standard" and not greedy[t + 1]) else LAM
            target = RS[t] + GAMMA * ((1 - lam_t) * v + lam_t * target)
        err = target - tq(P, XS[t], ACTS[t])
        P = P + ETA * err * tgrad(P, XS[t], ACTS[t])
    return P


# ---------------------------------------------------------------- tests


def test_trajectory_has_a_non_greedy_action():
    """Otherwise the per-rule tests below could not tell the rules apart."""
    _, flags = fig1_by_hand("standard", P0)
    assert False in flags
    assert tqs(P0, XS[1])[ACTS[1]] != max(tqs(P0, XS[1]))  # non-greedy in replay too


@pytest.mark.parametrize("rule", ["standard", "mcql"])
def test_fig1_online_by_hand(rule):
    agent = tiny_agent(rule, "online")
    got = run_agent(agent)
    np.testing.assert_allclose(got, fig1_by_hand(rule, P0)[0], rtol=1e-12, atol=1e-15)
    assert agent.updates == 3


def test_fig2_online_by_hand():
    agent = tiny_agent("qlambda", "online")
    np.testing.assert_allclose(run_agent(agent), fig2_by_hand(P0), rtol=1e-12, atol=1e-15)
    assert agent.updates == 3


@pytest.mark.parametrize("rule", ["standard", "qlambda", "mcql"])
def test_replay_by_hand(rule):
    agent = tiny_agent(rule, "replay")
    agent.begin([XS[0]], action=ACTS[0])
    agent.step(RS[0], [XS[1]], action=ACTS[1])
    np.testing.assert_array_equal(from_weights(agent.weights), P0)  # no learning in the trial
    assert agent.updates == 0
    agent.step(RS[1], [XS[2]], action=ACTS[2])
    agent.end(RS[2])
    np.testing.assert_allclose(
        from_weights(agent.weights), replay_by_hand(rule, P0), rtol=1e-12, atol=1e-15
    )
    assert agent.updates == 3


def test_rules_differ_after_a_non_greedy_action():
    for mode in ("online", "replay"):
        finals = [run_agent(tiny_agent(rule, mode)) for rule in ("standard", "qlambda", "mcql")]
        for i in range(3):
            for j in range(i):
                assert np.max(np.abs(finals[i] - finals[j])) > 1e-6, (mode, i, j)


def test_zero_weights_by_hand_numbers():
    """All weights 0: h = 0.5 and Q = 0.5 everywhere; two steps (a = 0, then a = 1), payoff 0 then
    1, η = 1, γ = 0.99, λ = 0.5. Fig. 1 (MCQ-L): e_0 = (b_out0 0.25, w_out0 0.125); step 4:
    δ = 0.99·0.5 − 0.5 = −0.005, b_out0 = −0.00125, w_out0 = −0.000625; e_1 = g_1 + 0.495 e_0;
    end: δ = 1 − 0.5 = 0.5, b_out0 += 0.5·0.495·0.25, b_out1 = 0.125, w_out1 = 0.0625.
    Fig. 2 gives the same numbers (every action ties for greedy, §6.3).
    """
    zero = {
        "w_hidden": np.zeros((2, 1, 1)),
        "b_hidden": np.zeros((2, 1)),
        "w_out": np.zeros((2, 1)),
        "b_out": np.zeros(2),
    }
    for rule in ("mcql", "qlambda", "standard"):
        agent = ref.Agent(rule, "online", 1.0, 0.5, 0.99, 1, 2, 1, weights=zero)
        agent.begin([0.3], action=0)
        agent.step(0.0, [0.9], action=1)
        agent.end(1.0)
        w = agent.weights
        assert w["b_out"] == pytest.approx([0.060625, 0.125], rel=1e-12), rule
        assert w["w_out"][:, 0] == pytest.approx([0.0303125, 0.0625], rel=1e-12), rule
        assert np.all(w["w_hidden"] == 0.0)
        assert np.all(w["b_hidden"] == 0.0)


@pytest.mark.parametrize("rule", ["standard", "mcql"])
def test_fig1_end_with_bootstrap(rule):
    xb = 0.5
    agent = tiny_agent(rule, "online")
    got = run_agent(agent, bootstrap=([xb], 0.0))
    # T = 0: a' is greedy, so V = max Q(x_b, ·) for both rules, with the weights before the end
    P_before = run_to_last_step(rule)
    expected, _ = fig1_by_hand(rule, P0, terminal_v=max(tqs(P_before, xb)))
    np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-15)


def test_fig2_end_with_bootstrap():
    xb = 0.5
    got = run_agent(tiny_agent("qlambda", "online"), bootstrap=([xb], 0.0))
    expected = fig2_by_hand(P0, terminal_m=max(tqs(run_to_last_step("qlambda"), xb)))
    np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-15)


def test_mcql_bootstrap_samples_the_next_action():
    xb, T, u = 0.5, 1.0, 0.2
    P_before = run_to_last_step("mcql")
    qb = tqs(P_before, xb)
    p0 = math.exp(qb[0] / T) / (math.exp(qb[0] / T) + math.exp(qb[1] / T))  # eq. 15
    a_next = 0 if p0 > u else 1
    assert a_next != int(np.argmax(qb))  # the sample is not the greedy action here
    got = run_agent(tiny_agent("mcql", "online", rng=lambda: u), bootstrap=([xb], T))
    expected, _ = fig1_by_hand("mcql", P0, terminal_v=qb[a_next])
    np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-15)


def run_to_last_step(rule):
    """Weights after begin and both steps (before end) of the on-line trial."""
    agent = tiny_agent(rule, "online")
    agent.begin([XS[0]], action=ACTS[0])
    agent.step(RS[0], [XS[1]], action=ACTS[1])
    agent.step(RS[1], [XS[2]], action=ACTS[2])
    return from_weights(agent.weights)


# ---------------------------------------------------------------- §6.3 identity


@pytest.mark.parametrize("architecture", ["separate", "shared"])
@pytest.mark.parametrize("mode", ["online", "replay"])
def test_greedy_actions_make_the_rules_identical(architecture, mode):
    """§6.3: "all 3 of these update rules are exactly equivalent when purely greedy actions are
    taken". (In replay this needs the greedy action to stay greedy while the pairs are replayed;
    η is small enough here for that.)
    """
    gen = np.random.default_rng(11)
    w0 = ref.init_weights(5, 3, 4, architecture, gen, scale=1.0)
    xs = gen.uniform(0.0, 1.0, (9, 5))
    rs = [0.0] * 8 + [0.8]
    finals = []
    for rule in ("standard", "qlambda", "mcql"):
        agent = ref.Agent(rule, mode, 0.3, 0.7, 0.95, 5, 4, 3, architecture, weights=w0)
        a = agent.begin(xs[0], temperature=0.0)
        assert a == int(np.argmax(agent.q_values(xs[0])))
        for t in range(1, 9):
            agent.step(rs[t - 1], xs[t], temperature=0.0)
        agent.end(rs[-1])
        finals.append(agent.weights)
    for k in w0:
        assert np.max(np.abs(finals[0][k] - w0[k])) > 1e-4  # the weights did move
        np.testing.assert_allclose(finals[1][k], finals[0][k], rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(finals[2][k], finals[0][k], rtol=1e-12, atol=1e-14)


# ---------------------------------------------------------------- errors


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"rule": "sarsa"}, "rule"),
        ({"mode": "batch"}, "mode"),
        ({"eta": 0.0}, "eta"),
        ({"eta": -1.0}, "eta"),
        ({"lam": 1.5}, "lam"),
        ({"lam": -0.1}, "lam"),
        ({"gamma": 1.01}, "gamma"),
        ({"architecture": "deep"}, "architecture"),
        ({"n_hidden": 0}, "n_hidden"),
        ({"weights": {"w_hidden": np.zeros((2, 2, 2))}}, "weights"),
    ],
)
def test_bad_config(kwargs, field):
    with pytest.raises(ValueError, match=field):
        ref.Agent(**kwargs)


def test_trial_calls_before_begin():
    agent = ref.Agent()
    with pytest.raises(RuntimeError):
        agent.step(0.0, np.zeros(26))
    with pytest.raises(RuntimeError):
        agent.end(0.0)


@pytest.mark.parametrize("mode", ["online", "replay"])
def test_bad_arguments_leave_state_unchanged(mode):
    a1, a2 = tiny_agent("qlambda", mode), tiny_agent("qlambda", mode)
    for agent in (a1, a2):
        agent.begin([XS[0]], action=ACTS[0])
    bad_calls = [
        (lambda: a1.step(0.1, [1.0, 2.0]), "obs"),
        (lambda: a1.step(0.1, [math.nan]), "obs"),
        (lambda: a1.step(0.1, [0.2], action=2), "action"),
        (lambda: a1.step(0.1, [0.2], action=-1), "action"),
        (lambda: a1.step(0.1, [0.2], temperature=-1.0), "temperature"),
        (lambda: a1.step(math.nan, [0.2]), "reward"),
        (lambda: a1.begin([0.2, 0.3]), "obs"),
        (lambda: a1.end(1.0, bootstrap=([math.nan], 0.0)), "obs"),
        (lambda: a1.q_values([math.inf]), "obs"),
    ]
    for call, field in bad_calls:
        with pytest.raises(ValueError, match=field):
            call()
    np.testing.assert_array_equal(from_weights(a1.weights), from_weights(a2.weights))
    assert a1.updates == a2.updates
    # the trial carries on exactly as in the twin that saw no bad calls
    np.testing.assert_array_equal(run_rest(a1), run_rest(a2))


def run_rest(agent):
    agent.step(RS[0], [XS[1]], action=ACTS[1])
    agent.step(RS[1], [XS[2]], action=ACTS[2])
    agent.end(RS[2])
    return from_weights(agent.weights)
