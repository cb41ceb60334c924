"""Rust learners vs the NumPy reference: identical weights (to 1e-9, f64) after scripted trials
with forced actions, for 3 rules x 2 modes x 2 architectures, with exploratory (non-greedy)
actions, lambda = 0 and 1, one-step trials and timeouts that bootstrap."""

from __future__ import annotations

import numpy as np
import pytest

import onlineq
from onlineq import reference

RULES = ["standard", "mcql", "qlambda"]
MODES = ["online", "replay"]


def scripted_trials(seed: int, n_inputs: int, n_trials: int = 6):
    """Trials of random length (1 included) with random observations and a final payoff."""
    rng = np.random.default_rng(seed)
    lengths = [1, *rng.integers(2, 25, n_trials - 1).tolist()]
    return [
        (rng.uniform(0, 1, (n + 1, n_inputs)), float(rng.uniform(0, 1)), bool(rng.random() < 0.3))
        for n in lengths
    ]


def play(agent, trials, actions_rng, greedy_only=False, bootstrap=False):
    """Feeds the same trials to an agent; actions forced (random, or the greedy one)."""
    for xs, payoff, boot in trials:

        def pick(x):
            if greedy_only:
                return int(np.argmax(agent.q_values(x)))
            return int(actions_rng.integers(6))

        agent.begin(xs[0], temperature=0.0, action=pick(xs[0]))
        for x in xs[1:-1]:
            agent.step(0.0, x, temperature=0.0, action=pick(x))
        if bootstrap and boot:
            end_bootstrap(agent, payoff, xs[-1])
        else:
            agent.end(payoff)


def end_bootstrap(agent, payoff, x):
    """The same call on both: the reference mirrors `onlineq.Agent`'s API."""
    agent.end(payoff, bootstrap_obs=x, temperature=0.0)


def make_pair(rule, mode, lam, architecture="separate", eta=0.7, gamma=0.95, seed=0):
    rust = onlineq.Agent(
        rule=rule,
        mode=mode,
        eta=eta,
        lam=lam,
        gamma=gamma,
        architecture=architecture,
        init_range=0.5,
        seed=seed,
    )
    ref = reference.Agent(
        rule=rule,
        mode=mode,
        eta=eta,
        lam=lam,
        gamma=gamma,
        architecture=architecture,
        weights=rust.weights,
    )
    return rust, ref


def assert_same_weights(a, b, tol=1e-9):
    wa, wb = a.weights, b.weights
    assert set(wa) == set(wb)
    for k in wa:
        np.testing.assert_allclose(wa[k], wb[k], rtol=0, atol=tol, err_msg=k)


@pytest.mark.parametrize("architecture", ["separate", "shared"])
@pytest.mark.parametrize("lam", [0.0, 0.6, 1.0])
@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("rule", RULES)
def test_rust_matches_reference_with_exploratory_actions(rule, mode, lam, architecture):
    rust, ref = make_pair(rule, mode, lam, architecture)
    trials = scripted_trials(1, 26)
    play(rust, trials, np.random.default_rng(5), bootstrap=True)
    play(ref, trials, np.random.default_rng(5), bootstrap=True)
    assert rust.updates == ref.updates == sum(len(xs) - 1 for xs, _, _ in trials)
    assert_same_weights(rust, ref)
    # the weights did move: the check is not vacuous
    fresh = onlineq.Agent(
        rule=rule, mode=mode, lam=lam, architecture=architecture, init_range=0.5, seed=0
    )
    assert np.max(np.abs(rust.weights["w_out"] - fresh.weights["w_out"])) > 1e-4


@pytest.mark.parametrize("mode", MODES)
def test_greedy_actions_make_the_three_rules_identical(mode):
    """§6.3: "all 3 of these update rules are exactly equivalent when purely greedy actions are
    taken". Small eta keeps the stored greedy actions greedy through replay's updates."""
    trials = scripted_trials(2, 26)
    agents = []
    for rule in RULES:
        a = onlineq.Agent(rule=rule, mode=mode, eta=0.3, lam=0.7, init_range=0.5, seed=4)
        play(a, trials, None, greedy_only=True)
        agents.append(a)
    for other in agents[1:]:
        assert_same_weights(agents[0], other, tol=1e-12)
    # ... and exploratory actions break the identity (so the check can fail)
    b = [onlineq.Agent(rule=r, mode=mode, eta=0.3, lam=0.7, init_range=0.5, seed=4) for r in RULES]
    for a in b:
        play(a, trials, np.random.default_rng(9))
    diffs = [np.max(np.abs(b[0].weights["w_hidden"] - x.weights["w_hidden"])) for x in b[1:]]
    assert min(diffs) > 1e-9


def test_hand_computed_mcql_transition():
    """One transition of eq. 9 worked out by hand on a 1-input, 1-hidden, 2-action net."""
    ag = onlineq.Agent(
        rule="mcql",
        mode="online",
        eta=0.5,
        lam=0.8,
        gamma=0.9,
        n_inputs=1,
        n_actions=2,
        n_hidden=1,
        seed=0,
    )
    w = {
        "w_hidden": np.array([[[0.4]], [[-0.3]]]),
        "b_hidden": np.array([[0.1], [0.2]]),
        "w_out": np.array([[0.7], [0.5]]),
        "b_out": np.array([-0.2, 0.3]),
    }
    ag.set_weights(w)
    f = lambda s: 1 / (1 + np.exp(-s))  # noqa: E731
    x0, x1 = np.array([1.0]), np.array([0.5])
    h0 = f(0.4 * 1.0 + 0.1)
    q0 = f(0.7 * h0 - 0.2)
    # Fig. 1 step 5: gradient of Q(x0, a=0) (eqs. 18, 19)
    go = q0 * (1 - q0)
    g = {
        "w_out": go * h0,
        "b_out": go,
        "w_hidden": go * 0.7 * h0 * (1 - h0) * 1.0,
        "b_hidden": go * 0.7 * h0 * (1 - h0),
    }
    h1 = f(-0.3 * 0.5 + 0.2)
    q1 = f(0.5 * h1 + 0.3)  # Q(x1, a=1), the action taken next
    ag.begin(x0, action=0)
    ag.step(0.0, x1, action=1)
    delta = 0.0 + 0.9 * q1 - q0  # eq. 9 TD error
    new = ag.weights
    assert new["w_out"][0, 0] == pytest.approx(0.7 + 0.5 * delta * g["w_out"], abs=1e-14)
    assert new["b_out"][0] == pytest.approx(-0.2 + 0.5 * delta * g["b_out"], abs=1e-14)
    assert new["w_hidden"][0, 0, 0] == pytest.approx(0.4 + 0.5 * delta * g["w_hidden"], abs=1e-14)
    assert new["b_hidden"][0, 0] == pytest.approx(0.1 + 0.5 * delta * g["b_hidden"], abs=1e-14)
    # the other action's network is untouched (its trace was zero)
    np.testing.assert_array_equal(new["w_hidden"][1], w["w_hidden"][1])


def test_training_run_matches_reference_agent_in_reference_world():
    """Two short trials of the real robot task: Rust train vs reference world + reference agent
    driven with the actions Rust chose (replayed from a greedy policy at T = 0)."""
    import json

    from onlineq import _core
    from onlineq.reference import world as rw

    cfg = onlineq.TrainConfig(
        rule="qlambda",
        eta=1.5,
        lam=0.5,
        trials=3,
        t_start=0.0,
        t_end=0.0,
        seed=8,
        init_range=0.5,
        world={"max_steps": 60},
    )
    res = onlineq.train(cfg)
    init = onlineq.Agent(rule="qlambda", eta=1.5, lam=0.5, init_range=0.5, seed=8)
    ref = reference.Agent(rule="qlambda", eta=1.5, lam=0.5, weights=init.weights)
    rcfg = rw.make_config(cfg.world.model_dump(mode="json"))  # the world trained in
    for k in range(3):
        room = json.loads(_core.generate_room(cfg.world.to_core_json(), 8, k))
        world = rw.World(rcfg, room)
        _, pay = reference.run_trial(ref, world, temperature=0.0)
        assert world.steps == res.steps[k] and pay == pytest.approx(res.payoff[k], abs=1e-12)
    assert_same_weights(res.agent, ref)


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("rule", RULES)
def test_training_run_with_exploration_matches_the_reference(rule, mode):
    """T > 0 through a real training run: Rust `train` vs the reference world + reference agent,
    the reference drawing its actions from its own copy of the run's ``"exploration"`` stream
    (`reference.rooms.Rng`, the xoshiro256++ of rng.rs) at the logged temperature of each trial.
    The log holds no actions: equal steps and payoffs per trial and equal final weights (to 1e-9)
    mean the two took the same actions, drawn from the same uniforms (one per selection). That
    exploration acted is checked too: the T = 0 run of the same seed differs."""
    import json

    from onlineq import _core
    from onlineq.reference import rooms as rr
    from onlineq.reference import world as rw

    seed, trials = 8, 4
    cfg = onlineq.TrainConfig(
        rule=rule,
        mode=mode,
        eta=1.5,
        lam=0.5,
        trials=trials,
        t_start=0.5,
        t_end=0.05,
        t_trials=3,
        seed=seed,
        init_range=0.5,
        world={"max_steps": 60},
    )
    res = onlineq.train(cfg)
    init = onlineq.Agent(rule=rule, mode=mode, eta=1.5, lam=0.5, init_range=0.5, seed=seed)
    stream = rr.Rng(rr.derive_seed(seed, "exploration"))
    draws = 0

    def uniform() -> float:  # the reference's exploration stream, counted
        nonlocal draws
        draws += 1
        return stream.uniform()

    ref = reference.Agent(rule=rule, mode=mode, eta=1.5, lam=0.5, weights=init.weights, rng=uniform)
    rcfg = rw.make_config(cfg.world.model_dump(mode="json"))  # the world trained in
    for k in range(trials):
        room = json.loads(_core.generate_room(cfg.world.to_core_json(), seed, k))
        world = rw.World(rcfg, room)
        _, pay = reference.run_trial(ref, world, temperature=float(res.temperature[k]))
        assert world.steps == res.steps[k], k
        assert pay == pytest.approx(res.payoff[k], abs=1e-12)
    assert_same_weights(res.agent, ref)
    assert res.temperature.min() > 0 and draws == res.steps.sum()  # one draw per selection
    greedy_run = onlineq.train(cfg.model_copy(update={"t_start": 0.0, "t_end": 0.0}))
    assert greedy_run.steps.tolist() != res.steps.tolist() or not np.array_equal(
        greedy_run.agent._core.params(), res.agent._core.params()
    )


@pytest.mark.parametrize("mode", MODES)
def test_ties_count_as_greedy_in_both_implementations(mode):
    """With all weights 0 every Q ties, so any action is greedy: in a two-action trial standard
    cuts no trace and coincides with mcql. (Were greedy "the first argmax", forcing action 4 at
    t = 1 would cut standard's trace and the final weights would differ.)"""
    xs = np.random.default_rng(3).uniform(0, 1, (2, 26))
    out = []
    for rule in ("standard", "mcql"):
        rust = onlineq.Agent(rule=rule, mode=mode, eta=0.5, lam=0.9, init_range=0.0, seed=0)
        ref = reference.Agent(rule=rule, mode=mode, eta=0.5, lam=0.9, weights=rust.weights)
        for agent in (rust, ref):
            agent.begin(xs[0], action=3)
            agent.step(0.0, xs[1], action=4)
            agent.end(1.0)
        assert_same_weights(rust, ref, tol=1e-12)
        out.append(rust)
    assert_same_weights(out[0], out[1], tol=1e-12)
    assert np.abs(out[0].weights["w_out"][3]).max() > 1e-3  # the first action's net learned
