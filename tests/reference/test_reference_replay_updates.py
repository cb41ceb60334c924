"""The reference's summed and repeated backward replay (issue 30), worked out by hand on the tiny
net of ``test_reference_rules`` (scalar Q and ∇Q, not the reference's network code).

* ``replay_updates="summed"``: every Q'_t (eq. 7), Q_t and ∇Q_t at the trial's end weights, the
  updates of eq. 6 summed and applied once; with momentum μ, v ← μ v + Σ_t Δw_t, w ← w + v, and v
  carried from trial to trial;
* ``replay_passes=N``: the sequential walk of eqs. 6–7 done N times, λ_t from the greedy flags
  stored when the actions were selected, frozen targets taken at the weights each pass starts from.
"""

import numpy as np
import pytest
from test_reference_rules import (
    ACTS,
    ETA,
    GAMMA,
    LAM,
    P0,
    RS,
    XS,
    from_weights,
    run_agent,
    tgrad,
    tiny_agent,
    tq,
    tqs,
)

import reference as ref

RULES = ["standard", "qlambda", "mcql"]


def value_by_hand(rule, P, t):
    qs = tqs(P, XS[t])
    return qs[ACTS[t]] if rule == "mcql" else max(qs)


def lam_by_hand(rule, greedy, t):
    return 0.0 if (rule == "standard" and not greedy[t]) else LAM


def summed_by_hand(rule, P):
    """Σ_t η (Q'_t − Q_t) ∇Q_t over XS/ACTS/RS, everything at P."""
    greedy = [tqs(P, x)[a] == max(tqs(P, x)) for x, a in zip(XS, ACTS, strict=True)]
    d = np.zeros_like(P)
    target = RS[2]
    for t in (2, 1, 0):
        if t < 2:
            v, lam_t = value_by_hand(rule, P, t + 1), lam_by_hand(rule, greedy, t + 1)
            target = RS[t] + GAMMA * ((1 - lam_t) * v + lam_t * target)  # eq. 7
        d = d + ETA * (target - tq(P, XS[t], ACTS[t])) * tgrad(P, XS[t], ACTS[t])  # eq. 6
    return d


def walk_by_hand(rule, P, greedy, frozen=None):
    """One sequential walk t = 2, 1, 0 from P; eq. 7's values at `frozen` when given."""
    P = P.copy()
    target = RS[2]
    for t in (2, 1, 0):
        if t < 2:
            v = value_by_hand(rule, P if frozen is None else frozen, t + 1)
            lam_t = lam_by_hand(rule, greedy, t + 1)
            target = RS[t] + GAMMA * ((1 - lam_t) * v + lam_t * target)
        P = P + ETA * (target - tq(P, XS[t], ACTS[t])) * tgrad(P, XS[t], ACTS[t])
    return P


@pytest.mark.parametrize("mu", [0.0, 0.6])
@pytest.mark.parametrize("rule", RULES)
def test_summed_replay_by_hand_over_two_trials(rule, mu):
    agent = tiny_agent(rule, "replay", replay_updates="summed", momentum=mu)
    P, v = P0.copy(), np.zeros_like(P0)
    for trial in range(2):
        got = run_agent(agent)
        v = mu * v + summed_by_hand(rule, P)  # the velocity carries over between trials
        P = P + v
        np.testing.assert_allclose(got, P, rtol=1e-12, atol=1e-15, err_msg=f"trial {trial}")
        assert agent.updates == 3 * (trial + 1)  # one application of eq. 6 per pair
    # not the sequential replay
    seq = tiny_agent(rule, "replay", momentum=mu)
    run_agent(seq)
    run_agent(seq)
    assert np.max(np.abs(from_weights(seq.weights) - P)) > 1e-6


@pytest.mark.parametrize("targets", ["current", "frozen"])
@pytest.mark.parametrize("rule", RULES)
def test_repeated_replay_by_hand(rule, targets):
    agent = tiny_agent(rule, "replay", replay_passes=3, replay_targets=targets)
    got = run_agent(agent)
    greedy = [tqs(P0, x)[a] == max(tqs(P0, x)) for x, a in zip(XS, ACTS, strict=True)]
    P = P0.copy()
    for _ in range(3):
        P = walk_by_hand(rule, P, greedy, frozen=P.copy() if targets == "frozen" else None)
    np.testing.assert_allclose(got, P, rtol=1e-12, atol=1e-15)
    assert agent.updates == 9
    one = run_agent(tiny_agent(rule, "replay", replay_targets=targets))
    assert np.max(np.abs(one - P)) > 1e-6  # three passes are not one


def test_summed_zero_weights_two_steps_by_hand_numbers():
    """All weights 0: Q = 0.5 and ∇Q = (b_out 0.25, w_out 0.125) everywhere, every action greedy
    (ties). Two steps (a_0 = 0 at x = 0.3, a_1 = 1 at x = 0.9), payoffs 0 then 1, η = 1, γ = 0.99,
    λ = 0.5. eq. 7: Q'_1 = 1, Q'_0 = 0 + 0.99 (0.5·0.5 + 0.5·1) = 0.7425, both at the zero weights
    (for every rule: max = taken value = 0.5). eq. 6 summed: b_out1 = 0.5·0.25 = 0.125,
    w_out1 = 0.5·0.125 = 0.0625, b_out0 = 0.2425·0.25 = 0.060625, w_out0 = 0.2425·0.125 =
    0.0303125; hidden weights stay 0 (w_out = 0 at the end weights).
    The sequential replay differs: Q'_0 sees net 1 already updated by pair 1.
    """
    zero = {
        "w_hidden": np.zeros((2, 1, 1)),
        "b_hidden": np.zeros((2, 1)),
        "w_out": np.zeros((2, 1)),
        "b_out": np.zeros(2),
    }
    for rule in RULES:
        finals = {}
        for updates in ("summed", "sequential"):
            agent = ref.Agent(
                rule, "replay", 1.0, 0.5, 0.99, 1, 2, 1, weights=zero, replay_updates=updates
            )
            agent.begin([0.3], action=0)
            agent.step(0.0, [0.9], action=1)
            agent.end(1.0)
            finals[updates] = agent.weights
        w = finals["summed"]
        assert w["b_out"] == pytest.approx([0.060625, 0.125], rel=1e-12), rule
        assert w["w_out"][:, 0] == pytest.approx([0.0303125, 0.0625], rel=1e-12), rule
        assert np.all(w["w_hidden"] == 0.0)
        assert np.all(w["b_hidden"] == 0.0)
        assert abs(finals["sequential"]["b_out"][0] - 0.060625) > 1e-6, rule


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"replay_updates": "summed"}, "replay_updates"),  # on-line
        ({"replay_passes": 2}, "replay_passes"),  # on-line
        ({"mode": "replay", "replay_updates": "batch"}, "replay_updates"),
        ({"mode": "replay", "replay_passes": 0}, "replay_passes"),
        ({"mode": "replay", "replay_passes": 1.5}, "replay_passes"),
        ({"mode": "replay", "replay_updates": "summed", "replay_passes": 2}, "replay_passes"),
        (
            {"mode": "replay", "replay_updates": "summed", "replay_targets": "frozen"},
            "replay_targets",
        ),
    ],
)
def test_bad_replay_update_options_name_the_field(kwargs, field):
    with pytest.raises(ValueError, match=field):
        ref.Agent(**kwargs)
