"""Rust learners vs the NumPy reference for the options beyond the paper (issues 10, 11, 18):
identical weights (to 1e-9) after scripted trials with forced, mostly exploratory actions, for
every option x rule x mode where the option applies, with bootstrapped ends.

Options: rule "expected" under Boltzmann and ε-greedy probabilities; replay momentum; replay
targets frozen; ObGD steps; prev_q "updated"; linear architecture, linear output, no biases.
Each case also checks that the option changed the result (so the comparison is not vacuous)."""

from __future__ import annotations

import numpy as np
import pytest

import onlineq
from onlineq import reference
from test_crosscheck_learn import assert_same_weights, scripted_trials

RULES = ["standard", "mcql", "qlambda", "expected"]
SINGLE_TRACE = ["standard", "mcql", "expected"]
POLICIES = [{"temperature": 0.4}, {"epsilon": 0.3}]


def greedy_of(policy: dict) -> dict:
    """The same kind of policy at its greedy limit (draws nothing)."""
    return {k: 0.0 for k in policy}


def play(agent, trials, actions_rng, policy, rule):
    """Feeds the same trials to an agent: forced random actions, selections under `policy` (its
    probabilities are the expected rule's π), every third trial cut off and bootstrapped."""
    # MCQ-L's bootstrap draws a' from the exploration stream: only at the greedy limit do both
    # implementations draw the same (nothing); the others draw nothing at any policy.
    boot = greedy_of(policy) if rule == "mcql" else policy
    for k, (xs, payoff, _) in enumerate(trials):
        agent.begin(xs[0], action=int(actions_rng.integers(6)), **policy)
        for x in xs[1:-1]:
            agent.step(0.0, x, action=int(actions_rng.integers(6)), **policy)
        if k % 3 == 2:
            agent.end(payoff, bootstrap_obs=xs[-1], **boot)
        else:
            agent.end(payoff)


def run_pair(rule, mode, policy=None, n_inputs=26, eta=0.7, lam=0.6, **options):
    """A Rust agent and a reference agent with the same weights, both played; returns both."""
    policy = policy or {"temperature": 0.4}
    kw = {"rule": rule, "mode": mode, "eta": eta, "lam": lam, "gamma": 0.95, "n_inputs": n_inputs}
    rust = onlineq.Agent(**kw, init_range=0.5, seed=3, **options)
    ref = reference.Agent(**kw, weights=rust.weights, **options)
    trials = scripted_trials(11, n_inputs)
    play(rust, trials, np.random.default_rng(5), policy, rule)
    play(ref, trials, np.random.default_rng(5), policy, rule)
    assert rust.updates == ref.updates == sum(len(xs) - 1 for xs, _, _ in trials)
    return rust, ref


def max_diff(a, b):
    wa, wb = a.weights, b.weights
    return max(float(np.max(np.abs(wa[k] - wb[k]))) for k in wa)


@pytest.mark.parametrize("policy", POLICIES, ids=["boltzmann", "epsilon"])
@pytest.mark.parametrize("lam", [0.0, 0.6, 1.0])
@pytest.mark.parametrize("architecture", ["separate", "shared"])
@pytest.mark.parametrize("mode", ["online", "replay"])
def test_expected_sarsa(mode, architecture, lam, policy):
    rust, ref = run_pair("expected", mode, policy, lam=lam, architecture=architecture)
    assert_same_weights(rust, ref)
    # the expectation is not MCQ-L's sampled value: the same script under mcql differs
    mcql, _ = run_pair("mcql", mode, policy, lam=lam, architecture=architecture)
    assert max_diff(rust, mcql) > 1e-6


def check_option(rule, mode, option, min_effect, **base):
    """Rust equals the reference with `option` set, and `option` changed the result by more
    than `min_effect` (the same run without it differs)."""
    rust, ref = run_pair(rule, mode, **base, **option)
    assert_same_weights(rust, ref)
    plain, _ = run_pair(rule, mode, **base)
    assert max_diff(rust, plain) > min_effect


@pytest.mark.parametrize("targets", ["current", "frozen"])
@pytest.mark.parametrize("rule", RULES)
def test_replay_momentum(rule, targets):
    check_option(rule, "replay", {"momentum": 0.6}, 1e-6, replay_targets=targets)


@pytest.mark.parametrize("rule", RULES)
def test_replay_targets_frozen(rule):
    check_option(rule, "replay", {"replay_targets": "frozen"}, 1e-9, eta=2.0)


@pytest.mark.parametrize("kappa", [1.0, 2.0])
@pytest.mark.parametrize("rule", SINGLE_TRACE)
def test_obgd_steps(rule, kappa):
    # η = 4 on 26 inputs: the bound binds (α < η) on most steps.
    check_option(rule, "online", {"step_size": "obgd", "kappa": kappa}, 1e-6, eta=4.0)


@pytest.mark.parametrize("rule", RULES)
def test_prev_q_updated(rule):
    check_option(rule, "online", {"prev_q": "updated"}, 1e-9, eta=2.0)


@pytest.mark.parametrize("bias", [True, False])
@pytest.mark.parametrize("output", ["sigmoid", "linear"])
@pytest.mark.parametrize("architecture", ["linear", "separate", "shared"])
@pytest.mark.parametrize("mode", ["online", "replay"])
@pytest.mark.parametrize("rule", RULES)
def test_networks_for_other_tasks(rule, mode, architecture, output, bias):
    # linear units on 26 inputs in [0, 1] need a small η to stay stable
    eta = 0.05 if output == "linear" else 0.7
    kw = {"architecture": architecture, "output": output, "bias": bias}
    rust, ref = run_pair(rule, mode, eta=eta, **kw)
    assert_same_weights(rust, ref)
    assert all(np.all(np.isfinite(v)) for v in rust.weights.values())
    assert ("b_out" in rust.weights) == bias


@pytest.mark.parametrize("rule", SINGLE_TRACE)
def test_obgd_and_prev_q_together_on_a_linear_net(rule):
    kw = {"architecture": "linear", "output": "linear", "step_size": "obgd", "prev_q": "updated"}
    rust, ref = run_pair(rule, "online", {"epsilon": 0.25}, eta=1.0, **kw)
    assert_same_weights(rust, ref)
