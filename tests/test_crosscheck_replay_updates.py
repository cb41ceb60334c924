"""Rust learners vs the NumPy reference for the summed and the repeated backward replay (issue 30):
identical weights (to 1e-9) and update counts after scripted trials with forced, mostly
exploratory actions and bootstrapped ends, for every rule; each option changes the result (the
comparison is not vacuous); the defaults are today's replay bit for bit; on-line the options are
refused with an error naming the field, by the Agent and by TrainConfig."""

from __future__ import annotations

import numpy as np
import pytest

import onlineq
from onlineq import reference
from test_crosscheck_learn import assert_same_weights, scripted_trials
from test_crosscheck_options import RULES, max_diff, play


def run_pair(rule, eta=0.7, lam=0.6, passes=1, policy=None, **options):
    """A Rust replay agent and a reference one with the same weights, both played over the same
    trials; checks the update counts (one per pair and pass) and returns both."""
    policy = policy or {"temperature": 0.4}
    kw = {"rule": rule, "mode": "replay", "eta": eta, "lam": lam, "gamma": 0.95, "n_inputs": 26}
    rust = onlineq.Agent(**kw, init_range=0.5, seed=3, replay_passes=passes, **options)
    ref = reference.Agent(**kw, weights=rust.weights, replay_passes=passes, **options)
    trials = scripted_trials(11, 26)
    play(rust, trials, np.random.default_rng(5), policy, rule)
    play(ref, trials, np.random.default_rng(5), policy, rule)
    assert rust.updates == ref.updates == passes * sum(len(xs) - 1 for xs, _, _ in trials)
    return rust, ref


@pytest.mark.parametrize("momentum", [0.0, 0.6])
@pytest.mark.parametrize("rule", RULES)
def test_summed_replay_matches_the_reference(rule, momentum):
    rust, ref = run_pair(rule, momentum=momentum, replay_updates="summed")
    assert_same_weights(rust, ref)
    sequential, _ = run_pair(rule, momentum=momentum)
    assert max_diff(rust, sequential) > 1e-6


@pytest.mark.parametrize("architecture", ["shared", "linear"])
@pytest.mark.parametrize("rule", RULES)
def test_summed_replay_on_other_networks(rule, architecture):
    rust, ref = run_pair(rule, replay_updates="summed", momentum=0.3, architecture=architecture)
    assert_same_weights(rust, ref)


@pytest.mark.parametrize("targets", ["current", "frozen"])
@pytest.mark.parametrize("rule", RULES)
def test_repeated_replay_matches_the_reference(rule, targets):
    rust, ref = run_pair(rule, passes=3, replay_targets=targets, momentum=0.3)
    assert_same_weights(rust, ref)
    once, _ = run_pair(rule, replay_targets=targets, momentum=0.3)
    assert max_diff(rust, once) > 1e-6


@pytest.mark.parametrize("rule", RULES)
def test_the_defaults_are_todays_replay_bit_for_bit(rule):
    explicit, _ = run_pair(rule, replay_updates="sequential")
    default, _ = run_pair(rule)
    for k, v in default.weights.items():
        np.testing.assert_array_equal(explicit.weights[k], v, err_msg=k)
    assert onlineq.Agent().config["replay_updates"] == "sequential"
    assert onlineq.Agent().config["replay_passes"] == 1


@pytest.mark.parametrize(
    ("kw", "field"),
    [
        ({"replay_updates": "summed"}, "replay_updates"),
        ({"replay_passes": 3}, "replay_passes"),
        ({"mode": "replay", "replay_updates": "batch"}, "replay_updates"),
        ({"mode": "replay", "replay_passes": 0}, "replay_passes"),
        ({"mode": "replay", "replay_passes": 101}, "replay_passes"),
        ({"mode": "replay", "replay_updates": "summed", "replay_passes": 2}, "replay_passes"),
        (
            {"mode": "replay", "replay_updates": "summed", "replay_targets": "frozen"},
            "replay_targets",
        ),
    ],
)
def test_options_that_do_not_apply_name_the_field(kw, field):
    """On-line (the default mode) and the combinations without a meaning are refused, in one
    line naming the field, by the Agent, by TrainConfig and by the reference."""
    for make in (onlineq.Agent, onlineq.TrainConfig, reference.Agent):
        with pytest.raises(ValueError, match=field) as err:
            make(**kw)
        if make is onlineq.Agent:
            assert "\n" not in str(err.value)


def test_the_references_limit_is_the_cores():
    spec = {f["name"]: f for f in onlineq.config.LEARNER_FIELDS}["replay_passes"]
    assert (spec["min"], spec["max"]) == (1, reference.agent.MAX_REPLAY_PASSES)
    assert spec["default"] == 1
